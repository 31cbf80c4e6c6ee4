//! The fast default-column kernel against the full analysis (Cholesky + full symmetric
//! eigen-solves), pose by pose.

use rand::RngExt;
use stewart_vib::internals::{WARM_BLOCK, iteration_stats, reset_iteration_stats};
use stewart_vib::{Column, DEFAULT_COLUMNS, Evaluator, FrameChoice, Grid, Platform, Pose, Row, Value, parse_columns};

use crate::common::{random_platform, rng};

/// The fast kernel pose by pose (`evaluate`) and warm-started (`evaluate_ids`) against the
/// full analysis; returns the number of reachable poses.
fn compare(p: &Platform, frame: FrameChoice, spec: &str) -> usize {
    let g = Grid::parse(spec, p.home()).unwrap();
    let fast = Evaluator::new(p.clone(), frame, &DEFAULT_COLUMNS);
    let full = Evaluator::reference(p.clone(), frame);
    assert!(fast.is_fast() && !full.is_fast());
    let mut warm = Vec::new();
    fast.evaluate_ids(&g, 0..g.pose_count(), &mut warm).unwrap();
    assert_eq!(warm.len() as u64, g.pose_count());
    let mut reachable = 0;
    for id in 0..g.pose_count() {
        let b = full.evaluate_id(&g, id).unwrap();
        reachable += usize::from(b.reachable);
        for (a, how) in [(fast.evaluate_id(&g, id).unwrap(), "cold"), (warm[id as usize].clone(), "warm")] {
            same_values(&a, &b, frame, how);
        }
    }
    reachable
}

pub(crate) fn same_values(a: &Row, b: &Row, frame: FrameChoice, how: &str) {
    let id = b.pose_id;
    assert_eq!((a.pose_id, a.coordinates_deg, a.leg_lengths), (b.pose_id, b.coordinates_deg, b.leg_lengths));
    assert_eq!(a.reachable, b.reachable);
    for col in DEFAULT_COLUMNS {
        match (a.value(col), b.value(col)) {
            (Value::Float64(Some(x)), Value::Float64(Some(y))) => {
                let tol = match col {
                    // min_eig may cross zero: relative to ‖ξ²K − 4N‖ (~10³ here)
                    Column::MIN_EIG => 1e-10 * (y.abs() + 1e3),
                    Column::MARGIN => 1e-10 * (y.abs() + 4.0),
                    _ => 1e-10 * y.abs().max(1e-12),
                };
                assert!(
                    (x - y).abs() <= tol,
                    "{} at pose {id} ({}): fast ({how}) {x} vs full {y}",
                    col.name(),
                    frame.name()
                );
            }
            (x, y) => assert_eq!(x, y, "{} at pose {id} ({how})", col.name()),
        }
    }
}

#[test]
fn fast_kernel_equals_the_full_analysis_in_every_frame() {
    let p = Platform::default();
    for frame in [FrameChoice::Com, FrameChoice::Base, FrameChoice::Platform] {
        let n = compare(&p, frame, "x=-0.25:0.25:7,y=-0.25:0.25:7,z=0.5:0.75:3,roll=-10:10:3,yaw=-30:30:3");
        assert!(n > 100, "{n} reachable poses compared");
        // fine lines: long warm-start chains
        compare(&p, frame, "x=-0.1:0.1:4,y=-0.1:0.1:3,roll=-5:5:3,yaw=-15:15:91");
    }
    let mut r = rng(60);
    for _ in 0..4 {
        let p = random_platform(&mut r, true);
        compare(&p, FrameChoice::Com, "x=-0.05:0.05:4,y=-0.05:0.05:4,pitch=-5:5:3,yaw=-20:20:4");
    }
}

#[test]
fn the_fast_kernel_is_used_only_where_it_can_serve() {
    let p = Platform::default();
    assert!(Evaluator::new(p.clone(), FrameChoice::Com, &parse_columns("legs").unwrap()).is_fast());
    assert!(Evaluator::new(p.clone(), FrameChoice::Com, &parse_columns("modes").unwrap()).is_fast());
    let mut r = rng(61);
    // non-proportional leg dampers: the general path, but not for the design group's search
    let np = random_platform(&mut r, false);
    assert!(Evaluator::new(np.clone(), FrameChoice::Com, &DEFAULT_COLUMNS).is_fast());
    assert!(!Evaluator::new(np, FrameChoice::Com, &parse_columns("design").unwrap()).is_fast());
}

/// A grid with unreachable poses inside warm-start blocks and lines of several lengths.
const SPLIT_GRID: &str = "x=-0.3:0.3:9,y=-0.1:0.1:3,z=0.55:0.7:2,roll=-4:4:3,yaw=-20:20:37";

