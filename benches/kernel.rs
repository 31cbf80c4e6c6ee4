//! The per-pose kernel for the default columns: the fast kernel (pose by pose, and along
//! the grid with warm starts) against the full analysis (the baseline, measured in the same
//! run), and the extreme-eigenvalue routine against nalgebra's full symmetric solver.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::SymmetricEigen;
use stewart_vib::internals::extreme_eigenvalues;
use stewart_vib::{DEFAULT_COLUMNS, Evaluator, FrameChoice, Grid, Platform};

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

criterion_group!(benches, per_pose);
criterion_main!(benches);
