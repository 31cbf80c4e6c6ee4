//! The workspace certificate against poses sampled densely (random, a grid, and a local
//! optimisation from many starts, all by the reference eigen-solver at the pose): no
//! reachable pose has `μ_min` below the certified `μ_lo`, `μ_hi` is attained at the named
//! pose, the bracket reaches the tolerance, the damping it calls sufficient over-damps
//! every sampled pose, and a box through a singular pose is reported singular.

use rand::RngExt;
use rand::rngs::StdRng;
use stewart_vib::nalgebra::{Matrix3, Rotation3, Vector3};
use stewart_vib::{
    Certificate, CertifyOptions, CertifyVerdict, FrameChoice, Legs, Payload, Platform, Pose, PoseBox, harmonic_modes,
};

use crate::common::rng;

/// `μ_min` (rad/s) and reachability at coordinates `c` (m, deg), by the reference model.
fn reference(p: &Platform, c: &[f64; 6]) -> (f64, bool) {
    let m = p.matrices(&Pose::from_array_deg(c), FrameChoice::Com).unwrap();
    (harmonic_modes(&m.stiffness, &m.inertia).unwrap().mu_min(), m.legs.reachable())
}

/// The default geometry with every joint moved, per-leg stiffness, an offset centre of mass
/// and rotated principal axes (proportional damping, ξ = 4 ms).
fn asymmetric() -> Platform {
    let d = Platform::default();
    let mut r = rng(41);
    let mut jitter = |x: &Vector3<f64>| {
        x + Vector3::new(r.random_range(-0.03..0.03), r.random_range(-0.03..0.03), r.random_range(-0.005..0.005))
    };
    let a = d.base_joints().map(|x| jitter(&x));
    let b = d.platform_joints().map(|x| jitter(&x));
    let q = Rotation3::new(Vector3::new(0.3, -0.2, 0.5));
    let ic = q.matrix() * Matrix3::from_diagonal(&Vector3::new(1.5, 2.2, 3.1)) * q.matrix().transpose();
    let payload = Payload::new(42.0, Vector3::new(0.04, -0.03, 0.08), ic).unwrap();
    let k = [1.6e7, 2.0e7, 2.4e7, 1.8e7, 2.2e7, 2.1e7];
    let legs = Legs::new(k, k.map(|k| k * 4e-3), Some(0.55), Some(0.85)).unwrap();
    Platform::new("asymmetric", a, b, payload, legs, *d.home()).unwrap()
}

/// A pose of the box at unit coordinates `u ∈ [−1, 1]⁶` (pinned axes ignore theirs).
fn at(b: &PoseBox, u: &[f64; 6]) -> [f64; 6] {
    let (lo, hi) = (b.lo_deg(), b.hi_deg());
    std::array::from_fn(|j| {
        let v = 0.5 * (lo[j] + hi[j]) + 0.5 * u[j].clamp(-1.0, 1.0) * (hi[j] - lo[j]);
        v.clamp(lo[j], hi[j])
    })
}

/// A local search by the reference model, independent of the certificate's own: compass
/// steps along the axes and along every pair of axes (both diagonals), halving the step on
/// failure; unreachable poses rejected.
fn local_min(p: &Platform, b: &PoseBox, start: [f64; 6]) -> (f64, [f64; 6]) {
    let mut u = start;
    let mut best = reference(p, &at(b, &u));
    assert!(best.1);
    let mut dirs: Vec<[f64; 6]> = Vec::new();
    for j in 0..6 {
        let mut d = [0.0; 6];
        d[j] = 1.0;
        dirs.push(d);
        for k in j + 1..6 {
            for s in [1.0, -1.0] {
                let mut d = [0.0; 6];
                d[j] = std::f64::consts::FRAC_1_SQRT_2;
                d[k] = s * std::f64::consts::FRAC_1_SQRT_2;
                dirs.push(d);
            }
        }
    }
    let mut step = 0.2;
    while step > 1e-6 {
        let mut moved = false;
        for d in &dirs {
            for s in [1.0, -1.0] {
                let t: [f64; 6] = std::array::from_fn(|j| (u[j] + s * step * d[j]).clamp(-1.0, 1.0));
                let v = reference(p, &at(b, &t));
                if v.1 && v.0 < best.0 {
                    best = v;
                    u = t;
                    moved = true;
                }
            }
        }
        if !moved {
            step *= 0.5;
        }
    }
    (best.0, at(b, &u))
}

