//! Harmonic screws (`K s = μ² N s`) and damped eigen-solutions (`(λ²N + λD + K) z = 0`).

use crate::analysis::linalg::{cmp_complex, fix_sign, general_eigen, sym_eigen};
use crate::error::{Error, Result};
use crate::math::{Complex, Mat6};

/// Ball's harmonic screws of the undamped system `N z̈ + K z = 0`.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct HarmonicModes {
    /// `μᵢ²`, ascending, (rad/s)²; tiny negative round-off clamped to 0.
    pub mu_squared: [f64; 6],
    /// `μᵢ`, ascending, rad/s.
    pub frequencies_rad_s: [f64; 6],
    /// Harmonic screws (columns, `(ω; v)`, in the frame of the `K`, `N` given), normalised
    /// `sᵢᵀ N sᵢ = 1` (so `sᵢᵀ K sᵢ = μᵢ²`), largest-|·| component positive.
    pub screws: Mat6,
}

impl HarmonicModes {
    /// `μ_min`, rad/s.
    pub fn mu_min(&self) -> f64 {
        self.frequencies_rad_s[0]
    }
    /// `μ_max`, rad/s.
    pub fn mu_max(&self) -> f64 {
        self.frequencies_rad_s[5]
    }
    /// Frequencies in Hz, ascending.
    pub fn frequencies_hz(&self) -> [f64; 6] {
        self.frequencies_rad_s.map(|w| w / std::f64::consts::TAU)
    }
    /// Pitches `h = ω·v / ω·ω` of the screws, m/rad, in their order (`inf` for a pure
    /// translation).
    pub fn pitches(&self) -> [f64; 6] {
        std::array::from_fn(|i| crate::screw::screw_axis(&self.screws.column(i).into_owned()).map_or(0.0, |a| a.pitch))
    }
}

/// Solve `K s = μ² N s` with `N` positive definite: Cholesky `N = LLᵀ`, then the symmetric
/// problem `L⁻¹ K L⁻ᵀ y = μ² y`, `s = L⁻ᵀ y`.
pub fn harmonic_modes(k: &Mat6, n: &Mat6) -> Result<HarmonicModes> {
    let chol = n.cholesky().ok_or_else(|| Error::Numerical("inertia matrix is not positive definite".into()))?;
    let l = chol.l();
    let linv = l.try_inverse().ok_or_else(|| Error::Numerical("inertia matrix Cholesky factor is singular".into()))?;
    let a = linv * k * linv.transpose();
    let (vals, vecs) = sym_eigen(&a, "L⁻¹KL⁻ᵀ")?;
    let mu_squared = vals.map(|v| v.max(0.0));
    let mut screws = linv.transpose() * vecs;
    for j in 0..6 {
        let s = fix_sign(screws.column(j).into_owned());
        screws.set_column(j, &s);
    }
    Ok(HarmonicModes { mu_squared, frequencies_rad_s: mu_squared.map(f64::sqrt), screws })
}

/// The two eigenvalues `λ = −μ²ξ/2 ± (μ/2)√(μ²ξ² − 4)` of one harmonic screw under
/// proportional damping `D = ξK`, the `+` root first. Computed without cancellation (the
/// small real root as `μ²/λ₋`).
pub fn proportional_pair(mu: f64, xi: f64) -> (Complex, Complex) {
    let disc = mu * mu * xi * xi - 4.0;
    let a = -mu * mu * xi / 2.0;
    if disc < 0.0 {
        let b = mu / 2.0 * (-disc).sqrt();
        (Complex::new(a, b), Complex::new(a, -b))
    } else {
        let lm = a - mu / 2.0 * disc.sqrt();
        let lp = if lm == 0.0 { 0.0 } else { mu * mu / lm };
        (Complex::new(lp, 0.0), Complex::new(lm, 0.0))
    }
}

