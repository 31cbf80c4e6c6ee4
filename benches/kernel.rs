//! The per-pose kernel for the default columns: the fast kernel (pose by pose, and along
//! the grid with warm starts, also with all six modes) against the full analysis (the baseline, measured in the same
//! run), the fast kernel on real struts (massive legs, a cylinder's `k(L)`) against the
//! paper's massless legs in the same run, and the extreme-eigenvalue routine against
//! nalgebra's full symmetric solver.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::SymmetricEigen;
use stewart_vib::internals::extreme_eigenvalues;
use stewart_vib::{DEFAULT_COLUMNS, Evaluator, FrameChoice, Grid, Platform, parse_columns};

const GRID: &str = "x=-0.1:0.1:10,y=-0.1:0.1:10,yaw=-10:10:10";

fn per_pose(c: &mut Criterion) {
    let p = Platform::default();
    let g = Grid::parse(GRID, p.home()).unwrap();
    let coords: Vec<[f64; 6]> = (0..g.pose_count()).map(|i| g.coordinates_deg(i)).collect();
    let mut group = c.benchmark_group("kernel");
    group.throughput(Throughput::Elements(coords.len() as u64));
    for (name, ev) in [
        ("full analysis (baseline)", Evaluator::reference(p.clone(), FrameChoice::Com)),
        ("fast kernel, com frame", Evaluator::new(p.clone(), FrameChoice::Com, &DEFAULT_COLUMNS)),
        ("fast kernel, base frame", Evaluator::new(p.clone(), FrameChoice::Base, &DEFAULT_COLUMNS)),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| {
                for i in 0..g.pose_count() {
                    black_box(ev.evaluate_id(&g, i).unwrap());
                }
            });
        });
    }
    let warm = Evaluator::new(p.clone(), FrameChoice::Com, &DEFAULT_COLUMNS);
    let mut rows = Vec::with_capacity(coords.len());
    group.bench_function("fast kernel, com frame, warm-started (evaluate_ids)", |b| {
        b.iter(|| {
            rows.clear();
            warm.evaluate_ids(&g, 0..g.pose_count(), &mut rows).unwrap();
            black_box(&rows);
        });
    });
    // all six modes too (`--columns all`): Jacobi rotations in lanes
    let all = Evaluator::new(p.clone(), FrameChoice::Com, &parse_columns("all").unwrap());
    group.bench_function("fast kernel, com frame, warm-started, all columns", |b| {
        b.iter(|| {
            rows.clear();
            all.evaluate_ids(&g, 0..g.pose_count(), &mut rows).unwrap();
            black_box(&rows);
        });
    });
    group.finish();

    let a = p.analyze(p.home(), FrameChoice::Com).unwrap();
    let m = a.stiffness;
    let mut group = c.benchmark_group("6x6 symmetric eigenvalues");
    group.bench_function("nalgebra SymmetricEigen, values (baseline)", |b| {
        b.iter(|| black_box(SymmetricEigen::new(black_box(m)).eigenvalues));
    });
    group.bench_function("extreme_eigenvalues (tridiagonal + Laguerre)", |b| {
        b.iter(|| black_box(extreme_eigenvalues(black_box(&m))));
    });
    group.finish();
}

/// The default platform with the struts of `examples/hydraulic-struts.toml` (free joints,
/// proportional damping: what the fast kernel serves): its legs' bodies with the default's
/// constant `k` and `δ`, its cylinder's `k(L)` with `ξ = 0.004 s` (the default's `δ/k`),
/// and both.
fn strut_platforms() -> [(&'static str, Platform); 4] {
    let d = Platform::default();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/hydraulic-struts.toml");
    let h = Platform::from_path(path).unwrap();
    let mass = h.legs().mass().copied();
    let actuator = *h.legs().actuator().unwrap();
    let fluid_legs = d.legs().with_actuator(actuator).unwrap().with_xi(0.004).unwrap();
    let massive = d.clone().with_legs(d.legs().with_mass(mass).unwrap()).unwrap();
    let fluid = d.clone().with_legs(fluid_legs.clone()).unwrap();
    let both = d.clone().with_legs(fluid_legs.with_mass(mass).unwrap()).unwrap();
    [
        ("massless legs, constant k (baseline)", d),
        ("massive legs, constant k", massive),
        ("massless legs, k(L) and xi", fluid),
        ("massive legs, k(L) and xi", both),
    ]
}

/// The warm-started sweep of [`GRID`] (what `stewart-sweep` runs) on the struts' platforms,
/// all on the fast kernel: the rates' ratios to the baseline are the struts' cost.
fn struts(c: &mut Criterion) {
    let g = Grid::parse(GRID, Platform::default().home()).unwrap();
    let mut group = c.benchmark_group("kernel, struts, com frame, warm-started (evaluate_ids)");
    group.throughput(Throughput::Elements(g.pose_count()));
    for (name, p) in strut_platforms() {
        let ev = Evaluator::new(p, FrameChoice::Com, &DEFAULT_COLUMNS);
        assert!(ev.is_fast(), "{name}: not on the fast kernel");
        let mut rows = Vec::with_capacity(g.pose_count() as usize);
        group.bench_function(name, |b| {
            b.iter(|| {
                rows.clear();
                ev.evaluate_ids(&g, 0..g.pose_count(), &mut rows).unwrap();
                black_box(&rows);
            });
        });
    }
    group.finish();
}

criterion_group!(benches, per_pose, struts);
criterion_main!(benches);
