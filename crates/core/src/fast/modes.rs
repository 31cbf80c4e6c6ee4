//! The `modes` column group on the fast kernel: all six `μᵢ²`, the damping ratios
//! `ζᵢ = ξμᵢ/2` and the harmonic-screw pitches, per SIMD lane.
//!
//! The symmetric `A` of the kernel (`D^{-1/2} K D^{-1/2}`, or `L⁻¹ K L⁻ᵀ` with massive
//! legs) is diagonalised by cyclic Jacobi rotations in lanes, accumulating the rotations
//! `V`; the harmonic screws are then `D^{-1/2} V` (or `L⁻ᵀ V`) in the com frame, where the
//! pitch, invariant under a change of frame, is read. Jacobi rather than a tridiagonal
//! QL/QR with inverse iteration:
//! - it is branch-free per rotation (a rotation where a lane's entry is zero or negligible
//!   is the identity there, selected, exact), so a lane's rotations depend on its own
//!   matrix only and its bits on neither the instruction set nor the other lanes; a lane
//!   that has converged stays unchanged bit for bit while the others go on;
//! - `V` is a product of rotations, orthogonal to rounding even inside clusters of
//!   (exactly or nearly) repeated `μ²`, so no reorthogonalisation is needed there;
//! - it reaches high relative accuracy on the small eigenvalues (the rotation is skipped
//!   only where the entry is negligible against both diagonal entries).
//!
//! A lane converges when every off-diagonal entry is exactly zero (as the classic cyclic
//! Jacobi stops). A live lane that has not after [`MAX_SWEEPS`] sweeps, or whose values are
//! not finite, gets the full analysis (`harmonic_modes` of its `K`, `N`), as the extremes
//! do (`full_extremes`).

#![allow(
    clippy::inline_always,
    reason = "generic SIMD code must inline into the body `pulp` compiles for the instruction set (lanes.rs)"
)]

use pulp::Simd;

use super::lanes::{F, M, MAX_LANES};
use super::tridiagonal::{Lower, N, lane_matrix};
use super::{Kernel, cholesky};
use crate::analysis::modes::harmonic_modes;
use crate::error::Result;
use crate::math::Mat6;

/// Sweeps before a lane falls back to the full analysis (the platforms' matrices need at
/// most 8, a test).
pub(crate) const MAX_SWEEPS: usize = 12;

/// The per-mode values of one pose, by ascending frequency (as the full analysis orders
/// them, `crate::sweep::evaluator::row_values`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Modes {
    /// `μᵢ/2π`, Hz.
    pub frequencies_hz: [f64; 6],
    /// `ξμᵢ/2`.
    pub damping_ratios: [f64; 6],
    /// `ω·v / ω·ω`, m/rad (`inf` for a pure translation).
    pub pitches_m: [f64; 6],
}

/// The lower triangle's index of the symmetric entry `(r, c)`.
#[inline(always)]
const fn at(r: usize, c: usize) -> (usize, usize) {
    if r >= c { (r, c) } else { (c, r) }
}

/// One Jacobi rotation in the plane `(P, Q)`, `P < Q`, of `a` (lower triangle), accumulated
/// into the columns of `v`. Where `a[Q][P]` is zero or negligible against both diagonal
/// entries (`|a_pp| + 100|a_pq| = |a_pp|`, the same for `q`) nothing changes but that
/// entry, set to zero.
#[inline(always)]
fn rotate<S: Simd, const P: usize, const Q: usize>(a: &mut Lower<S>, v: &mut [[F<S>; N]; N]) {
    let s = a[0][0].simd();
    let zero = F::splat(s, 0.0);
    let one = F::splat(s, 1.0);
    let apq = a[Q][P];
    let (app, aqq) = (a[P][P], a[Q][Q]);
    let g = apq.abs() * 100.0;
    let negligible = (app.abs() + g).le(app.abs()) & (aqq.abs() + g).le(aqq.abs());
    let rot = !(negligible | apq.abs().le(zero));
    // t = tan θ, the smaller root of t² + 2θt − 1 = 0, θ = (a_qq − a_pp)/(2a_pq)
    let theta = (aqq - app) * 0.5 / apq;
    let big = theta.abs().gt(F::splat(s, 1e150));
    let t = M::select(big, F::splat(s, 0.5) / theta.abs(), one / (theta.abs() + (theta * theta + 1.0).sqrt()));
    let t = M::select(theta.lt(zero), -t, t);
    let c = one / (t * t + 1.0).sqrt();
    let sn = t * c;
    let tau = sn / (c + 1.0);
    let tapq = t * apq;
    a[P][P] = M::select(rot, app - tapq, app);
    a[Q][Q] = M::select(rot, aqq + tapq, aqq);
    a[Q][P] = zero;
    for r in 0..N {
        if r == P || r == Q {
            continue;
        }
        let (rp, rq) = (at(r, P), at(r, Q));
        let (g, h) = (a[rp.0][rp.1], a[rq.0][rq.1]);
        a[rp.0][rp.1] = M::select(rot, g - sn * (h + g * tau), g);
        a[rq.0][rq.1] = M::select(rot, h + sn * (g - h * tau), h);
    }
    for row in v.iter_mut() {
        let (g, h) = (row[P], row[Q]);
        row[P] = M::select(rot, g - sn * (h + g * tau), g);
        row[Q] = M::select(rot, h + sn * (g - h * tau), h);
    }
}

