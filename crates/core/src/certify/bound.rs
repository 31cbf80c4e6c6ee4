//! The bound of one box: a sound lower bound of `μ_min` over the reachable poses of an
//! axis-aligned box in `q = [x, y, z, roll, pitch, yaw]` (m, rad). The derivation is in
//! `docs/certify.md`; the comments name its steps.
//!
//! 1. Taylor: `J(c + t) = J₀ + Σⱼ tⱼJⱼ + ½Σⱼₖ tⱼtₖJⱼₖ + E₃(t)`, the first and second
//!    derivatives exact at the centre, `‖E₃(t)‖₂ ≤ r₃` over the box (the third-order
//!    remainder of the six leg directions, [`Linearised::new`]).
//! 2. For any orthogonal `Q`, `σ_min(A) ≥ λ_min(sym(QᵀA))` (`|Ax| ≥ xᵀQᵀAx`), with equality
//!    when `Q` is the polar factor of `A`; `Q` is the polar factor of `J₀`.
//! 3. `sym(QᵀJ(c + t)) ⪰ P(t) + ½Σⱼ hⱼ² min(0, λ_min(Sⱼⱼ)) I − r₃ I`, where
//!    `P(t) = P₀ + ΣⱼtⱼPⱼ + Σⱼ<ₖ tⱼtₖSⱼₖ` (`Pⱼ = sym(QᵀJⱼ)`, `Sⱼₖ = sym(QᵀJⱼₖ)`) is affine
//!    in each `tⱼ` alone: `λ_min(P(t))` is concave along every axis, so its least value over
//!    the box is at one of the vertices — no eigen-gap is needed.
//! 4. Stroke: every reachable pose satisfies the linearised leg-length constraints
//!    `g_k(t) ≤ 0` (widened by the leg length's own second-order remainder), so for any
//!    multipliers `λ ≥ 0` the least value of `λ_min(P(t)) + λᵀg(t)` over the box — again at
//!    a vertex, as `g` is affine — bounds the reachable part from below.
//!
//! The test "`μ_min ≥ T` on the box" is then a Cholesky (LDLᵀ) test of
//! `P(v) − (T + loss + slack − λᵀg(v)) I` at every vertex `v`.

use nalgebra::SMatrix;

use super::model::Model;
use crate::math::{Mat6, Vec3};

/// The relative slack for floating point (times the scale of `J` on the box): far above the
/// rounding errors of the 6×6 arithmetic (below `1e-13` of that scale).
pub(crate) const SLACK: f64 = 1e-9;

/// `2/√3` rounded up: `|D²n[a, b]| ≤ (2/√3)|a||b|/|e|²` for `n(e) = e/|e|`.
const TWO_OVER_SQRT3: f64 = 1.154_700_538_379_252;

/// `2√3` rounded up (`3 · 2/√3`, the polarised bound of the second derivative of
/// `e ↦ e/|e|`, three times in the third derivative of a composition).
const TWO_SQRT3: f64 = 3.464_101_615_137_755;

/// A box, `[lo, hi]` per axis (m, rad); `lo == hi` pins an axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Cell {
    pub(crate) lo: [f64; 6],
    pub(crate) hi: [f64; 6],
}

impl Cell {
    /// Centre and half-widths, the half-widths rounded up so that `[c − h, c + h]` covers
    /// `[lo, hi]` whatever the rounding of `c`.
    pub(crate) fn centre_half(&self) -> ([f64; 6], [f64; 6]) {
        let mut c = [0.0; 6];
        let mut h = [0.0; 6];
        for j in 0..6 {
            if self.lo[j] == self.hi[j] {
                c[j] = self.lo[j];
            } else {
                c[j] = 0.5 * (self.lo[j] + self.hi[j]);
                let w = (self.hi[j] - c[j]).max(c[j] - self.lo[j]);
                h[j] = w * (1.0 + 4.0 * f64::EPSILON) + f64::MIN_POSITIVE;
            }
        }
        (c, h)
    }

