//! Unit tests of the certificate's parts: the model against the reference eigen-solver, the
//! remainder `r_J` against the linearisation's actual error, the bound of one box against
//! sampled values in it (tiny and large boxes), unreachable cells, and the box parser.

use super::bound::{Cell, Linearised, Relaxation, Stroke};
use super::local::Rng;
use super::model::Model;
use super::*;
use crate::math::{Mat3, Mat6, Vec3};
use crate::platform::{Legs, Payload};

/// The default geometry with every joint moved, per-leg stiffness, an offset centre of mass
/// and rotated principal axes.
pub(super) fn asymmetric() -> Platform {
    let d = Platform::default();
    let mut rng = Rng::new(7);
    let a = d.base_joints().map(|x| x + Vec3::new(rng.sym(), rng.sym(), 0.2 * rng.sym()) * 0.03);
    let b = d.platform_joints().map(|x| x + Vec3::new(rng.sym(), rng.sym(), 0.2 * rng.sym()) * 0.03);
    let q = nalgebra::Rotation3::new(Vec3::new(0.3, -0.2, 0.5));
    let ic = q.matrix() * Mat3::from_diagonal(&Vec3::new(1.5, 2.2, 3.1)) * q.matrix().transpose();
    let payload = Payload::new(42.0, Vec3::new(0.04, -0.03, 0.08), ic).unwrap();
    let k = [1.6e7, 2.0e7, 2.4e7, 1.8e7, 2.2e7, 2.1e7];
    let legs = Legs::new(k, k.map(|k| k * 4e-3), Some(0.55), Some(0.85)).unwrap();
    Platform::new("asymmetric", a, b, payload, legs, *d.home()).unwrap()
}

fn reference_mu(p: &Platform, c: &[f64; 6]) -> (f64, bool) {
    p.reference_mu(c).unwrap()
}

fn random_in(rng: &mut Rng, lo: &[f64; 6], hi: &[f64; 6]) -> [f64; 6] {
    std::array::from_fn(|j| lo[j] + 0.5 * (rng.sym() + 1.0) * (hi[j] - lo[j]))
}

#[test]
fn model_mu_is_the_reference_mu_min() {
    for p in [Platform::default(), asymmetric()] {
        let model = Model::new(&p);
        let mut rng = Rng::new(11);
        for _ in 0..300 {
            let c =
                random_in(&mut rng, &[-0.15, -0.15, 0.5, -20.0, -20.0, -40.0], &[0.15, 0.15, 0.8, 20.0, 20.0, 40.0]);
            let ours = model.mu_at_deg(&c);
            let (mu, reachable) = reference_mu(&p, &c);
            assert_eq!(ours.reachable, reachable, "{c:?}");
            assert!((ours.mu_min - mu).abs() <= 1e-10 * mu, "{c:?}: {} vs {mu}", ours.mu_min);
        }
    }
}

/// `‖J(c + t) − J₀ − Σ tⱼJⱼ‖₂ ≤ r_J` at sampled points of boxes from tiny to large (and
/// the bound is not vacuous: within a modest factor of the worst sampled error on the
/// larger boxes).
#[test]
fn remainder_bounds_the_linearisation_error() {
    for p in [Platform::default(), asymmetric()] {
        let model = Model::new(&p);
        let mut rng = Rng::new(5);
        for &(hp, ha) in &[(1e-6, 1e-5), (1e-3, 0.05), (0.01, 1.0), (0.05, 5.0), (0.1, 10.0), (0.2, 25.0)] {
            for _ in 0..8 {
                let c =
                    random_in(&mut rng, &[-0.05, -0.05, 0.58, -5.0, -5.0, -5.0], &[0.05, 0.05, 0.66, 5.0, 5.0, 5.0]);
                let lo: [f64; 6] = std::array::from_fn(|j| if j < 3 { c[j] - hp } else { (c[j] - ha).to_radians() });
                let hi: [f64; 6] = std::array::from_fn(|j| if j < 3 { c[j] + hp } else { (c[j] + ha).to_radians() });
                let cell = Cell { lo, hi };
                let lin = Linearised::new(&model, &cell);
                if !lin.remainder.is_finite() {
                    assert!(hp >= 0.2, "a leg may vanish only in the largest box");
                    continue;
                }
                let mut worst = 0.0f64;
                for s in 0..200 {
                    // corners (where the error is largest) and random points
                    let t: [f64; 6] =
                        std::array::from_fn(
                            |j| {
                                if s < 64 { if s >> j & 1 == 1 { 1.0 } else { -1.0 } } else { rng.sym() }
                            },
                        );
                    let q: [f64; 6] = std::array::from_fn(|j| lin.centre[j] + t[j] * lin.half[j]);
                    let legs = model.legs_at(&q, false);
                    let v = std::array::from_fn(|i| legs.e[i] / legs.len[i]);
                    let exact = model.jacobian(&v);
                    let mut approx = lin.j0;
                    for j in 0..6 {
                        approx += lin.dj[j] * t[j];
                    }
                    let err: Mat6 = exact - approx;
                    let e2 = err.singular_values().max();
                    worst = worst.max(e2);
                    // rounding of the 6×6 arithmetic (≪ the slack SLACK·scale of the bound)
                    let fp = 1e-11 * lin.j0.norm();
                    assert!(e2 <= lin.remainder + fp, "box ±{hp} m ±{ha}°: error {e2:e} > r_J {:e}", lin.remainder);
                    // and the third-order remainder after the exact second-order terms
                    for (&(j, k), d) in lin.pairs.iter().zip(&lin.quad) {
                        approx += d * (t[j] * t[k] * if j == k { 0.5 } else { 1.0 });
                    }
                    let e3 = (exact - approx).singular_values().max();
                    assert!(
                        e3 <= lin.third + fp,
                        "box ±{hp} m ±{ha}°: error {e3:e} > third-order bound {:e}",
                        lin.third
                    );
                }
                if hp >= 0.01 {
                    assert!(lin.remainder <= 100.0 * worst, "r_J {:e} vs worst error {worst:e}", lin.remainder);
                }
            }
        }
    }
}

