//! Over-damping: `ξ²K − 4N ≻ 0` ⇔ `ξμ_min > 2` ⇔ all 12 eigenvalues real; Duffin's
//! certificate; the eigenstiffness test of positive definiteness against Cholesky.

use rand::RngExt;
use stewart_vib::{
    FrameChoice, Mat6, Platform, damped_general, eigenstiffnesses, leg_wise_terms, overdamping_matrix, q0,
    reciprocal_product,
};

use crate::common::{default_with_xi_scale, random_pose, rng};

#[test]
fn three_criteria_of_over_damping_agree_on_both_sides() {
    let mut r = rng(40);
    let (mut over, mut under) = (0, 0);
    for case in 0..60 {
        let scale = [0.9, 0.96, 1.0, 1.05, 1.2][case % 5];
        let p = default_with_xi_scale(scale);
        let pose = random_pose(&mut r);
        let a = p.analyze(&pose, FrameChoice::Com).unwrap();
        let xi = p.legs().proportional_xi().unwrap();
        let margin = a.overdamping.margin.unwrap();
        if margin.abs() < 1e-6 {
            continue; // on the boundary a real double root is a coin toss for any solver
        }
        let m = overdamping_matrix(&a.stiffness, &a.inertia, xi);
        let chol = m.cholesky().is_some();
        let general = damped_general(&a.stiffness, &a.damping, &a.inertia).unwrap();
        let all_real = general.modes.eigenvalues.iter().all(|l| l.im == 0.0);
        let es = eigenstiffnesses(&m).unwrap();
        assert_eq!(margin > 0.0, xi * a.modes.mu_min() > 2.0);
        assert_eq!(chol, margin > 0.0, "case {case}: Cholesky of ξ²K−4N vs ξμ_min > 2 (margin {margin})");
        assert_eq!(a.overdamping.min_eig.unwrap() > 0.0, margin > 0.0, "sign of min_eig");
        assert_eq!(all_real, margin > 0.0, "case {case}: all 12 eigenvalues real vs margin {margin}");
        assert_eq!(es.positive_definite, margin > 0.0, "eigenstiffness test");
        assert_eq!(a.overdamping.overdamped, margin > 0.0);
        // the leg-wise form, on the principal screws of ξ²K − 4N
        if let Some(s) = es.screws {
            let terms = leg_wise_terms(&a.wrenches, &a.leg_stiffness, &a.inertia, xi, &s);
            assert_eq!(terms.iter().all(|(l, r)| l > r), margin > 0.0, "leg-wise condition");
        }
        if margin > 0.0 { over += 1 } else { under += 1 }
    }
    assert!(over > 5 && under > 5, "both sides sampled: {over} over-damped, {under} not");
}

fn random_spd(r: &mut rand::rngs::StdRng) -> Mat6 {
    let a = Mat6::from_fn(|_, _| r.random_range(-1.0..1.0));
    a * a.transpose() + Mat6::identity() * 0.05
}