    /// The two halves along axis `j`; they share the midpoint, so they cover the box.
    pub(crate) fn split(&self, j: usize) -> (Cell, Cell) {
        let mid = 0.5 * (self.lo[j] + self.hi[j]);
        let mut a = *self;
        let mut b = *self;
        a.hi[j] = mid;
        b.lo[j] = mid;
        (a, b)
    }
}

/// What is known of a box's legs' lengths over the box.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Stroke {
    /// Every pose of the box has a leg outside its stroke.
    Unreachable,
    /// Every pose of the box has every leg in its stroke.
    Inside,
    /// Some constraint may be active.
    Straddles,
}

/// A leg-length constraint of a box that straddles a stroke limit: `g(t) = g0 + gᵀt ≤ 0` at
/// every reachable pose `c + t` (m; `g` scaled by the half-widths: `t ∈ [−1, 1]ⁿ`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Constraint {
    pub(crate) g0: f64,
    pub(crate) g: [f64; 6],
}

/// The linearisation of `J` on a box.
pub(crate) struct Linearised {
    pub(crate) centre: [f64; 6],
    pub(crate) half: [f64; 6],
    /// `J₀ = J(c)`.
    pub(crate) j0: Mat6,
    /// `hⱼ Jⱼ`.
    pub(crate) dj: [Mat6; 6],
    /// `r_J`: `‖J(c + t) − J₀ − Σ tⱼJⱼ‖₂ ≤ r_J` on the box (`∞` when a leg may vanish).
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) remainder: f64,
    /// The second-order terms at the centre: the pairs `(j, k)`, `j ≤ k`, of free axes
    /// and `hⱼhₖ ∂²J/∂qⱼ∂qₖ` (weight ½ on the diagonal, 1 off it, in the Taylor series).
    pub(crate) pairs: Vec<(usize, usize)>,
    pub(crate) quad: Vec<Mat6>,
    /// `‖E₃‖₂` bound: the third-order remainder (`∞` when a leg may vanish).
    pub(crate) third: f64,
    pub(crate) stroke: Stroke,
    pub(crate) constraints: Vec<Constraint>,
    /// Whether the centre is reachable (every leg in its stroke).
    pub(crate) centre_reachable: bool,
}

/// Bounds of the pose derivatives over a box with these half-widths: `|t_p|`, `w₁` (bound
/// of the angular velocity `|ω|` along a segment of the box), `ẇ` (of `|ω̇|`), `ẅ` (of
/// `|ω̈|`).
fn rates(h: &[f64; 6]) -> (f64, f64, f64, f64) {
    let up = 1.0 + 8.0 * f64::EPSILON;
    let a_pos = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt() * up;
    let w1 = (h[3] + h[4] + h[5]) * up;
    let wd = (h[4] * h[5] + h[3] * (h[4] + h[5])) * up;
    let wdd = (h[4] * h[5] * h[5] + h[3] * (h[4] * h[5] + (h[4] + h[5]) * (h[4] + h[5]))) * up;
    (a_pos, w1, wd, wdd)
}