/// The least sampled `μ_min` over the reachable poses of a box (m, deg): random points,
/// the vertices and a pattern search from the best few (`None`: no reachable sample).
fn sampled_min(p: &Platform, lo: [f64; 6], hi: [f64; 6], n: usize) -> Option<f64> {
    let model = Model::new(p);
    let cell = Cell { lo, hi };
    let mut space = Space::new(&model, &cell);
    let mut rng = Rng::new(99);
    let d = space.dim();
    let mut pts = Vec::new();
    for k in 0u32..(1 << d) {
        let u: Vec<f64> = (0..d).map(|j| if k >> j & 1 == 1 { 1.0 } else { -1.0 }).collect();
        pts.push(space.eval(&u));
    }
    for _ in 0..n {
        let u: Vec<f64> = (0..d).map(|_| rng.sym()).collect();
        pts.push(space.eval(&u));
    }
    pts.retain(|p| p.value.reachable);
    pts.sort_by(|a, b| a.value.mu_min.total_cmp(&b.value.mu_min));
    let mut best = pts.first()?.value.mu_min;
    for s in pts.iter().take(4) {
        let q = space.descend(s, &mut rng, 1e-6, 4000);
        best = best.min(q.value.mu_min);
        // the reference at the local minimum
        let (mu, reachable) = reference_mu(p, &q.q);
        assert!(reachable);
        best = best.min(mu);
    }
    Some(best)
}

#[test]
fn box_bound_is_below_sampled_values_and_tight_on_tiny_boxes() {
    for p in [Platform::default(), asymmetric()] {
        let mut rng = Rng::new(3);
        for &(hp, ha) in &[(1e-7, 1e-5), (1e-4, 0.01), (0.01, 1.0), (0.05, 5.0), (0.1, 10.0)] {
            for _ in 0..6 {
                let c =
                    random_in(&mut rng, &[-0.05, -0.05, 0.58, -5.0, -5.0, -5.0], &[0.05, 0.05, 0.66, 5.0, 5.0, 5.0]);
                let lo: [f64; 6] = std::array::from_fn(|j| c[j] - if j < 3 { hp } else { ha });
                let hi: [f64; 6] = std::array::from_fn(|j| c[j] + if j < 3 { hp } else { ha });
                let bound = box_bound(&p, lo, hi);
                let Some(sampled) = sampled_min(&p, lo, hi, 300) else {
                    continue;
                };
                assert!(bound <= sampled, "box ±{hp} m ±{ha}° at {c:?}: bound {bound} > sampled {sampled}");
                if hp <= 1e-4 {
                    assert!(bound >= sampled * (1.0 - 1e-4), "tiny box: bound {bound} far below {sampled}");
                }
            }
        }
    }
}

/// A cell proved unreachable holds no reachable sampled pose; cells straddling the stroke
/// limit are not proved unreachable when a sample in them is reachable.
#[test]
fn unreachable_cells_hold_no_reachable_pose() {
    let p = Platform::default();
    let model = Model::new(&p);
    let mut rng = Rng::new(17);
    let mut unreachable = 0;
    for _ in 0..400 {
        let c = random_in(&mut rng, &[-0.2, -0.2, 0.45, -25.0, -25.0, -40.0], &[0.2, 0.2, 0.85, 25.0, 25.0, 40.0]);
        let hp = 0.002 + 0.03 * (rng.sym() + 1.0);
        let ha = 0.2 + 3.0 * (rng.sym() + 1.0);
        let lo: [f64; 6] = std::array::from_fn(|j| c[j] - if j < 3 { hp } else { ha });
        let hi: [f64; 6] = std::array::from_fn(|j| c[j] + if j < 3 { hp } else { ha });
        let lin = Linearised::new(&model, &Cell { lo: to_rad(&lo), hi: to_rad(&hi) });
        if lin.stroke != Stroke::Unreachable {
            continue;
        }
        unreachable += 1;
        for _ in 0..300 {
            let q = random_in(&mut rng, &lo, &hi);
            assert!(!model.mu_at_deg(&q).reachable, "reachable pose {q:?} in a cell proved unreachable");
        }
    }
    assert!(unreachable > 50, "only {unreachable} unreachable cells tested");
}

