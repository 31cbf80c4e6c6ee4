//! Direct numerical integration (RK4, small step) of `N z̈ + D ż + K z = 0` after an
//! impulsive wrench, against the modal solution.

use faer::Mat;
use faer::linalg::solvers::Solve;
use stewart_vib::nalgebra::Vector6;
use stewart_vib::{Complex, FrameChoice, Mat6, damped_general, proportional_pair};

use crate::common::{default_with_xi_scale, random_platform, random_pose, rng};

/// RK4 of `ẍ = −N⁻¹(D ẋ + K x)` from `x(0) = 0`, `ẋ(0) = N⁻¹ J`; samples at `times`.
fn rk4(k: &Mat6, d: &Mat6, n: &Mat6, j: &Vector6<f64>, h: f64, times: &[f64]) -> Vec<Vector6<f64>> {
    let ninv = n.try_inverse().unwrap();
    let f = |x: &Vector6<f64>, v: &Vector6<f64>| -(ninv * (d * v + k * x));
    let (mut x, mut v) = (Vector6::zeros(), ninv * j);
    let mut t = 0.0;
    let mut out = Vec::new();
    for &target in times {
        let steps = ((target - t) / h).round() as usize;
        for _ in 0..steps {
            let (k1x, k1v) = (v, f(&x, &v));
            let (k2x, k2v) = (v + k1v * (h / 2.0), f(&(x + k1x * (h / 2.0)), &(v + k1v * (h / 2.0))));
            let (k3x, k3v) = (v + k2v * (h / 2.0), f(&(x + k2x * (h / 2.0)), &(v + k2v * (h / 2.0))));
            let (k4x, k4v) = (v + k3v * h, f(&(x + k3x * h), &(v + k3v * h)));
            x += (k1x + k2x * 2.0 + k3x * 2.0 + k4x) * (h / 6.0);
            v += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
        }
        t += steps as f64 * h;
        out.push(x);
    }
    out
}

const TIMES: [f64; 4] = [0.001, 0.004, 0.01, 0.02];
const STEP: f64 = 2e-7;

#[test]
fn impulse_response_matches_the_harmonic_screw_expansion() {
    // proportional damping: z(t) = Σ sᵢ qᵢ(t), qᵢ(t) = (sᵢᵀJ)(e^{λ₊t} − e^{λ₋t})/(λ₊ − λ₋)
    let mut r = rng(30);
    for scale in [0.5, 1.0, 2.0] {
        let p = default_with_xi_scale(scale);
        let pose = random_pose(&mut r);
        let a = p.analyze(&pose, FrameChoice::Com).unwrap();
        let xi = p.legs().proportional_xi().unwrap();
        let j = Vector6::new(3.0, -2.0, 1.0, 400.0, 250.0, -600.0); // N m s, N s
        let sim = rk4(&a.stiffness, &a.damping, &a.inertia, &j, STEP, &TIMES);
        for (t, zs) in TIMES.iter().zip(&sim) {
            let mut z = Vector6::zeros();
            for i in 0..6 {
                let s = a.modes.screws.column(i);
                let (lp, lm) = proportional_pair(a.modes.frequencies_rad_s[i], xi);
                let q = ((lp * *t).exp() - (lm * *t).exp()) / (lp - lm) * s.dot(&j);
                z += s * q.re;
            }
            assert!((z - zs).norm() <= 1e-7 * zs.norm(), "ξ×{scale}, t={t}: modal {z} vs RK4 {zs}");
        }
    }
}

#[test]
fn impulse_response_matches_the_twelve_eigen_solutions_without_proportional_damping() {
    let mut r = rng(31);
    for case in 0..6 {
        // half of them with massive legs and joint stiffness and friction
        let p = if case < 3 { random_platform(&mut r, false) } else { crate::struts::random_strut_platform(&mut r) };
        let pose = random_pose(&mut r);
        let a = p.analyze(&pose, FrameChoice::Com).unwrap();
        let sol = damped_general(&a.stiffness, &a.damping, &a.inertia).unwrap();
        let j = Vector6::new(-1.0, 2.0, 0.5, 300.0, -100.0, 500.0);
        let v0 = a.inertia.try_inverse().unwrap() * j;
        // state eigenvectors (z; λz); coefficients from V c = (0; v0)
        let v = Mat::<Complex>::from_fn(12, 12, |row, col| {
            let (l, z) = &sol.pairs[col];
            if row < 6 { z[row] } else { l * z[row - 6] }
        });
        let rhs = Mat::<Complex>::from_fn(12, 1, |row, _| Complex::new(if row < 6 { 0.0 } else { v0[row - 6] }, 0.0));
        let c = v.partial_piv_lu().solve(&rhs);
        let sim = rk4(&a.stiffness, &a.damping, &a.inertia, &j, STEP, &TIMES);
        for (t, zs) in TIMES.iter().zip(&sim) {
            let z = Vector6::from_fn(|i, _| {
                sol.pairs.iter().enumerate().map(|(m, (l, zm))| c[(m, 0)] * (l * *t).exp() * zm[i]).sum::<Complex>().re
            });
            assert!((z - zs).norm() <= 1e-7 * zs.norm(), "t={t}: modal {z} vs RK4 {zs}");
        }
    }
}
