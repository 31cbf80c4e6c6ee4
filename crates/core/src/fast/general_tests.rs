//! Tests of the general path: the 12 damped eigenvalues in lanes against faer's general
//! solver on the 12×12 first-order form, against the closed form where `D = ξK`, and the
//! same bits on every instruction set.
//!
//! The reference is faer on the balanced first-order form ([`damped_general`]; on the
//! unbalanced `[[0, I], [−N⁻¹K, −N⁻¹D]]` faer's eigenvalues are off by up to 1e-10
//! relative, measured: the balancing is what makes the comparison at 1e-10 meaningful).
//!
//! How ill-conditioned eigenvalues are handled: an eigenvalue at most `1e-10` relative (or
//! `1e-12` of the spectrum's scale, for one near zero at a nearly singular pose, whose
//! absolute accuracy in any backward-stable solver is that) from faer's is required one by one,
//! except in a cluster — eigenvalues closer than `1e-5` of their size to each other, as at
//! critical damping, where a double real root is a Jordan block whose roots move by
//! `√ε`-sized amounts under round-off in either solver (two critically damped modes of one
//! frequency: measured up to 3e-6 relative). There the cluster's mean (a
//! well-conditioned function of it) is required to `1e-10` and each member to `1e-5`;
//! the tests count such clusters and make sure the random set has some.

use pulp::{Scalar, WithSimd};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use super::*;
use crate::analysis::modes::{damped_general, proportional_pair};
use crate::fast::{Isa, cholesky, congruence};
use crate::math::{Mat6, Vec3};

type Case = (Mat6, Mat6, Mat6);

/// Up to [`MAX_LANES`] cases `(K, D, N)` through the kernel's steps: `N = LLᵀ`,
/// `Ã = L⁻¹KL⁻ᵀ`, `D̃ = L⁻¹DL⁻ᵀ`, then the eigenvalues; the lanes beyond the cases
/// repeat the first (computed, discarded).
struct Solve<'a>(&'a [Case]);

impl WithSimd for Solve<'_> {
    type Output = [Option<[Complex; 12]>; MAX_LANES];
    #[inline(always)]
    fn with_simd<S: Simd>(self, s: S) -> Self::Output {
        let lanes = F::<S>::LANES.min(self.0.len());
        let lower = |pick: fn(&Case) -> &Mat6| -> Lower<S> {
            std::array::from_fn(|r| {
                std::array::from_fn(|c| {
                    let x: [f64; MAX_LANES] =
                        std::array::from_fn(|j| pick(&self.0[if j < lanes { j } else { 0 }])[(r, c)]);
                    F::load(s, &x)
                })
            })
        };
        let (k, d, n) = (lower(|c| &c.0), lower(|c| &c.1), lower(|c| &c.2));
        let (l, inv) = cholesky(s, &n);
        let a = congruence(s, &k, &l, &inv);
        let dt = congruence(s, &d, &l, &inv);
        damped_eigenvalues(s, &a, &dt, std::array::from_fn(|j| j < lanes))
    }
}

/// The eigenvalues of each case, in lanes of the CPU's widest instruction set.
fn solve_lanes(cases: &[Case]) -> Vec<[Complex; 12]> {
    let mut out = Vec::new();
    for chunk in cases.chunks(MAX_LANES) {
        let got = Isa::detect().dispatch(Solve(chunk));
        for (j, _) in chunk.iter().enumerate() {
            // a lane beyond the instruction set's width is solved on its own
            let e = got[j].or_else(|| Solve(std::slice::from_ref(&chunk[j])).with_simd(Scalar::new())[0]);
            out.push(e.unwrap_or_else(|| panic!("case {}: the QR iteration did not converge", out.len())));
        }
    }
    out
}

/// Compare `got` with `want` (any order); returns the number of clusters met.
fn compare(got: &[Complex; 12], want: &[Complex], what: &str) -> usize {
    let scale = want.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let tol = |w: Complex| 1e-10 * w.norm() + 1e-12 * scale;
    // greedy nearest matching
    let mut used = [false; 12];
    let mut pairs = Vec::new();
    for &w in want {
        let (i, _) =
            (0..12).filter(|&i| !used[i]).map(|i| (i, (got[i] - w).norm())).min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
        used[i] = true;
        pairs.push((w, got[i]));
    }
    let mut clusters = 0;
    let mut seen = [false; 12];
    for (a, &(w, g)) in pairs.iter().enumerate() {
        if seen[a] {
            continue;
        }
        let members: Vec<usize> =
            (0..pairs.len()).filter(|&b| (pairs[b].0 - w).norm() <= 1e-5 * w.norm().max(1e-300)).collect();
        if members.len() == 1 {
            assert!((g - w).norm() <= tol(w), "{what}: λ {g} vs faer {w}: {:.2e}", (g - w).norm() / w.norm());
            continue;
        }
        clusters += 1;
        let n = members.len() as f64;
        let mean_w = members.iter().map(|&b| pairs[b].0).sum::<Complex>() / n;
        let mean_g = members.iter().map(|&b| pairs[b].1).sum::<Complex>() / n;
        assert!((mean_g - mean_w).norm() <= tol(mean_w), "{what}: cluster mean {mean_g} vs faer {mean_w}");
        for &b in &members {
            seen[b] = true;
            let (w, g) = pairs[b];
            assert!((g - w).norm() <= 1e-5 * w.norm() + 1e-13 * scale, "{what}: clustered λ {g} vs faer {w}");
        }
    }
    clusters
}