/// One cyclic sweep: every plane once, row by row (one call per plane with constant
/// indices, so that every loop is unrolled).
#[inline(always)]
fn sweep<S: Simd>(a: &mut Lower<S>, v: &mut [[F<S>; N]; N]) {
    rotate::<S, 0, 1>(a, v);
    rotate::<S, 0, 2>(a, v);
    rotate::<S, 0, 3>(a, v);
    rotate::<S, 0, 4>(a, v);
    rotate::<S, 0, 5>(a, v);
    rotate::<S, 1, 2>(a, v);
    rotate::<S, 1, 3>(a, v);
    rotate::<S, 1, 4>(a, v);
    rotate::<S, 1, 5>(a, v);
    rotate::<S, 2, 3>(a, v);
    rotate::<S, 2, 4>(a, v);
    rotate::<S, 2, 5>(a, v);
    rotate::<S, 3, 4>(a, v);
    rotate::<S, 3, 5>(a, v);
    rotate::<S, 4, 5>(a, v);
}

/// Where every off-diagonal entry is zero and every diagonal one finite.
#[inline(always)]
fn converged<S: Simd>(a: &Lower<S>) -> M<S> {
    let s = a[0][0].simd();
    let zero = F::splat(s, 0.0);
    let mut off = zero;
    let mut ok = M::splat(s, true);
    for r in 0..N {
        for c in 0..r {
            off = off + a[r][c].abs();
        }
        ok = ok & a[r][r].is_finite();
    }
    ok & off.le(zero)
}

/// The eigenvalues (the diagonal of the result) and eigenvectors (the columns of the
/// returned `V`) of the symmetric `a` in every lane, and where they converged (within
/// [`MAX_SWEEPS`] sweeps; the sweeps stop once every `live` lane has).
#[inline(always)]
pub(crate) fn jacobi<S: Simd>(s: S, a: &Lower<S>, live: M<S>) -> (Lower<S>, [[F<S>; N]; N], M<S>) {
    jacobi_sweeps(s, a, live, MAX_SWEEPS)
}

/// [`jacobi`] with at most `max_sweeps` sweeps.
#[inline(always)]
fn jacobi_sweeps<S: Simd>(s: S, a: &Lower<S>, live: M<S>, max_sweeps: usize) -> (Lower<S>, [[F<S>; N]; N], M<S>) {
    let zero = F::splat(s, 0.0);
    let mut a = *a;
    let mut v = [[zero; N]; N];
    for (r, row) in v.iter_mut().enumerate() {
        row[r] = F::splat(s, 1.0);
    }
    let mut done = converged(&a);
    for _ in 0..max_sweeps {
        if !(live & !done).any() {
            break;
        }
        sweep(&mut a, &mut v);
        done = converged(&a);
    }
    (a, v, done)
}

/// The pitch `ω·v / ω·ω` of a screw `(ω; v)`, as the full analysis reports it
/// (`HarmonicModes::pitches`, `crate::screw::screw_axis`): `inf` where `|ω| ≤ 10⁻¹²|v|`,
/// 0 for the zero screw.
fn pitch(s: &[f64; 6]) -> f64 {
    let wn = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
    let vn = (s[3] * s[3] + s[4] * s[4] + s[5] * s[5]).sqrt();
    if wn == 0.0 && vn == 0.0 {
        return 0.0;
    }
    if wn <= 1e-12 * vn {
        return f64::INFINITY;
    }
    (s[0] * s[3] + s[1] * s[4] + s[2] * s[5]) / (wn * wn)
}

