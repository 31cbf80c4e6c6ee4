//! The fast kernel on loaded platforms — the statics per lane, `K = K_elastic + K_g`, the 12
//! damped eigenvalues in lanes, stability, and the damping requirement's search in lanes —
//! against the full analysis, pose by pose and warm-started: massless and massive legs, soft
//! legs that buckle in part of the grid, actuator force limits, every frame; and the same
//! bits on every instruction set.

use rand::RngExt;
use stewart_vib::nalgebra::Vector3;
use stewart_vib::{Column, Evaluator, FrameChoice, Grid, Load, Mat3, Payload, Platform, Row, Value, default_columns};

use crate::common::rng;
use crate::load::random_loaded_platform;
use crate::struts::random_leg_mass;

const GRID: &str = "x=-0.15:0.15:5,y=-0.1:0.1:3,z=0.6:0.7:3,roll=-12:12:5,yaw=-20:20:3";

/// Every column of `cols` of `a` (the kernel's) against `b` (the full analysis's): to 1e-10
/// relative (the margin relative to its scale, 4), flags and nulls equal.
fn same_row(a: &Row, b: &Row, cols: &[Column], how: &str) {
    let id = b.pose_id;
    assert_eq!((a.pose_id, a.coordinates_deg, a.leg_lengths), (b.pose_id, b.coordinates_deg, b.leg_lengths));
    assert_eq!((a.reachable, a.overloaded), (b.reachable, b.overloaded), "pose {id} ({how})");
    for &col in cols {
        match (a.value(col), b.value(col)) {
            (Value::Float64(Some(x)), Value::Float64(Some(y))) => {
                let tol = match col {
                    Column::MARGIN => 1e-10 * (y.abs() + 4.0),
                    // a leg force of a leg that carries almost nothing: relative to the load's scale
                    _ if col.name().starts_with("leg_force") => 1e-10 * (y.abs() + 1.0),
                    _ => 1e-10 * y.abs().max(1e-12),
                };
                assert!((x - y).abs() <= tol, "{} at pose {id} ({how}): fast {x} vs full {y}", col.name());
            }
            (x, y) => assert_eq!(x, y, "{} at pose {id} ({how})", col.name()),
        }
    }
}

/// The kernel, cold and warm, against the full analysis on `spec`: the reference's rows.
fn compare(p: &Platform, frame: FrameChoice, spec: &str) -> Vec<Row> {
    let g = Grid::parse(spec, p.home()).unwrap();
    let cols = default_columns(p);
    assert!(cols.contains(&Column::STABLE) && cols.contains(&Column::OVERLOADED));
    let fast = Evaluator::new(p.clone(), frame, &cols);
    let full = Evaluator::reference(p.clone(), frame);
    assert!(fast.is_fast(), "a loaded platform runs on the kernel");
    let mut warm = Vec::new();
    fast.evaluate_ids(&g, g.ids(), &mut warm).unwrap();
    let mut out = Vec::new();
    for id in g.ids() {
        let b = full.evaluate_id(&g, id).unwrap();
        same_row(&fast.evaluate_id(&g, id).unwrap(), &b, &cols, "cold");
        same_row(&warm[id as usize], &b, &cols, "warm");
        out.push(b);
    }
    out
}

fn flag(row: &Row, c: Column) -> bool {
    row.value(c) == Value::Boolean(Some(true))
}

/// The default geometry on soft legs (`k` = 2·10⁴ N/m) under a 500 kg payload's weight: it
/// stands at home and buckles at low, tilted poses.
fn buckling(massive: Option<&mut rand::rngs::StdRng>) -> Platform {
    let d = Platform::default();
    let legs = d.legs().with_stiffness([2e4; 6]).unwrap().with_damping([400.0; 6]).unwrap();
    let legs = match massive {
        Some(r) => legs.with_mass(Some(random_leg_mass(r))).unwrap(),
        None => legs,
    };
    let inertia = Mat3::from_diagonal(&Vector3::new(40.0, 40.0, 60.0));
    let heavy = Payload::new(500.0, Vector3::new(0.0, 0.0, 0.25), inertia).unwrap();
    let gravity = Load::new(Vector3::new(0.0, 0.0, -9.81), Vector3::zeros(), None).unwrap();
    d.with_legs(legs).unwrap().with_payload(heavy).unwrap().with_load(Some(gravity))
}

/// `p` with every leg's `δ` times `scale`.
fn damped(p: Platform, scale: f64) -> Platform {
    let legs = p.legs().with_damping(p.legs().damping().unwrap().map(|d| d * scale)).unwrap();
    p.with_legs(legs).unwrap()
}

#[test]
fn loaded_platforms_on_the_kernel_equal_the_full_analysis() {
    let mut r = rng(250);
    let (mut stable, mut unstable, mut overdamped, mut overloaded) = (0, 0, 0, 0);
    for case in 0..8 {
        let massive = case % 2 == 1;
        let frame = [FrameChoice::Com, FrameChoice::Base, FrameChoice::Platform][case % 3];
        let (p, grid) = match case {
            // stiff legs (a small K_g), soft ones, both with heavy dampers (over-damped poses)
            0..=3 => {
                let k = if case < 2 { 2e5..6e5 } else { 4e3..2e4 };
                let p = random_loaded_platform(&mut r, k, massive);
                (damped(p, r.random_range(5.0..60.0)), GRID)
            }
            // and a force limit that some poses exceed
            4 | 5 => {
                let p = random_loaded_platform(&mut r, 4e3..2e4, massive);
                let home = p.leg_forces(p.home()).unwrap().unwrap();
                let most = home.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
                let legs = p.legs().with_force_max(Some([most * r.random_range(1.05..1.4); 6])).unwrap();
                (p.clone().with_legs(legs).unwrap(), GRID)
            }
            // a platform that buckles in part of the grid
            _ => (buckling(massive.then_some(&mut r)), "x=-0.05:0.05:3,z=0.6:0.7:6,roll=-20:20:9"),
        };
        for row in compare(&p, frame, grid) {
            overloaded += usize::from(row.overloaded);
            if !row.reachable {
                continue;
            }
            if flag(&row, Column::STABLE) {
                stable += 1;
            } else {
                unstable += 1;
            }
            overdamped += usize::from(flag(&row, Column::OVERDAMPED));
        }
    }
    assert!(
        stable > 300 && unstable > 30 && overdamped > 20 && overloaded > 5,
        "{stable} stable, {unstable} unstable, {overdamped} over-damped, {overloaded} overloaded"
    );
}

/// Loaded rows are the same bits on the scalar lanes as on this CPU's instruction set, for
/// any split of the ids.
#[test]
fn loaded_rows_are_the_same_bits_on_every_instruction_set() {
    let mut r = rng(251);
    for massive in [false, true] {
        let p = random_loaded_platform(&mut r, 5e3..5e4, massive);
        let g = Grid::parse(GRID, p.home()).unwrap();
        let n = g.pose_count();
        let simd = Evaluator::new(p.clone(), FrameChoice::Com, &default_columns(&p));
        let scalar = simd.clone().with_scalar_lanes();
        let rows = |ev: &Evaluator, ids: std::ops::Range<u64>| {
            let mut out = Vec::new();
            ev.evaluate_ids(&g, ids, &mut out).unwrap();
            out
        };
        let whole = rows(&simd, 0..n);
        assert!(whole == rows(&scalar, 0..n), "massive {massive}");
        for _ in 0..6 {
            let lo = r.random_range(0..n);
            let hi = r.random_range(lo..=n);
            assert!(rows(&scalar, lo..hi) == whole[lo as usize..hi as usize], "{lo}..{hi}");
        }
    }
}