/// A platform-like system: six legs with random joints and directions, stiffness `kᵢ`,
/// dampers `δᵢ` (from `xi(i)`), a payload of random mass, inertia and centre of mass.
fn random_case(r: &mut StdRng, xi: impl Fn(&mut StdRng, usize) -> f64) -> Case {
    let mut k = Mat6::zeros();
    let mut d = Mat6::zeros();
    for i in 0..6 {
        let b = Vec3::new(r.random_range(-0.5..0.5), r.random_range(-0.5..0.5), r.random_range(-0.1..0.1));
        let u = Vec3::new(r.random_range(-1.0..1.0), r.random_range(-1.0..1.0), r.random_range(0.3..1.0)).normalize();
        let m = b.cross(&u);
        let w = nalgebra::Vector6::new(m.x, m.y, m.z, u.x, u.y, u.z);
        let ki = 10f64.powf(r.random_range(5.0..7.0));
        k += w * w.transpose() * ki;
        d += w * w.transpose() * (ki * xi(r, i));
    }
    let mass = 10f64.powf(r.random_range(0.0..3.0));
    let g = Mat6::from_fn(|_, _| r.random_range(-1.0..1.0));
    let mut n = g * g.transpose() * (0.05 * mass);
    for i in 0..3 {
        n[(i, i)] += mass * r.random_range(0.02..0.2);
        n[(i + 3, i + 3)] += mass;
    }
    (k, d, n)
}

/// `μ_max/μ_min`.
fn condition(case: &Case) -> f64 {
    let m = crate::analysis::modes::harmonic_modes(&case.0, &case.2).unwrap();
    m.mu_max() / m.mu_min()
}

fn faer(case: &Case) -> Vec<Complex> {
    damped_general(&case.0, &case.1, &case.2).unwrap().modes.eigenvalues.to_vec()
}

#[test]
fn general_path_matches_faer_on_random_platforms() {
    let mut r = StdRng::seed_from_u64(14);
    let mut cases = Vec::new();
    while cases.len() < 10_000 {
        let t = cases.len();
        let case = random_case(&mut r, |r, i| match t % 4 {
            // light, unequal dampers
            0 => 10f64.powf(r.random_range(-5.0..-3.0)),
            // anything from light to heavy (over-damped poses)
            1 => 10f64.powf(r.random_range(-5.0..-1.0)),
            // some legs without a damper (D singular)
            2 if i % 2 == 0 => 0.0,
            2 => 10f64.powf(r.random_range(-4.0..-2.0)),
            // all heavy: over-damped
            _ => 10f64.powf(r.random_range(-1.5..-0.5)),
        });
        // nearly singular poses apart (below)
        if condition(&case) <= 1e3 {
            cases.push(case);
        }
    }
    let got = solve_lanes(&cases);
    let mut clusters = 0;
    let mut all_real = 0;
    for (t, (case, g)) in cases.iter().zip(&got).enumerate() {
        let want = faer(case);
        clusters += compare(g, &want, &format!("case {t}"));
        all_real += usize::from(want.iter().all(|l| l.im == 0.0));
    }
    assert!(all_real > 100, "the set has over-damped cases ({all_real})");
    eprintln!("{clusters} clusters, {all_real} over-damped of {}", cases.len());
}