/// Every check of a certificate against dense sampling: random poses, a grid of `grid`
/// values per named axis, and local searches from the best `starts` samples.
fn check_sound(p: &Platform, spec: &str, tol: f64, samples: usize, grid: usize, starts: usize) -> Certificate {
    let b = PoseBox::parse(spec, p.home()).unwrap();
    let c = p.certify(&b, &CertifyOptions::new(tol, 2_000_000).unwrap()).unwrap();
    assert!(c.mu_lower_rad_s > 0.0 && c.mu_lower_rad_s <= c.mu_upper_rad_s, "{c:?}");
    // μ_hi is attained: the reference at the named pose, which is in the box and reachable
    let (mu, reachable) = reference(p, &c.worst_pose_deg);
    assert!(reachable, "worst pose {:?} unreachable", c.worst_pose_deg);
    assert!((mu - c.mu_upper_rad_s).abs() <= 1e-12 * mu, "{mu} vs {}", c.mu_upper_rad_s);
    for j in 0..6 {
        assert!(b.lo_deg()[j] <= c.worst_pose_deg[j] && c.worst_pose_deg[j] <= b.hi_deg()[j]);
    }
    // the bracket of ξ_req and the verdict follow from the bracket of μ
    assert_eq!(c.xi_req_lower_s, 2.0 / c.mu_upper_rad_s);
    assert_eq!(c.xi_req_upper_s, 2.0 / c.mu_lower_rad_s);
    let xi = p.legs().proportional_xi().unwrap();
    let want = if xi * c.mu_lower_rad_s > 2.0 {
        CertifyVerdict::Overdamped
    } else if xi * c.mu_upper_rad_s <= 2.0 {
        CertifyVerdict::NotOverdamped
    } else {
        CertifyVerdict::Undecided
    };
    assert_eq!(c.verdict, want);
    assert!(c.converged && c.gap() <= tol, "gap {} > tol {tol}", c.gap());
    // dense sampling: random, a grid, then local searches from the best
    let mut r: StdRng = rng(2024);
    let named: Vec<usize> = (0..6).filter(|&j| b.lo_deg()[j] < b.hi_deg()[j]).collect();
    let mut pts: Vec<([f64; 6], f64)> = Vec::new();
    let visit = |u: [f64; 6], pts: &mut Vec<([f64; 6], f64)>| {
        let q = at(&b, &u);
        let (mu, ok) = reference(p, &q);
        if ok {
            assert!(mu >= c.mu_lower_rad_s, "pose {q:?}: mu_min {mu} below the certified {}", c.mu_lower_rad_s);
            pts.push((u, mu));
        }
    };
    for _ in 0..samples {
        visit(std::array::from_fn(|_| r.random_range(-1.0..=1.0)), &mut pts);
    }
    let total = grid.pow(named.len() as u32);
    for id in 0..total {
        let mut rem = id;
        let mut u = [0.0; 6];
        for &j in &named {
            u[j] = -1.0 + 2.0 * (rem % grid) as f64 / (grid - 1) as f64;
            rem /= grid;
        }
        visit(u, &mut pts);
    }
    assert!(!pts.is_empty());
    pts.sort_by(|a, b| a.1.total_cmp(&b.1));
    let mut least = pts[0].1;
    for (u, _) in pts.iter().take(starts) {
        let (mu, q) = local_min(p, &b, *u);
        assert!(mu >= c.mu_lower_rad_s, "local minimum {mu} at {q:?} below the certified {}", c.mu_lower_rad_s);
        least = least.min(mu);
    }
    // the damping called sufficient over-damps every sampled pose (reference analysis)
    let d = c.damping_sufficient(p).unwrap();
    let designed = p.clone().with_legs(p.legs().with_damping(d).unwrap()).unwrap();
    for (u, _) in pts.iter().take(50) {
        let a = designed.analyze(&Pose::from_array_deg(&at(&b, u)), FrameChoice::Com).unwrap();
        assert!(a.overdamping.overdamped, "not over-damped with delta = {d:?} at {:?}", at(&b, u));
    }
    eprintln!(
        "{spec}: mu in [{}, {}], sampled least {least} ({} cells, {} evaluations)",
        c.mu_lower_rad_s, c.mu_upper_rad_s, c.cells, c.evaluations
    );
    c
}

