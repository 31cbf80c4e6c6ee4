//! The fast default-column kernel against the full analysis (Cholesky + full symmetric
//! eigen-solves), pose by pose.

use stewart_vib::{Column, DEFAULT_COLUMNS, Evaluator, FrameChoice, Grid, Platform, Value, parse_columns};

use crate::common::{random_platform, rng};

fn compare(p: &Platform, frame: FrameChoice, spec: &str) -> usize {
    let g = Grid::parse(spec, &p.home).unwrap();
    let fast = Evaluator::for_columns(p.clone(), frame, &DEFAULT_COLUMNS);
    let full = Evaluator::new(p.clone(), frame);
    assert!(fast.is_fast() && !full.is_fast());
    let mut reachable = 0;
    for id in 0..g.len() {
        let c = g.coordinates(id);
        let (a, b) = (fast.evaluate(id, c).unwrap(), full.evaluate(id, c).unwrap());
        assert_eq!(a.reachable, b.reachable);
        reachable += usize::from(a.reachable);
        for col in DEFAULT_COLUMNS {
            match (a.value(col), b.value(col)) {
                (Value::Float64(Some(x)), Value::Float64(Some(y))) => {
                    let tol = match col {
                        // min_eig may cross zero: relative to ‖ξ²K − 4N‖ (~10³ here)
                        Column::MinEig => 1e-10 * (y.abs() + 1e3),
                        Column::Margin => 1e-10 * (y.abs() + 4.0),
                        _ => 1e-10 * y.abs().max(1e-12),
                    };
                    assert!(
                        (x - y).abs() <= tol,
                        "{} at pose {id} ({}): fast {x} vs full {y}",
                        col.name(),
                        frame.name()
                    );
                }
                (x, y) => assert_eq!(x, y, "{} at pose {id}", col.name()),
            }
        }
    }
    reachable
}

#[test]
fn fast_kernel_equals_the_full_analysis_in_every_frame() {
    let p = Platform::default_platform();
    for frame in [FrameChoice::Com, FrameChoice::Base, FrameChoice::Platform] {
        let n = compare(&p, frame, "x=-0.25:0.25:7,y=-0.25:0.25:7,z=0.5:0.75:3,roll=-10:10:3,yaw=-30:30:3");
        assert!(n > 100, "{n} reachable poses compared");
    }
    let mut r = rng(60);
    for _ in 0..4 {
        let p = random_platform(&mut r, true);
        compare(&p, FrameChoice::Com, "x=-0.05:0.05:4,y=-0.05:0.05:4,pitch=-5:5:3,yaw=-20:20:4");
    }
}

#[test]
fn the_fast_kernel_is_used_only_where_it_can_serve() {
    let p = Platform::default_platform();
    assert!(Evaluator::for_columns(p.clone(), FrameChoice::Com, &parse_columns("legs").unwrap()).is_fast());
    assert!(!Evaluator::for_columns(p.clone(), FrameChoice::Com, &parse_columns("modes").unwrap()).is_fast());
    let mut r = rng(61);
    let np = random_platform(&mut r, false);
    assert!(!Evaluator::for_columns(np, FrameChoice::Com, &DEFAULT_COLUMNS).is_fast());
}