/// The 12 damped eigen-solutions.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct DampedModes {
    /// The 12 characteristic values `λ`, sorted by real part then imaginary part, 1/s.
    pub eigenvalues: [Complex; 12],
    /// Modal damping ratios, one per mode, in order of ascending natural frequency. In the
    /// proportional case `ζᵢ = ξμᵢ/2` exactly; in the general case `−Re λ/|λ|` for an
    /// oscillating pair and `(|λa| + |λb|)/(2√(λaλb))` for a real pair (the real roots
    /// sorted by magnitude and split into a slow and a fast half, the slowest slow root
    /// paired with the fastest fast root — exact in the proportional case, where the slow
    /// roots fall from `2/ξ` towards `1/ξ` as μ rises while the fast ones grow).
    pub damping_ratios: [f64; 6],
    /// Slowest decay rate `−max Re λ`, 1/s: how fast the last vibration dies.
    pub decay_min_per_s: f64,
    /// `ξ` when `D = ξK` and the closed form was used.
    pub proportional_xi: Option<f64>,
}

impl DampedModes {
    /// Least damping ratio.
    pub fn zeta_min(&self) -> f64 {
        self.damping_ratios.iter().copied().fold(f64::INFINITY, f64::min)
    }
    /// Whether all 12 eigenvalues are real (no oscillation), with relative tolerance `tol`.
    pub fn all_real(&self, tol: f64) -> bool {
        self.eigenvalues.iter().all(|l| l.im.abs() <= tol * l.norm())
    }
}

/// Proportional damping `D = ξK`: closed form from the harmonic frequencies.
pub fn damped_proportional(modes: &HarmonicModes, xi: f64) -> DampedModes {
    let mut ev = [Complex::new(0.0, 0.0); 12];
    for (i, &mu) in modes.frequencies_rad_s.iter().enumerate() {
        let (a, b) = proportional_pair(mu, xi);
        ev[2 * i] = a;
        ev[2 * i + 1] = b;
    }
    ev.sort_by(cmp_complex);
    DampedModes {
        eigenvalues: ev,
        damping_ratios: modes.frequencies_rad_s.map(|mu| xi * mu / 2.0),
        decay_min_per_s: slowest_decay(&ev),
        proportional_xi: Some(xi),
    }
}

/// The slowest decay rate `−max Re λ` (1/s, at least 0): how fast the last vibration dies.
fn slowest_decay(ev: &[Complex; 12]) -> f64 {
    (-ev.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max)).max(0.0)
}

/// The general damped problem through the 12×12 first-order form
/// `q̇ = A q`, `q = (z; ż)`, `A = [[0, I], [−N⁻¹K, −N⁻¹D]]`.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct GeneralSolution {
    /// Eigenvalues and the `z` part of their eigenvectors (complex screws), sorted as in
    /// [`DampedModes::eigenvalues`].
    pub pairs: Vec<(Complex, [Complex; 6])>,
    /// The summary.
    pub modes: DampedModes,
}

/// The first-order state matrix `A = [[0, I], [−N⁻¹K, −N⁻¹D]]` (12×12, row-major closure).
pub fn first_order_matrix(k: &Mat6, d: &Mat6, n: &Mat6) -> Result<[[f64; 12]; 12]> {
    let chol = n.cholesky().ok_or_else(|| Error::Numerical("inertia matrix is not positive definite".into()))?;
    let nk = chol.solve(k);
    let nd = chol.solve(d);
    let mut a = [[0.0; 12]; 12];
    for i in 0..6 {
        a[i][i + 6] = 1.0;
        for j in 0..6 {
            a[i + 6][j] = -nk[(i, j)];
            a[i + 6][j + 6] = -nd[(i, j)];
        }
    }
    Ok(a)
}

