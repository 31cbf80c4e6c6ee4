//! Small dense kernels shared by the modules: a capped symmetric eigen-solver with sorted
//! output and deterministic signs, and the general (non-symmetric) eigen-solver (faer).

use faer::Mat;
use nalgebra::SymmetricEigen;

use crate::error::{Error, Result};
use crate::math::{Complex, Mat6, Screw, symmetrize};

/// Eigenvalues ascending and eigenvectors (columns, largest-|·| component positive) of a
/// symmetric 6×6 matrix.
pub(crate) fn sym_eigen(m: &Mat6, what: &str) -> Result<([f64; 6], Mat6)> {
    let e = SymmetricEigen::try_new(symmetrize(m), 1e-15, 10_000)
        .ok_or_else(|| Error::Numerical(format!("symmetric eigen-decomposition of {what} did not converge")))?;
    let mut idx = [0usize, 1, 2, 3, 4, 5];
    idx.sort_by(|&a, &b| e.eigenvalues[a].total_cmp(&e.eigenvalues[b]));
    let vals = idx.map(|i| e.eigenvalues[i]);
    let mut vecs = Mat6::zeros();
    for (j, &i) in idx.iter().enumerate() {
        vecs.set_column(j, &fix_sign(e.eigenvectors.column(i).into_owned()));
    }
    Ok((vals, vecs))
}

/// Least eigenvalue of a symmetric 6×6 matrix.
pub(crate) fn sym_min_eig(m: &Mat6, what: &str) -> Result<f64> {
    let e = SymmetricEigen::try_new(symmetrize(m), 1e-15, 10_000)
        .ok_or_else(|| Error::Numerical(format!("symmetric eigen-decomposition of {what} did not converge")))?;
    Ok(e.eigenvalues.min())
}

/// Greatest eigenvalue of a symmetric 6×6 matrix.
pub(crate) fn sym_max_eig(m: &Mat6, what: &str) -> Result<f64> {
    let e = SymmetricEigen::try_new(symmetrize(m), 1e-15, 10_000)
        .ok_or_else(|| Error::Numerical(format!("symmetric eigen-decomposition of {what} did not converge")))?;
    Ok(e.eigenvalues.max())
}

/// Flip `v` so that its largest-|·| component is positive.
pub(crate) fn fix_sign(mut v: Screw) -> Screw {
    let i = v.iamax();
    if v[i] < 0.0 {
        v.neg_mut();
    }
    v
}

/// Eigenvalues and right eigenvectors (columns) of a general real square matrix given
/// row-major by `at(i, j)`, with faer (sequential: no threads inside a pose).
pub(crate) fn general_eigen(
    n: usize,
    at: impl Fn(usize, usize) -> f64,
    what: &str,
) -> Result<(Vec<Complex>, Vec<Vec<Complex>>)> {
    let a = Mat::<f64>::from_fn(n, n, at);
    let e = a.eigen().map_err(|e| Error::Numerical(format!("eigen-decomposition of {what} failed: {e:?}")))?;
    let s = e.S();
    let u = e.U();
    let vals: Vec<Complex> = (0..n).map(|i| s[i]).collect();
    if vals.iter().any(|v| !v.re.is_finite() || !v.im.is_finite()) {
        return Err(Error::Numerical(format!("eigen-decomposition of {what} gave non-finite values")));
    }
    let vecs = (0..n).map(|j| (0..n).map(|i| u[(i, j)]).collect()).collect();
    Ok((vals, vecs))
}

/// Sort complex numbers by real part, then imaginary part, ascending.
pub(crate) fn cmp_complex(a: &Complex, b: &Complex) -> std::cmp::Ordering {
    a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im))
}
