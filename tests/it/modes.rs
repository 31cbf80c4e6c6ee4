//! Harmonic screws and damped eigen-solutions: residuals, the paper's §5 relations, and the
//! proportional closed form against the general 12×12 solver.

use stewart_vib::{
    Complex, FrameChoice, Platform, damped_general, damped_proportional, harmonic_modes, proportional_pair,
};

use crate::common::{assert_close, default_with_xi_scale, random_platform, random_pose, rng};

#[test]
fn default_platform_at_home_matches_the_design_numbers() {
    // the default platform (README, *The platform file*) at its home pose, to the digits given (fixed
    // regression values): legs 0.6857 m, f_min = 83.12 Hz, ζ_min = 1.0446, margin = 0.364
    let p = Platform::default();
    let a = p.analyze(p.home(), FrameChoice::Com).unwrap();
    for l in a.legs.lengths {
        assert!((l - 0.6857).abs() < 5e-5, "leg {l}");
    }
    assert!((a.modes.frequencies_hz()[0] - 83.12).abs() < 0.005);
    assert!((a.damped.zeta_min() - 1.0446).abs() < 5e-5);
    assert!((a.overdamping.margin.unwrap() - 0.364).abs() < 5e-4);
    assert!(a.overdamping.overdamped && a.reachable && !a.singular);
}

#[test]
fn harmonic_screws_solve_the_generalised_problem_and_are_orthogonal() {
    let mut r = rng(20);
    for _ in 0..20 {
        let p = random_platform(&mut r, false);
        let pose = random_pose(&mut r);
        let a = p.analyze(&pose, FrameChoice::Platform).unwrap();
        let (k, n, s) = (a.stiffness, a.inertia, a.modes.screws);
        let ksn = s.transpose() * k * s;
        let nsn = s.transpose() * n * s;
        for i in 0..6 {
            let si = s.column(i);
            let res = k * si - a.modes.mu_squared[i] * (n * si);
            assert!(res.norm() <= 1e-9 * (k * si).norm(), "residual of K s = μ² N s");
            for j in 0..6 {
                let (e_n, e_k) = if i == j { (1.0, a.modes.mu_squared[i]) } else { (0.0, 0.0) };
                assert!((nsn[(i, j)] - e_n).abs() < 1e-9, "sᵢᵀNsⱼ");
                assert!((ksn[(i, j)] - e_k).abs() < 1e-9 * a.modes.mu_squared[5], "sᵢᵀKsⱼ");
            }
        }
        // independently: μ² are the eigenvalues of the non-symmetric N⁻¹K (faer)
        let nk = n.try_inverse().unwrap() * k;
        let m = faer::Mat::<f64>::from_fn(6, 6, |i, j| nk[(i, j)]);
        let mut ev: Vec<f64> = m.eigenvalues().unwrap().iter().map(|c| c.re).collect();
        ev.sort_by(f64::total_cmp);
        for i in 0..6 {
            assert_close(ev[i], a.modes.mu_squared[i], 1e-9, a.modes.mu_squared[5] * 1e-6, "μ² vs eig(N⁻¹K)");
        }
    }
}

#[test]
fn proportional_pairs_obey_product_and_sum() {
    for &mu in &[0.0, 10.0, 499.0, 500.0, 501.0, 2000.0, 1e5] {
        for &xi in &[0.0, 0.001, 0.004, 0.02] {
            let (lp, lm) = proportional_pair(mu, xi);
            let prod = lp * lm;
            let sum = lp + lm;
            assert!(
                (prod - Complex::new(mu * mu, 0.0)).norm() <= 1e-12 * (mu * mu).max(1.0),
                "λ₊λ₋ = μ² at μ={mu}, ξ={xi}"
            );
            assert!((sum - Complex::new(-mu * mu * xi, 0.0)).norm() <= 1e-12 * (mu * mu * xi).max(1.0), "λ₊+λ₋ = −μ²ξ");
            // each root solves λ² + ξμ²λ + μ² = 0
            for l in [lp, lm] {
                let q = l * l + l * (xi * mu * mu) + mu * mu;
                assert!(q.norm() <= 1e-10 * (mu * mu).max(1.0) * (1.0 + xi * mu), "characteristic equation");
            }
        }
    }
}

fn sorted(v: &[Complex]) -> Vec<Complex> {
    let mut v = v.to_vec();
    v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    v
}