fn rows(ev: &Evaluator, g: &Grid, ids: std::ops::Range<u64>) -> Vec<Row> {
    let mut out = Vec::new();
    ev.evaluate_ids(g, ids, &mut out).unwrap();
    out
}

#[test]
fn evaluate_ids_gives_the_same_rows_for_any_split_of_the_ids() {
    let p = Platform::default();
    let g = Grid::parse(SPLIT_GRID, p.home()).unwrap();
    let n = g.pose_count();
    let mut r = rng(62);
    for frame in [FrameChoice::Com, FrameChoice::Base] {
        let ev = Evaluator::new(p.clone(), frame, &DEFAULT_COLUMNS);
        let whole = rows(&ev, &g, 0..n);
        let reachable = whole.iter().filter(|r| r.reachable).count();
        assert!(reachable > 100 && reachable < whole.len(), "{reachable} of {n} reachable");
        // random splits, appended into one vector
        for _ in 0..20 {
            let mut cuts: Vec<u64> = (0..r.random_range(1..40)).map(|_| r.random_range(0..=n)).collect();
            cuts.extend([0, n]);
            cuts.sort_unstable();
            let mut out = Vec::new();
            for w in cuts.windows(2) {
                ev.evaluate_ids(&g, w[0]..w[1], &mut out).unwrap();
            }
            assert!(out == whole, "split at {cuts:?}");
        }
        // ranges starting inside a block, at its start, and single ids
        for lo in [1, WARM_BLOCK - 1, WARM_BLOCK, WARM_BLOCK + 1, 3 * WARM_BLOCK + 17, n - 1] {
            for len in [1, 2, 5, WARM_BLOCK, 3 * WARM_BLOCK] {
                let hi = n.min(lo + len);
                assert!(rows(&ev, &g, lo..hi) == whole[lo as usize..hi as usize], "{lo}..{hi}");
            }
        }
        for _ in 0..200 {
            let id = r.random_range(0..n);
            assert!(rows(&ev, &g, id..id + 1)[0] == whole[id as usize], "pose {id}");
        }
    }
}

#[test]
fn evaluate_ids_warm_starts_and_every_iteration_settles() {
    let p = Platform::default();
    let g = Grid::parse("x=-0.1:0.1:5,y=-0.1:0.1:5,yaw=-10:10:40", p.home()).unwrap();
    let ev = Evaluator::new(p.clone(), FrameChoice::Com, &DEFAULT_COLUMNS);
    reset_iteration_stats();
    let cold: Vec<Row> = (0..g.pose_count()).map(|id| ev.evaluate_id(&g, id).unwrap()).collect();
    let cold_stats = iteration_stats();
    reset_iteration_stats();
    let warm = rows(&ev, &g, 0..g.pose_count());
    let warm_stats = iteration_stats();
    for (a, b) in warm.iter().zip(&cold) {
        same_values(a, b, FrameChoice::Com, "warm vs cold");
    }
    if cfg!(debug_assertions) {
        // the counters exist in builds with debug assertions only
        assert_eq!(cold_stats.unsettled + warm_stats.unsettled, 0, "{cold_stats:?} {warm_stats:?}");
        assert_eq!(cold_stats.warm_accepted + cold_stats.warm_rejected, 0, "{cold_stats:?}");
        assert_eq!(cold_stats.eigenvalues, warm_stats.eigenvalues);
        let per = |s: stewart_vib::internals::IterationStats| s.evaluations as f64 / s.eigenvalues as f64;
        assert!(per(warm_stats) < 0.7 * per(cold_stats), "warm {warm_stats:?} vs cold {cold_stats:?}");
        assert!(warm_stats.warm_accepted > 10 * warm_stats.warm_rejected, "{warm_stats:?}");
    }
}

#[test]
fn evaluate_ids_errors_and_the_full_analysis_path() {
    let p = Platform::default();
    let g = Grid::parse("x=-0.3:0.3:5,yaw=-10:10:5", p.home()).unwrap();
    let n = g.pose_count();
    // the full-analysis path: per pose, the same rows as `evaluate`
    let modes = Evaluator::reference(p.clone(), FrameChoice::Com);
    let got = rows(&modes, &g, 3..n);
    let want: Vec<Row> = (3..n).map(|id| modes.evaluate_id(&g, id).unwrap()).collect();
    assert!(got == want);
    assert!(
        got.iter().any(|r| !r.reachable) && got.iter().any(|r| r.values.as_ref().is_some_and(|v| v.modes.is_some()))
    );
    // ids beyond the grid: an error naming them, `out` untouched
    for ev in [&modes, &Evaluator::new(p.clone(), FrameChoice::Com, &DEFAULT_COLUMNS)] {
        let mut out = rows(ev, &g, 0..2);
        let err = ev.evaluate_ids(&g, n - 1..n + 1, &mut out).unwrap_err().to_string();
        assert!(err.contains("pose ids") && err.contains(&format!("{}", n + 1)), "{err}");
        assert_eq!(out.len(), 2);
        // an empty range is fine anywhere
        ev.evaluate_ids(&g, n + 5..n + 5, &mut out).unwrap();
        assert_eq!(out.len(), 2);
    }
}