#[test]
fn eigenstiffness_test_agrees_with_cholesky() {
    let mut r = rng(41);
    let p = default_with_xi_scale(0.05); // lightly damped: ξ²K − 4N ≈ −4N
    let a = p.analyze(p.home(), FrameChoice::Com).unwrap();
    let light = overdamping_matrix(&a.stiffness, &a.inertia, p.legs().proportional_xi().unwrap());
    let mut cases: Vec<(&str, Mat6)> =
        vec![("−I", -Mat6::identity()), ("I", Mat6::identity()), ("lightly damped ξ²K−4N", light)];
    for _ in 0..30 {
        let s = random_spd(&mut r);
        cases.push(("PD", s));
        cases.push(("ND", -s));
        let b = Mat6::from_fn(|_, _| r.random_range(-1.0..1.0));
        cases.push(("indefinite", b + b.transpose()));
    }
    for (what, m) in cases {
        let es = eigenstiffnesses(&m).unwrap();
        let chol = m.cholesky().is_some();
        assert_eq!(es.positive_definite, chol, "{what}: eigenstiffness test vs Cholesky");
        if what == "ND" || what == "−I" || what == "lightly damped ξ²K−4N" {
            // the trap: three positive and three negative γ, and yet not positive definite
            let pos = es.values.iter().filter(|g| g.im == 0.0 && g.re > 0.0).count();
            let neg = es.values.iter().filter(|g| g.im == 0.0 && g.re < 0.0).count();
            assert_eq!((pos, neg), (3, 3), "{what}: γ signs");
        }
        if let Some(s) = es.screws {
            for i in 0..6 {
                let si = s.column(i).into_owned();
                let res = m * si - q0() * si * es.values[i].re;
                assert!(res.norm() <= 1e-9 * m.norm(), "{what}: M s = γ Q₀ s");
                for j in 0..i {
                    let sj = s.column(j).into_owned();
                    if (es.values[i].re - es.values[j].re).abs() > 1e-6 * m.norm() {
                        assert!(reciprocal_product(&si, &sj).abs() < 1e-8, "{what}: principal screws are reciprocal");
                    }
                }
            }
        }
    }
}

/// The default geometry with non-proportional damping `δᵢ = δ·(1 + 0.4 sin 3i)·scale`.
fn non_proportional(scale: f64) -> Platform {
    let p = Platform::default();
    let d = std::array::from_fn(|i| 8.0e4 * scale * (1.0 + 0.4 * (3.0 * i as f64).sin()));
    let legs = p.legs().with_damping(d).unwrap();
    p.with_legs(legs).unwrap()
}

/// Duffin: over-damped iff some σ < 0 makes `σ²N + σD + K` negative definite. Scan σ on a
/// fine logarithmic grid, independently of the eigenvalues.
fn exists_negative_definite_q(k: &Mat6, d: &Mat6, n: &Mat6) -> bool {
    (0..6000).any(|i| {
        let s = -(10f64).powf(0.5 + 5.0 * f64::from(i) / 6000.0);
        (-(n * (s * s) + d * s + k)).cholesky().is_some()
    })
}

#[test]
fn duffin_certificate_agrees_with_a_scan_and_with_real_eigenvalues() {
    let mut r = rng(42);
    let (mut over, mut under) = (0, 0);
    for case in 0..24 {
        let p = non_proportional([0.4, 0.8, 2.5, 5.0][case % 4]);
        assert!(p.legs().proportional_xi().is_none());
        let pose = random_pose(&mut r);
        let a = p.analyze(&pose, FrameChoice::Com).unwrap();
        assert!(a.overdamping.margin.is_none() && a.overdamping.min_eig.is_none(), "null in the general case");
        let all_real = a.damped.eigenvalues.iter().all(|l| l.im == 0.0);
        let scan = exists_negative_definite_q(&a.stiffness, &a.damping, &a.inertia);
        assert_eq!(a.overdamping.overdamped, scan, "case {case}: certificate vs σ scan");
        assert_eq!(a.overdamping.overdamped, all_real, "case {case}: certificate vs all 12 real");
        if scan { over += 1 } else { under += 1 }
    }
    assert!(over > 3 && under > 3, "{over} over-damped, {under} not");
}

#[test]
fn duffin_certificate_matches_the_margin_with_proportional_damping() {
    let mut r = rng(43);
    for case in 0..20 {
        let p = default_with_xi_scale([0.8, 1.0, 1.3, 3.0][case % 4]);
        let pose = random_pose(&mut r);
        let a = p.analyze(&pose, FrameChoice::Com).unwrap();
        let margin = a.overdamping.margin.unwrap();
        if margin.abs() < 1e-3 {
            continue;
        }
        let g = damped_general(&a.stiffness, &a.damping, &a.inertia).unwrap();
        let cert = stewart_vib::duffin_certificate(&a.stiffness, &a.damping, &a.inertia, &g.modes);
        assert_eq!(cert, margin > 0.0, "case {case}: Duffin vs margin {margin}");
    }
}