/// The vertex test is exact for the concave relaxation: a target just below the least
/// vertex eigenvalue (minus the margin) passes, one just above fails.
#[test]
fn vertex_test_matches_the_vertex_eigenvalues() {
    let p = asymmetric();
    let model = Model::new(&p);
    let cell = Cell { lo: to_rad(&[-0.02, 0.0, 0.6, -2.0, 1.0, -3.0]), hi: to_rad(&[0.01, 0.03, 0.62, 1.0, 2.0, 0.0]) };
    let lin = Linearised::new(&model, &cell);
    let mut r = Relaxation::new(&lin).unwrap();
    r.choose_multipliers(&[]);
    let svd = lin.j0.svd(true, true);
    let q = svd.u.unwrap() * svd.v_t.unwrap();
    let mut least = f64::INFINITY;
    for k in 0..64 {
        let mut m = q.transpose() * lin.j0;
        let sign = |j: usize| if k >> j & 1 == 1 { 1.0 } else { -1.0 };
        for j in 0..6 {
            m += q.transpose() * lin.dj[j] * sign(j);
        }
        for (&(j, l), d) in lin.pairs.iter().zip(&lin.quad) {
            if j != l {
                m += q.transpose() * d * (sign(j) * sign(l));
            }
        }
        let sym = (m + m.transpose()) * 0.5;
        least = least.min(sym.symmetric_eigenvalues().min());
    }
    let t = least - r.margin;
    assert!(r.proves(t * (1.0 - 1e-9)));
    assert!(!r.proves(t * (1.0 + 1e-9)));
}

#[test]
fn pose_box_parse_and_errors() {
    let home = *Platform::default().home();
    let b = PoseBox::parse(" x=-0.1:0.1, yaw=-10:10 ,z=0.62", &home).unwrap();
    assert_eq!(b.lo_deg(), [-0.1, 0.0, 0.62, 0.0, 0.0, -10.0]);
    assert_eq!(b.hi_deg(), [0.1, 0.0, 0.62, 0.0, 0.0, 10.0]);
    assert_eq!(b.named(), [true, false, true, false, false, true]);
    assert_eq!(b.to_string(), "x=-0.1:0.1,y=0,z=0.62,roll=0,pitch=0,yaw=-10:10");
    for (spec, needle) in [
        ("q=0:1", "unknown axis"),
        ("x", "NAME=LO:HI"),
        ("x=0.1:-0.1", "LO must not exceed HI"),
        ("x=a:1", "not a number"),
        ("x=0:inf", "finite"),
        ("x=0:NaN", "finite"),
        ("x=0:1,x=1:2", "twice"),
        ("yaw=0:400", "360"),
        ("", "empty"),
        ("  ", "empty"),
    ] {
        let e = PoseBox::parse(spec, &home).unwrap_err().to_string();
        assert!(e.contains(needle), "{spec}: {e}");
        assert!(e.contains("box"), "{spec}: {e}");
    }
}

#[test]
fn options_are_validated() {
    for tol in [0.0, -1e-3, f64::NAN, f64::INFINITY, 1.0] {
        let e = CertifyOptions::new(tol, 10).unwrap_err().to_string();
        assert!(e.contains("tol"), "{e}");
    }
    assert!(CertifyOptions::new(1e-3, 0).unwrap_err().to_string().contains("max_evals"));
}

#[test]
fn non_proportional_damping_is_refused() {
    let p = Platform::default();
    let mut d = *p.legs().damping().unwrap();
    d[2] *= 1.5;
    let p = p.clone().with_legs(p.legs().with_damping(d).unwrap()).unwrap();
    let b = PoseBox::parse("x=-0.01:0.01", p.home()).unwrap();
    let e = p.certify(&b, &CertifyOptions::default()).unwrap_err().to_string();
    assert!(e.contains("proportional damping only") && e.contains("legs.damping"), "{e}");
}

#[test]
fn unreachable_box_is_an_error() {
    let p = Platform::default();
    let b = PoseBox::parse("z=1.2:1.3", p.home()).unwrap();
    let e = p.certify(&b, &CertifyOptions::default()).unwrap_err().to_string();
    assert!(e.contains("no reachable pose"), "{e}");
}