impl Kernel {
    /// The [`Modes`] of the `live` lanes into `out`, from the kernel's `a` and its `k`,
    /// `n` (lower triangles in the com frame; `n` is read with massive legs only, else
    /// `N = diag(d)`).
    #[inline(always)]
    pub(super) fn modes_lanes<S: Simd>(
        &self,
        s: S,
        a: &Lower<S>,
        k: &Lower<S>,
        n: &Lower<S>,
        live: [bool; MAX_LANES],
        out: &mut [Option<Modes>; MAX_LANES],
    ) -> Result<()> {
        let zero = F::splat(s, 0.0);
        let (a, z, done) = jacobi(s, a, M::from_lanes(s, live));
        // the screws, column by column: D^{-1/2} z, or L⁻ᵀ z (N = LLᵀ)
        let mut screws = [[zero; N]; N];
        if self.bodies.is_some() {
            let (l, inv) = cholesky(s, n);
            for c in 0..N {
                for i in (0..N).rev() {
                    let mut x = z[i][c];
                    for q in i + 1..N {
                        x = x - l[q][i] * screws[q][c];
                    }
                    screws[i][c] = x * inv[i];
                }
            }
        } else {
            for r in 0..N {
                let scale = 1.0 / self.d[r].sqrt();
                for c in 0..N {
                    screws[r][c] = z[r][c] * scale;
                }
            }
        }
        let values = a.map(|r| r.map(F::store));
        let vectors = screws.map(|r| r.map(F::store));
        let done = done.lanes();
        for j in (0..F::<S>::LANES).filter(|&j| live[j]) {
            let (mu2, pitches) = if done[j] {
                let mut order = [0, 1, 2, 3, 4, 5];
                // insertion sort by μ², ascending (ties keep Jacobi's order)
                for i in 1..N {
                    let mut p = i;
                    while p > 0 && values[order[p]][order[p]][j] < values[order[p - 1]][order[p - 1]][j] {
                        order.swap(p, p - 1);
                        p -= 1;
                    }
                }
                let mu2 = order.map(|i| values[i][i][j].max(0.0));
                (mu2, order.map(|c| pitch(&std::array::from_fn(|r| vectors[r][c][j]))))
            } else {
                let nm = if self.bodies.is_some() { lane_matrix(n, j) } else { Mat6::from_diagonal(&self.d.into()) };
                let full = harmonic_modes(&lane_matrix(k, j), &nm)?;
                (full.mu_squared, full.pitches())
            };
            let mu = mu2.map(f64::sqrt);
            out[j] = Some(Modes {
                frequencies_hz: mu.map(|w| w / std::f64::consts::TAU),
                damping_ratios: mu.map(|w| self.proportional_xi().unwrap_or(f64::NAN) * w / 2.0),
                pitches_m: pitches,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::linalg::sym_eigen;
    use crate::fast::lanes::Isa;
    use crate::fast::tridiagonal::lower;

    /// xorshift: uniform in [−1, 1).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut x = 0x2545_f491_4f6c_dd1d_u64 ^ (seed + 1);
        move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }

    /// `Q diag(values) Qᵀ` for a random orthogonal `Q`.
    fn with_spectrum(seed: u64, values: [f64; 6]) -> Mat6 {
        let mut next = uniform(seed);
        let q = Mat6::from_fn(|_, _| next()).qr().q();
        q * Mat6::from_diagonal(&values.into()) * q.transpose()
    }

    /// Jacobi of every matrix, lane by lane, on one instruction set: eigenvalues, and
    /// eigenvectors as columns.
    struct Run<'a>(&'a [Mat6]);

    impl pulp::WithSimd for Run<'_> {
        type Output = Vec<(Option<[f64; 6]>, Mat6)>;
        #[inline(always)]
        fn with_simd<S: Simd>(self, s: S) -> Self::Output {
            let mut out = Vec::new();
            for m in self.0 {
                // the matrix in lane 0, the others filled with other matrices
                let mut rows = [[[0.0; MAX_LANES]; N]; N];
                for j in 0..MAX_LANES {
                    let mj = if j == 0 { *m } else { self.0[(j * 7) % self.0.len()] * (j as f64) };
                    for r in 0..N {
                        for c in 0..=r {
                            rows[r][c][j] = mj[(r, c)];
                        }
                    }
                }
                let a = rows.map(|r| r.map(|x| F::load(s, &x)));
                let live = std::array::from_fn(|j| j == 0);
                let (d, v, done) = jacobi(s, &a, M::from_lanes(s, live));
                let vals = done.lanes()[0].then(|| std::array::from_fn(|i| d[i][i].store()[0]));
                out.push((vals, Mat6::from_fn(|r, c| v[r][c].store()[0])));
            }
            out
        }
    }

    fn matrices() -> Vec<Mat6> {
        let mut ms = Vec::new();
        for seed in 0..30 {
            let mut next = uniform(100 + seed);
            let g = Mat6::from_fn(|_, _| next());
            ms.push(g * g.transpose() * 1e6);
        }
        // graded, exactly and nearly repeated, and a zero eigenvalue
        ms.push(with_spectrum(1, [1e-4, 1.0, 1e2, 1e3, 1e4, 1e6]));
        ms.push(with_spectrum(2, [3.0, 3.0, 5.0, 5.0, 7.0, 9.0]));
        ms.push(with_spectrum(3, [3.0, 3.0 * (1.0 + 1e-13), 5.0, 5.0, 5.0, 9.0]));
        ms.push(with_spectrum(4, [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]));
        ms.push(Mat6::from_diagonal(&[4.0, 1.0, 3.0, 2.0, 6.0, 5.0].into()));
        ms
    }

    /// Eigenvalues as the full symmetric solve's, to 1e-12 of the norm; eigenvectors
    /// orthonormal to 1e-14 (clusters included) and `A V = V Λ` to 1e-12 of the norm; the same bits on
    /// the scalar instance and on this CPU's.
    #[test]
    fn jacobi_in_lanes_is_the_symmetric_eigen_decomposition() {
        let ms = matrices();
        let simd = Isa::detect().dispatch(Run(&ms));
        let scalar = Isa::Scalar.dispatch(Run(&ms));
        for (i, m) in ms.iter().enumerate() {
            let (Some(vals), v) = simd[i] else { panic!("matrix {i} did not converge") };
            let norm = m.abs().max();
            let (want, _) = sym_eigen(m, "test").unwrap();
            let mut got = vals;
            got.sort_by(f64::total_cmp);
            for (g, w) in got.iter().zip(&want) {
                assert!((g - w).abs() <= 1e-12 * norm, "matrix {i}: {got:?} vs {want:?}");
            }
            let ortho = (v.transpose() * v - Mat6::identity()).abs().max();
            assert!(ortho <= 1e-14, "matrix {i}: VᵀV − I = {ortho:e}");
            let residual = (m * v - v * Mat6::from_diagonal(&vals.into())).abs().max();
            assert!(residual <= 1e-12 * norm, "matrix {i}: residual {residual:e}");
            let (sv, sm) = scalar[i];
            let bits = |x: &[f64]| x.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&sv.unwrap()), bits(&vals), "matrix {i}: values on the scalar instance");
            assert_eq!(bits(sm.as_slice()), bits(v.as_slice()), "matrix {i}: vectors on the scalar instance");
        }
    }

    /// The sweeps the kernel's `A` needs (`L⁻¹KL⁻ᵀ` of the full analysis's `K`, `N`) on
    /// the default platform and on a symmetric one, symmetric poses included: well below
    /// [`MAX_SWEEPS`], so that the full-analysis fallback is for non-finite lanes only.
    #[test]
    fn the_platforms_matrices_converge_in_a_few_sweeps() {
        let s = pulp::Scalar::new();
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/symmetric-6-6.toml");
        let mut most = 0;
        for p in [crate::Platform::default(), crate::Platform::from_path(path).unwrap()] {
            let home = p.home().to_array_deg();
            for k in 0..64u32 {
                let f = f64::from(k);
                let mut c = home;
                if k > 0 {
                    c[0] += 0.1 * (f * 0.7).sin();
                    c[1] += 0.1 * (f * 1.3).cos();
                    c[2] += 0.05 * (f * 0.4).sin();
                    c[3] += 5.0 * (f * 0.9).sin();
                    c[5] += 20.0 * (f * 0.3).cos();
                }
                let pose = crate::Pose::from_array_deg(&c);
                let an = p.analyze(&pose, crate::FrameChoice::Com).unwrap();
                let l = an.inertia.cholesky().unwrap().l();
                let li = l.try_inverse().unwrap();
                let a = lower(s, &(li * an.stiffness * li.transpose()));
                let needed = (1..=MAX_SWEEPS)
                    .find(|&n| jacobi_sweeps(s, &a, M::splat(s, true), n).2.lanes()[0])
                    .unwrap_or_else(|| panic!("pose {c:?} did not converge"));
                most = most.max(needed);
            }
        }
        assert!(most <= 8, "{most} sweeps");
    }

    /// A lane of NaN does not converge (and so is left to the full analysis).
    #[test]
    fn a_lane_of_nan_does_not_converge() {
        let s = pulp::Scalar::new();
        let mut m = lower(s, &with_spectrum(5, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]));
        m[3][1] = F::splat(s, f64::NAN);
        let (_, _, done) = jacobi(s, &m, M::splat(s, true));
        assert!(!done.lanes()[0]);
    }

    #[test]
    fn pitch_is_the_screw_axis_pitch() {
        let cases: [[f64; 6]; 5] = [
            [0.0; 6],
            [0.0, 0.0, 0.0, 1.0, 2.0, 0.0],
            [1e-13, 0.0, 0.0, 1.0, 0.0, 0.0],
            [1.0, 2.0, -0.5, 0.3, -0.1, 2.0],
            [0.0, 0.0, 3.0, 0.0, 0.0, 0.0],
        ];
        for c in cases {
            let want = crate::screw::screw_axis(&c.into()).map_or(0.0, |a| a.pitch);
            let got = pitch(&c);
            assert!(got == want || (got - want).abs() <= 1e-15 * want.abs(), "{c:?}: {got} vs {want}");
        }
    }
}