impl Linearised {
    pub(crate) fn new(model: &Model, cell: &Cell) -> Self {
        let (c, h) = cell.centre_half();
        let legs = model.legs_at(&c, true);
        let (a_pos, w1, wd, wdd) = rates(&h);
        let up = 1.0 + 1e-12;
        // bounds of |R̈| and |R⃛| along a segment of the box
        let w2 = (wd + w1 * w1) * up;
        let w3 = (wdd + 3.0 * wd * w1 + w1 * w1 * w1) * up;
        let free: Vec<usize> = (0..6).filter(|&j| h[j] > 0.0).collect();
        let pairs: Vec<(usize, usize)> =
            free.iter().flat_map(|&j| free.iter().filter(move |&&k| k >= j).map(move |&k| (j, k))).collect();
        let mut quad = vec![Mat6::zeros(); pairs.len()];
        let mut v = [Vec3::zeros(); 6];
        let mut dv: [SMatrix<f64, 3, 6>; 6] = [SMatrix::zeros(); 6];
        let mut rem2 = 0.0;
        let mut stroke = Stroke::Inside;
        let mut constraints = Vec::new();
        let mut centre_reachable = true;
        for i in 0..6 {
            let len = legs.len[i];
            centre_reachable &= model.in_stroke(len);
            let vi = legs.e[i] / len;
            v[i] = vi;
            let proj = (nalgebra::Matrix3::identity() - vi * vi.transpose()) / len;
            dv[i] = proj * legs.de[i];
            // the leg length moves by at most |t_p| + w₁|bᵢᴾ| over the box
            let delta = (a_pos + w1 * model.b_norm[i]) * up;
            let l_min = (len - delta) / up;
            if l_min.partial_cmp(&(1e-9 * len.max(1e-300))) != Some(std::cmp::Ordering::Greater) || !len.is_finite() {
                rem2 = f64::INFINITY;
                stroke = match stroke {
                    Stroke::Unreachable => Stroke::Unreachable,
                    _ => Stroke::Straddles,
                };
                centre_reachable &= len.is_finite();
                continue;
            }
            // the exact second-order term at the centre, row i of the 6×6 matrices M_jk
            // (½ Σ_jk t_j t_k M_jk is the quadratic part of J(c + t))
            let pm = nalgebra::Matrix3::identity() - vi * vi.transpose();
            let pe: [Vec3; 6] = std::array::from_fn(|j| pm * legs.de[i].column(j));
            let ne: [f64; 6] = std::array::from_fn(|j| vi.dot(&legs.de[i].column(j)));
            for (jk, &(j, k)) in pairs.iter().enumerate() {
                let ej: Vec3 = legs.de[i].column(j).into_owned();
                let hess =
                    -(pe[k] * ne[j] + pe[j] * ne[k] + vi * ej.dot(&pe[k])) / (len * len) + pm * legs.dde[i][j][k] / len;
                let row = hess.transpose() * model.c[i];
                quad[jk].set_row(i, &row);
            }
            // third-order remainder of vᵢ = Rᵀuᵢ along any segment of the box (Leibniz):
            // |v‴| ≤ W₃ + 3W₂|u′| + 3w₁|u″| + |u‴|, with the base-frame leg direction
            // u = d/|d|, d = p + R bᴾ − a: |d′| ≤ δ = |t_p| + w₁|bᴾ|, |d″| ≤ W₂|bᴾ|,
            // |d‴| ≤ W₃|bᴾ|, and |u′| ≤ δ/L, |u″| ≤ (2/√3)δ²/L² + W₂|bᴾ|/L,
            // |u‴| ≤ 12δ³/L³ + 2√3 δW₂|bᴾ|/L² + W₃|bᴾ|/L
            let bn = model.b_norm[i];
            let u1 = delta / l_min;
            let u2 = TWO_OVER_SQRT3 * u1 * u1 + w2 * bn / l_min;
            let u3 = 12.0 * u1 * u1 * u1 + TWO_SQRT3 * u1 * w2 * bn / l_min + w3 * bn / l_min;
            let rho3 = (w3 + 3.0 * w2 * u1 + 3.0 * w1 * u2 + u3) / 6.0 * up * up * up;
            rem2 += model.c_norm2[i] * rho3 * rho3;
            // leg length: L(c+t) = L(c) + ∇L·t + r, |r| ≤ ½(δ²/L_min + (ẇ + w₁²)|bᴾ|)
            if model.length_min.is_some() || model.length_max.is_some() {
                let grad: [f64; 6] = std::array::from_fn(|j| vi.dot(&legs.de[i].column(j)) * h[j]);
                let r_len = 0.5 * (delta * delta / l_min + w2 * model.b_norm[i]) * up * up;
                let spread = grad.iter().map(|g| g.abs()).sum::<f64>() * up + r_len + 4.0 * f64::EPSILON * len;
                // the zero-order interval is valid too: take the tighter of the two
                let reach = spread.min(delta);
                let (lo, hi) = (len - reach, len + reach);
                let below = model.length_min.is_some_and(|m| hi < m);
                let above = model.length_max.is_some_and(|m| lo > m);
                if below || above {
                    stroke = Stroke::Unreachable;
                }
                let slack = r_len + 4.0 * f64::EPSILON * len;
                if let Some(m) = model.length_max
                    && hi >= m
                {
                    // reachable ⇒ L(c+t) ≤ L_max ⇒ L(c) + ∇L·t − r_len − L_max ≤ 0
                    constraints.push(Constraint { g0: len - slack - m, g: grad });
                }
                if let Some(m) = model.length_min
                    && lo <= m
                {
                    constraints.push(Constraint { g0: m - len - slack, g: grad.map(|g| -g) });
                }
            }
        }
        if stroke != Stroke::Unreachable && !constraints.is_empty() {
            stroke = Stroke::Straddles;
        }
        // ‖½ Σ_jk t_j t_k M_jk‖₂ ≤ ½ Σ_jk h_j h_k ‖M_jk‖_F (each unordered pair j ≠ k twice)
        let quad_bound: f64 = pairs
            .iter()
            .zip(&quad)
            .map(|(&(j, k), m)| if j == k { 0.5 } else { 1.0 } * h[j] * h[k] * m.norm())
            .sum::<f64>()
            * (1.0 + 1e-10);
        let j0 = model.jacobian(&v);
        let dj = std::array::from_fn(|j| {
            let mut m = Mat6::zeros();
            if h[j] > 0.0 {
                for i in 0..6 {
                    let col: Vec3 = dv[i].column(j).into_owned();
                    let row = col.transpose() * model.c[i];
                    m.set_row(i, &(row * h[j]));
                }
            }
            m
        });
        Linearised {
            centre: c,
            half: h,
            j0,
            dj,
            remainder: (quad_bound + rem2.sqrt()) * up,
            quad: pairs.iter().zip(quad).map(|(&(j, k), m)| m * (h[j] * h[k])).collect(),
            pairs,
            third: rem2.sqrt() * up,
            stroke,
            constraints,
            centre_reachable,
        }
    }
}

