//! Harmonic screws and damped eigen-solutions: residuals, the paper's §5 relations, and the
//! proportional closed form against the general 12×12 solver.

use stewart_vib::{
    Complex, FrameChoice, Platform, damped_general, damped_proportional, harmonic_modes, proportional_pair,
};

use crate::common::{assert_close, default_with_xi_scale, random_platform, random_pose, rng};

/// The default platform at its home pose computed here from its description (README, *The
/// platform file*), without the crate's model: joints of the symmetric generator, leg unit
/// vectors, wrenches `(a × u; u)`, `K = Σ k w wᵀ`, the spatial inertia `N` in the base frame,
/// `μ²` of `K s = μ² N s` by a Cholesky factor of `N` and nalgebra's symmetric eigenvalues,
/// and for proportional damping (`δ = ξ k`) `ζ = ξμ/2` and the margin `ξ²μ₁² − 4`: legs,
/// `f_min`, `ζ_min` and margin.
fn default_platform_at_home_by_hand() -> ([f64; 6], f64, f64, f64) {
    use stewart_vib::nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
    let (rb, rp, gap_b, gap_p) = (0.5, 0.3, 20f64.to_radians(), 20f64.to_radians());
    let (mass, com, inertia) =
        (50.0, Vector3::new(0.0, 0.0, 0.05), Matrix3::from_diagonal(&Vector3::new(2.0, 2.0, 3.5)));
    let (k, delta, home) = (2.0e7, 8.0e4, Vector3::new(0.0, 0.0, 0.6));
    let mut legs = [0.0; 6];
    let mut kk = Matrix6::zeros();
    for pair in 0..3 {
        for (j, sign) in [-1.0, 1.0].into_iter().enumerate() {
            // base pair at 120k° ± gap_b/2, its legs to the platform joints at 120k° ± (60° − gap_p/2)
            let tb = (120.0 * f64::from(pair)).to_radians() + sign * gap_b / 2.0;
            let tp = (120.0 * f64::from(pair)).to_radians() + sign * (60f64.to_radians() - gap_p / 2.0);
            let a = Vector3::new(rb * tb.cos(), rb * tb.sin(), 0.0);
            let b = home + Vector3::new(rp * tp.cos(), rp * tp.sin(), 0.0);
            let leg = b - a;
            legs[2 * pair as usize + j] = leg.norm();
            let u = leg / leg.norm();
            let m = a.cross(&u);
            let w = Vector6::new(m.x, m.y, m.z, u.x, u.y, u.z);
            kk += k * w * w.transpose();
        }
    }
    // N = [[Ic − m C², m C], [m Cᵀ, m I]] with C = [c]×, c the centre of mass at home
    let c = home + com;
    let cx = Matrix3::new(0.0, -c.z, c.y, c.z, 0.0, -c.x, -c.y, c.x, 0.0);
    let mut n = Matrix6::zeros();
    n.fixed_view_mut::<3, 3>(0, 0).copy_from(&(inertia - mass * cx * cx));
    n.fixed_view_mut::<3, 3>(0, 3).copy_from(&(mass * cx));
    n.fixed_view_mut::<3, 3>(3, 0).copy_from(&(mass * cx.transpose()));
    n.fixed_view_mut::<3, 3>(3, 3).copy_from(&(mass * Matrix3::identity()));
    let l_inv = n.cholesky().unwrap().l().try_inverse().unwrap();
    let sym = l_inv * kk * l_inv.transpose();
    let mu2 = (sym + sym.transpose()).scale(0.5).symmetric_eigenvalues().min();
    let (mu, xi) = (mu2.sqrt(), delta / k);
    (legs, mu / (2.0 * std::f64::consts::PI), xi * mu / 2.0, xi * xi * mu2 - 4.0)
}

#[test]
fn default_platform_at_home_matches_the_model_computed_by_hand() {
    let (legs, f_min, zeta_min, margin) = default_platform_at_home_by_hand();
    let p = Platform::default();
    let a = p.analyze(p.home(), FrameChoice::Com).unwrap();
    for (l, want) in a.legs.lengths.iter().zip(legs) {
        assert_close(*l, want, 1e-12, 0.0, "leg length");
    }
    assert_close(a.modes.frequencies_hz()[0], f_min, 1e-9, 0.0, "f_min");
    assert_close(a.damped.zeta_min(), zeta_min, 1e-9, 0.0, "zeta_min");
    assert_close(a.overdamping.margin.unwrap(), margin, 1e-8, 0.0, "margin");
    assert!(a.overdamping.overdamped && a.reachable && !a.singular);
    // the README's numbers are these, to the digits it gives
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let said = format!(
        "legs are {:.4} m long, `f_min = {f_min:.2} Hz`, `zeta_min = {zeta_min:.4}` and `margin = {margin:.3}`",
        legs[0]
    );
    assert!(legs.iter().all(|l| format!("{l:.4}") == format!("{:.4}", legs[0])));
    assert!(readme.replace('\n', " ").contains(&said), "the README does not say: {said}");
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