#[test]
fn closed_form_equals_the_general_solver_in_the_proportional_case() {
    let mut r = rng(21);
    for case in 0..30 {
        // span under-, critically-near and over-damped poses
        let p = if case % 3 == 0 {
            default_with_xi_scale([0.3, 0.97, 1.0, 3.0][case / 3 % 4])
        } else {
            random_platform(&mut r, true)
        };
        let pose = random_pose(&mut r);
        let a = p.analyze(&pose, FrameChoice::Com).unwrap();
        let xi = p.legs().proportional_xi().unwrap();
        let closed = damped_proportional(&a.modes, xi);
        let general = damped_general(&a.stiffness, &a.damping, &a.inertia).unwrap();
        let scale = closed.eigenvalues.iter().map(|l| l.norm()).fold(0.0, f64::max);
        // near-double real roots (ξμ ≈ 2) split as √ε in a general solver: compare loosely
        // there, tightly elsewhere
        let tol = |l: &Complex| {
            let near_critical = a.modes.frequencies_rad_s.iter().any(|mu| ((xi * mu) - 2.0).abs() < 1e-3);
            if near_critical { 1e-5 * scale } else { 1e-9 * scale.max(l.norm()) }
        };
        for (c, g) in sorted(&closed.eigenvalues).iter().zip(sorted(&general.modes.eigenvalues)) {
            assert!((c - g).norm() <= tol(c), "case {case}: closed {c} vs general {g}");
        }
        for (zc, zg) in closed.damping_ratios.iter().zip(general.modes.damping_ratios) {
            assert_close(*zc, zg, 1e-6, 1e-6, "damping ratio, closed vs general");
        }
        assert_close(closed.decay_min_per_s, general.modes.decay_min_per_s, 1e-7, 1.0, "decay");
    }
}

#[test]
fn eigen_solutions_obey_the_papers_orthogonality_relations() {
    // (λⱼ+λₖ) zⱼᵀNzₖ + zⱼᵀDzₖ = 0 and zⱼᵀKzₖ − λⱼλₖ zⱼᵀNzₖ = 0 for λⱼ ≠ λₖ (plain
    // transposes, no conjugation), with and without proportional damping
    let mut r = rng(22);
    for case in 0..12 {
        let p = random_platform(&mut r, case % 2 == 0);
        let pose = random_pose(&mut r);
        let a = p.analyze(&pose, FrameChoice::Com).unwrap();
        let sol = damped_general(&a.stiffness, &a.damping, &a.inertia).unwrap();
        let q = |x: &[Complex; 6], m: &stewart_vib::Mat6, y: &[Complex; 6]| {
            let mut s = Complex::new(0.0, 0.0);
            for i in 0..6 {
                for j in 0..6 {
                    s += x[i] * y[j] * m[(i, j)];
                }
            }
            s
        };
        for (j, (lj, zj)) in sol.pairs.iter().enumerate() {
            // the eigenvector solves (λ²N + λD + K) z = 0
            let mut res = 0.0f64;
            for i in 0..6 {
                let mut s = Complex::new(0.0, 0.0);
                for c in 0..6 {
                    s += (a.inertia[(i, c)] * lj * lj + a.damping[(i, c)] * lj + a.stiffness[(i, c)]) * zj[c];
                }
                res = res.max(s.norm());
            }
            let znorm = zj.iter().map(Complex::norm_sqr).sum::<f64>().sqrt();
            let scale = lj.norm_sqr() * a.inertia.norm() + lj.norm() * a.damping.norm() + a.stiffness.norm();
            assert!(res <= 1e-10 * scale * znorm, "residual of (λ²N+λD+K)z: {res:e} vs scale {scale:e}");
            for (k, (lk, zk)) in sol.pairs.iter().enumerate() {
                if (lj - lk).norm() <= 1e-6 * lj.norm().max(lk.norm()) || j == k {
                    continue;
                }
                let n = q(zj, &a.inertia, zk);
                let d = q(zj, &a.damping, zk);
                let kk = q(zj, &a.stiffness, zk);
                let s1 = (lj + lk) * n + d;
                let s2 = kk - lj * lk * n;
                let zz = zj.iter().map(Complex::norm_sqr).sum::<f64>().sqrt()
                    * zk.iter().map(Complex::norm_sqr).sum::<f64>().sqrt();
                let (nn, dn, kn) = (a.inertia.norm(), a.damping.norm(), a.stiffness.norm());
                let scale1 = ((lj.norm() + lk.norm()) * nn + dn) * zz;
                let scale2 = (kn + lj.norm() * lk.norm() * nn) * zz;
                assert!(s1.norm() <= 1e-7 * scale1, "case {case}: (λⱼ+λₖ)zⱼᵀNzₖ + zⱼᵀDzₖ = {s1}");
                assert!(s2.norm() <= 1e-7 * scale2, "case {case}: zⱼᵀKzₖ − λⱼλₖzⱼᵀNzₖ = {s2}");
            }
        }
    }
}

#[test]
fn harmonic_modes_reject_a_singular_inertia() {
    let k = stewart_vib::Mat6::identity();
    assert!(harmonic_modes(&k, &stewart_vib::Mat6::zeros()).is_err());
}
