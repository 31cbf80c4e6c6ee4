//! Patterson–Lipkin eigenstiffnesses: `M s = γ Q₀ s`, `Q₀ = [[0, I], [I, 0]]`.
//!
//! **Positive definiteness.** "Three positive and three negative γ" is *not* sufficient:
//! `M = −I` has that too. `M ≻ 0` iff every γ is real and every principal screw has
//! `sᵢᵀ M sᵢ = γᵢ sᵢᵀQ₀sᵢ = 2γᵢ ωᵢ·vᵢ > 0`, i.e. its pitch has the sign of its γ.

use crate::analysis::linalg::{cmp_complex, general_eigen};
use crate::error::Result;
use crate::math::{Complex, Mat6, Screw, q0};
use crate::screw::screw_axis;

/// Eigenstiffnesses and principal screws of a symmetric 6×6 matrix.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Eigenstiffnesses {
    /// `γᵢ`, sorted by real then imaginary part.
    pub values: [Complex; 6],
    /// Principal screws (columns `(ω; v)`), real and unit-norm when every γ is real
    /// (largest-|·| component positive); `None` when some γ is complex.
    pub screws: Option<Mat6>,
    /// Pitches of the principal screws, m/rad (`None` when some γ is complex).
    pub pitches: Option<[f64; 6]>,
    /// `M ≻ 0` by the correct test (every γ real and every `sᵢᵀ M sᵢ > 0`).
    pub positive_definite: bool,
}

/// Eigenstiffnesses of `m` (symmetric), from the general eigenproblem of `Q₀ M`
/// (`Q₀⁻¹ = Q₀`).
///
/// ```
/// use stewart_vib::{eigenstiffnesses, Mat6};
/// // M = −I: three positive and three negative γ, and yet not positive definite
/// let e = eigenstiffnesses(&(-Mat6::identity())).unwrap();
/// assert_eq!(e.values.iter().filter(|g| g.re > 0.0).count(), 3);
/// assert!(!e.positive_definite);
/// assert!(eigenstiffnesses(&Mat6::identity()).unwrap().positive_definite);
/// ```
pub fn eigenstiffnesses(m: &Mat6) -> Result<Eigenstiffnesses> {
    // the problem is homogeneous (γ(cM) = c·γ(M), the screws unchanged): solved for M scaled
    // by a power of two to entries of order one, so that neither entries near the largest
    // double overflow nor subnormal ones underflow in the solver
    let largest = m.abs().max();
    if !largest.is_finite() {
        return Err(crate::error::Error::invalid("matrix", format!("max |M| = {largest}"), "must be finite"));
    }
    if largest == 0.0 || (largest > 1e-150 && largest < 1e150) {
        return solve(m);
    }
    let e = largest.log2().round() as i32;
    let (down, up) = (power_of_two(-e), power_of_two(e));
    // two steps: 2^±e alone may not be a double (e up to 1074)
    let scaled = m.map(|x| x * down.0 * down.1);
    let mut r = solve(&scaled)?;
    r.values = r.values.map(|g| g * up.0 * up.1);
    if r.values.iter().any(|g| !g.re.is_finite() || !g.im.is_finite()) {
        return Err(crate::error::Error::invalid(
            "matrix",
            format!("max |M| = {largest:e}"),
            "has eigenstiffnesses beyond the range of a double",
        ));
    }
    Ok(r)
}

/// `2^e` as two factors that are doubles (`|e| ≤ 2·1022`).
fn power_of_two(e: i32) -> (f64, f64) {
    let a = e / 2;
    (2f64.powi(a), 2f64.powi(e - a))
}

/// [`eigenstiffnesses`] of a matrix of moderate entries.
fn solve(m: &Mat6) -> Result<Eigenstiffnesses> {
    let qm = q0() * m;
    let (vals, vecs) = general_eigen(6, |i, j| qm[(i, j)], "Q₀M")?;
    let mut order: Vec<usize> = (0..6).collect();
    order.sort_by(|&a, &b| cmp_complex(&vals[a], &vals[b]));
    let values: [Complex; 6] = std::array::from_fn(|i| vals[order[i]]);
    let scale = m.abs().max().max(f64::MIN_POSITIVE);
    let all_real = values.iter().all(|g| g.im.abs() <= 1e-9 * g.norm().max(1e-300) || g.im.abs() <= 1e-13 * scale);
    if !all_real {
        return Ok(Eigenstiffnesses { values, screws: None, pitches: None, positive_definite: false });
    }
    let values = values.map(|g| Complex::new(g.re, 0.0));
    let mut screws = Mat6::zeros();
    for (j, &k) in order.iter().enumerate() {
        screws.set_column(j, &real_unit(&vecs[k]));
    }
    let pitches: [f64; 6] =
        std::array::from_fn(|j| screw_axis(&screws.column(j).into_owned()).map_or(0.0, |a| a.pitch));
    // a principal screw with sᵀMs ≤ 0 (relative to |M|) means M is not positive definite
    let positive_definite = (0..6).all(|j| {
        let s = screws.column(j);
        (s.transpose() * m * s)[0] > 1e-12 * scale
    }) && screws.determinant().abs() > 1e-12;
    Ok(Eigenstiffnesses { values, screws: Some(screws), pitches: Some(pitches), positive_definite })
}

/// A complex eigenvector of a real eigenvalue, rotated to be real, normalised, sign fixed.
fn real_unit(v: &[Complex]) -> Screw {
    let imax = (0..v.len()).max_by(|&a, &b| v[a].norm().total_cmp(&v[b].norm())).unwrap_or(0);
    let phase = v[imax].conj() / v[imax].norm();
    let s = Screw::from_fn(|i, _| (v[i] * phase).re);
    let n = s.norm();
    if n > 0.0 { s / n } else { s }
}