/// `LDLᵀ` of `a − shift·I` (lower triangle of `a` used): true iff every pivot is positive,
/// i.e. the shifted matrix is positive definite.
#[inline]
pub(crate) fn positive_definite(a: &[[f64; 6]; 6], shift: f64) -> bool {
    let mut l = [[0.0f64; 6]; 6];
    let mut d = [0.0f64; 6];
    for j in 0..6 {
        let mut dj = a[j][j] - shift;
        for k in 0..j {
            dj -= l[j][k] * l[j][k] * d[k];
        }
        if dj.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return false;
        }
        d[j] = dj;
        let inv = 1.0 / dj;
        for i in j + 1..6 {
            let mut s = a[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k] * d[k];
            }
            l[i][j] = s * inv;
        }
    }
    true
}

fn to_array(m: &Mat6) -> [[f64; 6]; 6] {
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

/// The concave relaxation on a box: `P₀`, `Pⱼ` (scaled by `hⱼ`), the free axes, and the
/// slopes of `f` at the centre.
pub(crate) struct Relaxation {
    p0: [[f64; 6]; 6],
    p: [[[f64; 6]; 6]; 6],
    /// The bilinear terms `hⱼhₖ sym(Qᵀ∂²J/∂qⱼ∂qₖ)`, `j < k`, by axis: `bilinear[j]` lists
    /// `(k, index into `s`)`.
    s: Vec<[[f64; 6]; 6]>,
    bilinear: [Vec<(usize, usize)>; 6],
    /// `Σ |xᵀSⱼₖx|` over the bilinear terms (`x` the least singular vector of `J₀`): how
    /// far they may lift the linear model (for the quick rejection only).
    pub(crate) bilinear_slack: f64,
    free: Vec<usize>,
    /// `λ_min(P₀) = σ_min(J₀)`.
    pub(crate) f0: f64,
    /// `∂f/∂tⱼ` at the centre (scaled), from the least singular pair of `J₀`.
    slope: [f64; 6],
    /// `r_J + slack`: what a vertex value must exceed the target by.
    pub(crate) margin: f64,
    /// `‖Pⱼ‖_F`, for the choice of the axis to split.
    pub(crate) spread: [f64; 6],
    /// The multipliers of the box's constraints and the affine function `λᵀg`: constant
    /// and slopes.
    lg0: f64,
    lg: [f64; 6],
    lambda: Vec<f64>,
}

impl Relaxation {
    /// `None` when the polar factor of `J₀` is not accurately orthogonal (a nearly
    /// singular centre): the box is split instead.
    pub(crate) fn new(lin: &Linearised) -> Option<Self> {
        let svd = lin.j0.svd(true, true);
        let (u, vt) = (svd.u?, svd.v_t?);
        let q = u * vt;
        // ‖Q‖₂ ≤ 1 + (6·max|QᵀQ − I|) by Gershgorin; demand it be tiny (it is ~1e-15)
        let defect = (q.transpose() * q - Mat6::identity()).abs().max();
        if defect.partial_cmp(&1e-12) != Some(std::cmp::Ordering::Less) {
            return None;
        }
        let qt = q.transpose();
        let sym = |m: &Mat6| {
            let a = qt * m;
            (a + a.transpose()) * 0.5
        };
        let p0m = sym(&lin.j0);
        let pm: [Mat6; 6] = std::array::from_fn(|j| sym(&lin.dj[j]));
        let free: Vec<usize> = (0..6).filter(|&j| lin.half[j] > 0.0).collect();
        let sv = &svd.singular_values;
        let imin = sv.imin();
        let f0 = sv[imin];
        let x = vt.row(imin).transpose();
        let slope = std::array::from_fn(|j| (x.transpose() * pm[j] * x)[(0, 0)]);
        let scale = lin.j0.norm()
            + lin.dj.iter().map(nalgebra::Matrix::norm).sum::<f64>()
            + lin.quad.iter().map(nalgebra::Matrix::norm).sum::<f64>();
        // second order: the bilinear terms tⱼtₖSⱼₖ (j < k) stay in the vertex matrices —
        // the matrix is affine in each tⱼ alone, so λ_min is concave along every axis and
        // its least value over the box is still at a vertex; the squares tⱼ² ∈ [0, hⱼ²]
        // are bounded: ½tⱼ²Sⱼⱼ ⪰ ½hⱼ² min(0, λ_min(Sⱼⱼ)) I (λ_min by Gershgorin)
        let mut diag = 0.0;
        let mut s_mats = Vec::new();
        let mut bilinear: [Vec<(usize, usize)>; 6] = Default::default();
        for (&(j, k), m) in lin.pairs.iter().zip(&lin.quad) {
            let sm = sym(m);
            if j == k {
                let gersh = (0..6)
                    .map(|r| sm[(r, r)] - (0..6).filter(|&c| c != r).map(|c| sm[(r, c)].abs()).sum::<f64>())
                    .fold(f64::INFINITY, f64::min);
                diag += 0.5 * (-gersh).max(0.0);
            } else {
                bilinear[j].push((k, s_mats.len()));
                bilinear[k].push((j, s_mats.len()));
                s_mats.push(to_array(&sm));
            }
        }
        let loss = (diag * (1.0 + 1e-10) + lin.third) * (1.0 + 1e-12);
        let x = vt.row(sv.imin()).transpose();
        let bilinear_slack: f64 = s_mats
            .iter()
            .map(|m| {
                let mm = Mat6::from_fn(|r, c| m[r][c]);
                (x.transpose() * mm * x)[(0, 0)].abs()
            })
            .sum();
        // the slack also covers ‖Q‖₂ − 1 ≤ 6·defect (times the scale)
        let margin = loss + SLACK * scale + 6.0 * defect * scale;
        let spread = std::array::from_fn(|j| pm[j].norm());
        Some(Relaxation {
            p0: to_array(&p0m),
            p: std::array::from_fn(|j| to_array(&pm[j])),
            s: s_mats,
            bilinear,
            bilinear_slack,
            free,
            f0,
            slope,
            margin,
            spread,
            lg0: 0.0,
            lg: [0.0; 6],
            lambda: Vec::new(),
        })
    }

    /// The least value of the linear model `f₀ + λᵀg₀ − Σⱼ|slopeⱼ + (λᵀg)ⱼ|` (an upper
    /// bound of the least vertex value of `f + λᵀg`: a concave function is below its
    /// tangent).
    fn model_value(&self, cons: &[Constraint], lambda: &[f64]) -> f64 {
        let mut v = self.f0;
        let mut s = self.slope;
        for (k, c) in cons.iter().enumerate() {
            v += lambda[k] * c.g0;
            for j in 0..6 {
                s[j] += lambda[k] * c.g[j];
            }
        }
        v - self.free.iter().map(|&j| s[j].abs()).sum::<f64>()
    }

    /// Choose the multipliers of the stroke constraints: coordinate ascent on the linear
    /// model (any `λ ≥ 0` is sound; this only makes the test pass more often). Returns the
    /// model's value at the chosen multipliers.
    pub(crate) fn choose_multipliers(&mut self, cons: &[Constraint]) -> f64 {
        let mut lambda = vec![0.0; cons.len()];
        let mut best = self.model_value(cons, &lambda);
        for _round in 0..2 {
            for k in 0..cons.len() {
                // breakpoints of the piecewise linear concave function of λ_k
                let mut s = self.slope;
                for (k2, c) in cons.iter().enumerate() {
                    if k2 != k {
                        for j in 0..6 {
                            s[j] += lambda[k2] * c.g[j];
                        }
                    }
                }
                let old = lambda[k];
                let mut arg = old;
                for &j in &self.free {
                    let gj = cons[k].g[j];
                    if gj != 0.0 {
                        let bp = -s[j] / gj;
                        if bp > 0.0 && bp.is_finite() {
                            lambda[k] = bp;
                            let val = self.model_value(cons, &lambda);
                            if val > best {
                                best = val;
                                arg = bp;
                            }
                        }
                    }
                }
                lambda[k] = 0.0;
                let val = self.model_value(cons, &lambda);
                if val > best {
                    best = val;
                    arg = 0.0;
                }
                lambda[k] = arg;
            }
        }
        self.lg0 = 0.0;
        self.lg = [0.0; 6];
        for (k, c) in cons.iter().enumerate() {
            self.lg0 += lambda[k] * c.g0;
            for j in 0..6 {
                self.lg[j] += lambda[k] * c.g[j];
            }
        }
        self.lambda = lambda;
        best
    }

    /// The multipliers' weight on axis `j` (for the choice of the axis to split).
    pub(crate) fn constraint_weight(&self, j: usize) -> f64 {
        self.lg[j].abs()
    }

    /// Whether `μ_min ≥ target` on the reachable part of the box is proved: every vertex
    /// matrix `P_v − (target + margin − λᵀg(v)) I` positive definite. Vertices in Gray-code
    /// order from the one the linear model says is worst (the usual first failure).
    pub(crate) fn proves(&self, target: f64) -> bool {
        let mut s = [0.0f64; 6];
        let mut a = self.p0;
        let mut lg = self.lg0;
        for &j in &self.free {
            let sl = self.slope[j] + self.lg[j];
            s[j] = if sl > 0.0 { -1.0 } else { 1.0 };
            add_scaled(&mut a, &self.p[j], s[j]);
            lg += s[j] * self.lg[j];
        }
        for &j in &self.free {
            for &(k, m) in &self.bilinear[j] {
                if k > j {
                    add_scaled(&mut a, &self.s[m], s[j] * s[k]);
                }
            }
        }
        let n = self.free.len();
        let base = target + self.margin;
        if !positive_definite(&a, base - lg) {
            return false;
        }
        for k in 1u32..(1u32 << n) {
            let j = self.free[k.trailing_zeros() as usize];
            add_scaled(&mut a, &self.p[j], -2.0 * s[j]);
            for &(k2, m) in &self.bilinear[j] {
                add_scaled(&mut a, &self.s[m], -2.0 * s[j] * s[k2]);
            }
            lg -= 2.0 * s[j] * self.lg[j];
            s[j] = -s[j];
            if !positive_definite(&a, base - lg) {
                return false;
            }
        }
        true
    }
}

#[inline]
fn add_scaled(a: &mut [[f64; 6]; 6], p: &[[f64; 6]; 6], s: f64) {
    for r in 0..6 {
        for c in 0..=r {
            a[r][c] += s * p[r][c];
        }
    }
}