/// `D = ξK` has the closed form `λ = −μ²ξ/2 ± (μ/2)√(μ²ξ² − 4)` per harmonic screw:
/// including repeated frequencies (an axisymmetric payload on a symmetric layout) and
/// critical damping `ξμᵢ = 2` (a double real root, a Jordan block).
#[test]
fn general_path_matches_the_closed_form_with_proportional_damping() {
    let mut r = StdRng::seed_from_u64(7);
    let mut cases = Vec::new();
    let mut closed = Vec::new();
    for t in 0..2_000 {
        // K = N^{1/2} Q diag(μ²) Qᵀ N^{1/2} with chosen μ
        let mut mu: [f64; 6] = std::array::from_fn(|_| 10f64.powf(r.random_range(1.0..3.0)));
        if t % 3 == 0 {
            // repeated pairs
            (mu[1], mu[3]) = (mu[0], mu[2]);
        }
        let q = Mat6::from_fn(|_, _| r.random_range(-1.0..1.0)).qr().q();
        let g = Mat6::from_fn(|_, _| r.random_range(-1.0..1.0));
        let n = g * g.transpose() + Mat6::identity();
        let l = n.cholesky().unwrap().l();
        let k = l * q * Mat6::from_diagonal(&mu.map(|m| m * m).into()) * q.transpose() * l.transpose();
        let k = (k + k.transpose()) * 0.5;
        let xi = match t % 4 {
            // critically damped mode
            0 => 2.0 / mu[r.random_range(0..6)],
            1 => r.random_range(1e-4..1e-2),
            _ => 10f64.powf(r.random_range(-4.0..-1.0)),
        };
        cases.push((k, k * xi, n));
        closed.push(mu.iter().flat_map(|&m| <[Complex; 2]>::from(proportional_pair(m, xi))).collect::<Vec<_>>());
    }
    let got = solve_lanes(&cases);
    let mut clusters = 0;
    for (t, (g, want)) in got.iter().zip(&closed).enumerate() {
        clusters += compare(g, want, &format!("proportional case {t}"));
    }
    assert!(clusters >= 500, "critical damping and repeated pairs met ({clusters})");
}

/// Each lane's eigenvalues are the same bits as the scalar instance's, whatever the other
/// lanes hold.
#[test]
fn general_path_lanes_are_the_scalar_bits() {
    let mut r = StdRng::seed_from_u64(3);
    let cases: Vec<Case> =
        (0..400).map(|_| random_case(&mut r, |r, _| 10f64.powf(r.random_range(-5.0..-1.0)))).collect();
    let lanes = solve_lanes(&cases);
    for (t, case) in cases.iter().enumerate() {
        let one = Solve(std::slice::from_ref(case)).with_simd(Scalar::new())[0].unwrap();
        for (a, b) in lanes[t].iter().zip(&one) {
            assert_eq!((a.re.to_bits(), a.im.to_bits()), (b.re.to_bits(), b.im.to_bits()), "case {t}");
        }
    }
}

/// A lane that is not live, or whose matrix is not finite, gives `None`, never a panic.
#[test]
fn general_path_refuses_non_finite_lanes() {
    let mut r = StdRng::seed_from_u64(5);
    let good = random_case(&mut r, |_, _| 1e-3);
    let mut bad = good;
    bad.0[(2, 3)] = f64::NAN;
    bad.0[(3, 2)] = f64::NAN;
    let got = Solve(&[bad]).with_simd(Scalar::new());
    assert!(got[0].is_none());
    assert!(got[1..].iter().all(Option::is_none));
}

/// Nearly singular poses (`μ_max/μ_min` from 1e3 to 1e6, where the sweep flags a pose
/// singular): the least frequencies' eigenvalues are ill-conditioned in the first-order
/// form (their eigenvectors' velocity halves are `μ_min/ω` of their position halves, so
/// their condition number is about `ω/μ_min`). Each eigenvalue is required to
/// `1e-10|λ| + 1e-12·max|λ|·(max|λ|/|λ|)`: the first-order bound with that condition number.
#[test]
fn general_path_matches_faer_at_nearly_singular_poses() {
    let mut r = StdRng::seed_from_u64(15);
    let mut met = 0;
    for t in 0..200_000 {
        let case = random_case(&mut r, |r, _| 10f64.powf(r.random_range(-5.0..-1.0)));
        let c = condition(&case);
        if !(1e3..1e6).contains(&c) {
            continue;
        }
        met += 1;
        let got = solve_lanes(std::slice::from_ref(&case))[0];
        let want = faer(&case);
        let scale = want.iter().map(|l| l.norm()).fold(0.0, f64::max);
        for w in &want {
            let e = got.iter().map(|g| (g - w).norm()).fold(f64::INFINITY, f64::min);
            let tol = 1e-10 * w.norm() + 1e-12 * scale * (scale / w.norm().max(1e-300)).min(1e6);
            assert!(e <= tol, "case {t} (μ_max/μ_min = {c:.1e}): λ {w} off by {e:.2e} > {tol:.2e}");
        }
        if met == 200 {
            break;
        }
    }
    assert!(met >= 50, "nearly singular cases met: {met}");
}