/// `evaluate_table` (lanes of arbitrary poses, cold) gives `evaluate`'s rows bit for bit,
/// for the fast kernel in three frames and for the full analysis, with unreachable poses
/// among them and any count (partial last lanes); a non-finite coordinate is an error
/// naming the first such pose, and `out` is left as it was.
#[test]
fn evaluate_table_equals_evaluate_pose_by_pose() {
    let mut r = rng(21);
    let p = Platform::default();
    let coords: Vec<[f64; 6]> = (0..203)
        .map(|_| {
            let w = if r.random_bool(0.2) { 0.4 } else { 0.05 };
            [
                r.random_range(-w..w),
                r.random_range(-w..w),
                p.home().position.z + r.random_range(-w..w),
                r.random_range(-8.0..8.0),
                r.random_range(-8.0..8.0),
                r.random_range(-20.0..20.0),
            ]
        })
        .collect();
    let evaluators = [FrameChoice::Com, FrameChoice::Base, FrameChoice::Platform]
        .map(|f| Evaluator::new(p.clone(), f, &DEFAULT_COLUMNS))
        .into_iter()
        .chain([Evaluator::reference(p.clone(), FrameChoice::Com)]);
    for ev in evaluators {
        // one pose on its own; its pose columns as the table gives them
        let one = |id: u64, c: &[f64; 6]| {
            let mut row = ev.evaluate(id, &Pose::from_array_deg(c)).unwrap();
            row.coordinates_deg = *c;
            row
        };
        for n in [0, 1, 3, 4, 5, 203] {
            let mut got = vec![one(99, &coords[0])];
            ev.evaluate_table_deg(7, &coords[..n], &mut got).unwrap();
            let want: Vec<Row> = coords[..n].iter().zip(7..).map(|(c, id)| one(id, c)).collect();
            assert!(got[1..] == want[..], "{} poses, fast {}, {}", n, ev.is_fast(), ev.frame().name());
        }
        let mut all = Vec::new();
        ev.evaluate_table_deg(0, &coords, &mut all).unwrap();
        assert!(all.iter().any(|r| !r.reachable) && all.iter().any(|r| r.values.is_some()));
        let mut bad = coords[..9].to_vec();
        bad[6][4] = f64::NAN;
        bad[8][0] = f64::INFINITY;
        let mut out = all.clone();
        let err = ev.evaluate_table_deg(100, &bad, &mut out).unwrap_err().to_string();
        assert!(err.contains("pose 106") && err.contains("pitch"), "{err}");
        assert!(out == all);
    }
}

/// The sweep's rows (`evaluate_ids`, `evaluate_table`) are the same bits whether the lanes
/// run on this CPU's SIMD instruction set or on the scalar instance (one lane), in three
/// frames, over a grid with unreachable poses and line wraps inside the warm-start blocks,
/// for random splits of the ids.
#[test]
fn rows_are_the_same_bits_on_every_instruction_set() {
    let mut r = rng(22);
    let p = Platform::default();
    let g = Grid::parse("x=-0.35:0.35:9,y=-0.2:0.2:5,yaw=-30:30:37", p.home()).unwrap();
    for frame in [FrameChoice::Com, FrameChoice::Base, FrameChoice::Platform] {
        let simd = Evaluator::new(p.clone(), frame, &DEFAULT_COLUMNS);
        let scalar = simd.clone().with_scalar_lanes();
        let whole = rows(&simd, &g, 0..g.pose_count());
        assert!(whole == rows(&scalar, &g, 0..g.pose_count()), "{}", frame.name());
        assert!(whole.iter().any(|r| !r.reachable) && whole.iter().filter(|r| r.reachable).count() > 500);
        for _ in 0..20 {
            let lo = r.random_range(0..g.pose_count());
            let hi = r.random_range(lo..=g.pose_count());
            assert!(rows(&scalar, &g, lo..hi) == whole[lo as usize..hi as usize], "{lo}..{hi}");
        }
        let coords: Vec<[f64; 6]> = (0..g.pose_count()).map(|id| g.coordinates_deg(id)).collect();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        simd.evaluate_table_deg(0, &coords, &mut a).unwrap();
        scalar.evaluate_table_deg(0, &coords, &mut b).unwrap();
        assert!(a == b, "{}", frame.name());
    }
}