/// Solve `(λ²N + λD + K) z = 0` for any symmetric `D` (faer's general eigensolver on a
/// balanced 12×12 first-order form).
///
/// With `N = LLᵀ`, `y = Lᵀz`, `Ã = L⁻¹KL⁻ᵀ`, `D̃ = L⁻¹DL⁻ᵀ` and `ω = √(tr Ã / 6)`, the state
/// `(y, ẏ/ω)` has the matrix `[[0, ωI], [−Ã/ω, −D̃]]`: the same eigenvalues as
/// [`first_order_matrix`], with blocks of one size. Its eigenvalues are about a hundred
/// times more accurate than those of the unbalanced form, whose blocks differ by `μ²`
/// (measured against the fast kernel's own QR iteration, which works on this form too).
pub fn damped_general(k: &Mat6, d: &Mat6, n: &Mat6) -> Result<GeneralSolution> {
    let chol = n.cholesky().ok_or_else(|| Error::Numerical("inertia matrix is not positive definite".into()))?;
    let linv =
        chol.l().try_inverse().ok_or_else(|| Error::Numerical("inertia matrix Cholesky factor is singular".into()))?;
    let a = linv * k * linv.transpose();
    let dt = linv * d * linv.transpose();
    let trace = a.trace() / 6.0;
    let w = if trace > 0.0 { trace.sqrt() } else { 1.0 };
    let at = |i: usize, j: usize| match (i < 6, j < 6) {
        (true, true) => 0.0,
        (true, false) => {
            if j - 6 == i {
                w
            } else {
                0.0
            }
        }
        (false, true) => -a[(i - 6, j)] / w,
        (false, false) => -dt[(i - 6, j - 6)],
    };
    let (vals, vecs) = general_eigen(12, at, "the 12×12 first-order matrix")?;
    let back = linv.transpose().map(|x| Complex::new(x, 0.0));
    let mut pairs: Vec<(Complex, [Complex; 6])> = vals
        .iter()
        .zip(&vecs)
        .map(|(l, v)| {
            let z = back * nalgebra::Vector6::from_fn(|i, _| v[i]);
            (*l, std::array::from_fn(|i| z[i]))
        })
        .collect();
    pairs.sort_by(|a, b| cmp_complex(&a.0, &b.0));
    let mut ev = [Complex::new(0.0, 0.0); 12];
    for (e, p) in ev.iter_mut().zip(&pairs) {
        *e = p.0;
    }
    Ok(GeneralSolution { pairs, modes: damped_from_eigenvalues(ev) })
}

/// The general damped modes from the 12 eigenvalues, in any order: sorted as
/// [`DampedModes::eigenvalues`], conjugate pairs and tiny imaginary parts cleaned so that
/// the output is exactly symmetric (`|Im λ| ≤ 1e-7 |λ|` or `≤ 1e-14 max|λ|` is real), the
/// damping ratios and the slowest decay. No allocation: the fast kernel's general path
/// calls it per pose.
pub(crate) fn damped_from_eigenvalues(mut ev: [Complex; 12]) -> DampedModes {
    ev.sort_by(cmp_complex);
    let scale = ev.iter().map(|l| l.norm()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    for l in &mut ev {
        if l.im.abs() <= 1e-7 * l.norm() || l.im.abs() <= 1e-14 * scale {
            l.im = 0.0;
        }
    }
    DampedModes {
        eigenvalues: ev,
        damping_ratios: general_damping_ratios(&ev, scale),
        decay_min_per_s: slowest_decay(&ev),
        proportional_xi: None,
    }
}

fn general_damping_ratios(ev: &[Complex; 12], scale: f64) -> [f64; 6] {
    // (natural frequency, ζ) per mode
    let mut modes = [(0.0, 0.0); 12];
    let mut count = 0;
    for l in ev.iter().filter(|l| l.im > 0.0) {
        let w = l.norm();
        modes[count] = (w, if w > 0.0 { -l.re / w } else { 0.0 });
        count += 1;
    }
    let mut reals = [0.0; 12];
    let mut n_real = 0;
    for l in ev.iter().filter(|l| l.im == 0.0) {
        reals[n_real] = -l.re;
        n_real += 1;
    }
    let reals = &mut reals[..n_real];
    reals.sort_by(f64::total_cmp);
    let h = reals.len() / 2;
    for i in 0..h {
        // slow roots lie in [1/ξ, 2/ξ] and *fall* with μ; fast ones rise: pair in reverse
        let (a, b) = (reals[h - 1 - i].max(0.0), reals[h + i].max(0.0));
        let w = (a * b).sqrt();
        modes[count] = (w, if w > 1e-12 * scale { (a + b) / (2.0 * w) } else { 0.0 });
        count += 1;
    }
    let modes = &mut modes[..count];
    modes.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut z = [0.0; 6];
    for (zi, m) in z.iter_mut().zip(modes.iter()) {
        *zi = m.1;
    }
    z
}