/// The default platform on the six-axis box ±0.1 m, z 0.55–0.65 m, ±10°: sound, and the
/// tolerance 1e-3 is reached (the tightness the issue asks for).
#[test]
fn default_six_axis_box_is_sound_and_tight() {
    let p = Platform::default();
    let c = check_sound(&p, "x=-0.1:0.1,y=-0.1:0.1,z=0.55:0.65,roll=-10:10,pitch=-10:10,yaw=-10:10", 1e-3, 3000, 4, 12);
    assert_eq!(c.verdict, CertifyVerdict::NotOverdamped);
}

/// The issue's ±0.1 m, ±10° box at the home height (z pinned): tolerance 1e-3 reached.
#[test]
fn default_box_at_home_height_reaches_the_tolerance() {
    let p = Platform::default();
    check_sound(&p, "x=-0.1:0.1,y=-0.1:0.1,roll=-10:10,pitch=-10:10,yaw=-10:10", 1e-3, 1500, 4, 8);
}

/// An asymmetric platform with an offset centre of mass.
#[test]
fn asymmetric_platform_is_sound() {
    let p = asymmetric();
    check_sound(&p, "x=-0.06:0.04,y=-0.05:0.07,z=0.57:0.64,roll=-6:4,pitch=-3:7,yaw=-8:5", 1e-3, 2000, 4, 10);
}

/// A box that crosses the stroke limit (short legs below z ≈ 0.5 m): its minimum lies on
/// the stroke boundary, which random sampling alone misses; the local searches reach it.
#[test]
fn box_across_the_stroke_limit_is_sound() {
    let p = Platform::default();
    let spec = "x=-0.2:0.2,y=-0.2:0.2,z=0.45:0.6,roll=-15:15,pitch=-15:15";
    let c = check_sound(&p, spec, 1e-3, 3000, 5, 16);
    assert!(c.cells_unreachable > 0, "the box should cross the stroke limit: {c:?}");
    // the worst pose has a leg at its stroke limit
    let legs = p.legs_at(&Pose::from_array_deg(&c.worst_pose_deg));
    let at_limit = legs.lengths.iter().any(|&l| (l - 0.55).abs() < 1e-6 || (l - 0.85).abs() < 1e-6);
    assert!(at_limit, "worst pose not on the stroke boundary: {:?}", legs.lengths);
}

/// A box through the flat (singular) pose of the default geometry without a stroke:
/// `ξ_req = ∞`, the verdict `singular`, and the named pose singular by the reference.
#[test]
fn box_through_a_singular_pose_is_singular() {
    let d = Platform::default();
    let legs = Legs::new([2e7; 6], [8e4; 6], None, None).unwrap();
    let p = d.with_legs(legs).unwrap();
    for spec in ["z=-0.03:0.05,x=-0.01:0.02,yaw=-3:2", "z=-0.2:0.1"] {
        let b = PoseBox::parse(spec, p.home()).unwrap();
        let c = p.certify(&b, &CertifyOptions::default()).unwrap();
        assert_eq!(c.verdict, CertifyVerdict::Singular, "{spec}: {c:?}");
        assert!(c.xi_req_upper_s.is_infinite() && c.xi_req_lower_s.is_infinite());
        assert_eq!(c.mu_lower_rad_s, 0.0);
        assert!(c.damping_sufficient(&p).is_none());
        let a = p.analyze(&Pose::from_array_deg(&c.worst_pose_deg), FrameChoice::Com).unwrap();
        assert!(a.singular, "{spec}: the named pose {:?} is not singular", c.worst_pose_deg);
        assert_eq!(a.overdamping.xi_req_s, None);
    }
}

/// A box whose worst pose is inside it, not at a corner or on a face: on the default
/// platform `μ_min` falls with z, and the highest reachable pose is where all six legs reach
/// `length_max` together, at x = y = yaw = 0, z ≈ 0.7825 m — strictly inside this box, on
/// the stroke boundary (the box's top is unreachable).
const INTERIOR_BOX: &str = "x=-0.02:0.02,y=-0.02:0.02,z=0.65:0.9,yaw=-40:40";

#[test]
fn interior_minimum_is_found_and_sound() {
    let p = Platform::default();
    let spec = INTERIOR_BOX;
    let c = check_sound(&p, spec, 1e-3, 1500, 7, 8);
    let b = PoseBox::parse(spec, p.home()).unwrap();
    for j in 0..6 {
        let (lo, hi) = (b.lo_deg()[j], b.hi_deg()[j]);
        if lo < hi {
            let w = c.worst_pose_deg[j];
            assert!(
                w > lo + 1e-3 * (hi - lo) && w < hi - 1e-3 * (hi - lo),
                "axis {j}: worst {w} on the boundary of [{lo}, {hi}]"
            );
        }
    }
}
