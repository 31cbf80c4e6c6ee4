//! The certificate's model of a platform: `μ_min` as the least singular value of a 6×6
//! matrix `J(q)` whose only pose dependence is six unit vectors.
//!
//! In the frame with origin at the centre of mass and the platform's axes, the inertia is the
//! constant `N = diag(I_c, m I₃)` (massless legs) and the unit wrench of leg `i` is
//! `((bᵢᴾ − cᴾ) × vᵢ; vᵢ)` with `vᵢ = Rᵀuᵢ` the leg's direction in platform axes. The
//! harmonic frequencies `μ` are the singular values of `J = diag(√k) Wᵀ N^{-1/2}`, whose row
//! `i` is `vᵢᵀ Cᵢ` with the constant 3×6 matrix `Cᵢ = √kᵢ [−[βᵢ]× I_c^{-1/2} | I₃/√m]`,
//! `βᵢ = bᵢᴾ − cᴾ`. The leg direction is `vᵢ = eᵢ/|eᵢ|`, `eᵢ(q) = bᵢᴾ + Rᵀ(p − aᵢ)`, and
//! `|eᵢ|` is the leg length.

use nalgebra::{SMatrix, SymmetricEigen};

use crate::math::{Mat3, Mat6, Vec3};
use crate::platform::Platform;

/// A 3×6 matrix.
pub(crate) type Mat36 = SMatrix<f64, 3, 6>;

/// The platform's constants for the certificate.
#[derive(Clone, Debug)]
pub(crate) struct Model {
    /// Base joints `aᵢ`, base frame, m.
    pub(crate) a: [Vec3; 6],
    /// Platform joints `bᵢᴾ`, platform frame, m.
    pub(crate) b: [Vec3; 6],
    /// `|bᵢᴾ|`, m: how far a rotation moves the platform joint.
    pub(crate) b_norm: [f64; 6],
    /// `Cᵢ = √kᵢ [−[βᵢ]× I_c^{-1/2} | I₃/√m]`.
    pub(crate) c: [Mat36; 6],
    /// Upper bounds of `‖Cᵢ‖₂²`.
    pub(crate) c_norm2: [f64; 6],
    /// Stroke limits, m.
    pub(crate) length_min: Option<f64>,
    pub(crate) length_max: Option<f64>,
}

/// `[x]×`.
pub(crate) fn skew(x: &Vec3) -> Mat3 {
    Mat3::new(0.0, -x.z, x.y, x.z, 0.0, -x.x, -x.y, x.x, 0.0)
}

impl Model {
    pub(crate) fn new(platform: &Platform) -> Self {
        let payload = platform.payload();
        let m = payload.mass();
        let axes = payload.principal_axes().into_inner();
        let moments = payload.principal_moments();
        let s = axes * Mat3::from_diagonal(&moments.map(|i| 1.0 / i.sqrt())) * axes.transpose();
        let com = payload.com();
        let k = platform.legs().stiffness().expect("the certificate is for constant leg stiffness (checked before)");
        let b = *platform.platform_joints();
        let mut c = [Mat36::zeros(); 6];
        let mut c_norm2 = [0.0; 6];
        for i in 0..6 {
            let beta = b[i] - com;
            let mut ci = Mat36::zeros();
            ci.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-skew(&beta) * s));
            ci.fixed_view_mut::<3, 3>(0, 3).copy_from(&(Mat3::identity() / m.sqrt()));
            ci *= k[i].sqrt();
            // ‖C‖₂² = λ_max(C Cᵀ); the symmetric eigen-solver is backward stable (error far
            // below 1e-12 of the norm), and the Frobenius norm is a bound that never fails
            let cct = ci * ci.transpose();
            let lmax = SymmetricEigen::new(cct).eigenvalues.max();
            let frob = cct.trace();
            c_norm2[i] = (lmax * (1.0 + 1e-9)).min(frob * (1.0 + 1e-12));
            c[i] = ci;
        }
        Model {
            a: *platform.base_joints(),
            b,
            b_norm: b.map(|x| x.norm()),
            c,
            c_norm2,
            length_min: platform.legs().length_min(),
            length_max: platform.legs().length_max(),
        }
    }

    /// Whether a leg of this length is in the stroke (the library's one rule).
    pub(crate) fn in_stroke(&self, l: f64) -> bool {
        l > crate::platform::MIN_LEG_LENGTH
            && self.length_min.is_none_or(|m| l >= m)
            && self.length_max.is_none_or(|m| l <= m)
    }
}

/// `R = Rz(yaw)·Ry(pitch)·Rx(roll)`, its partial derivatives by roll, pitch, yaw, and its
/// second partial derivatives (`[j][k]`, symmetric).
pub(crate) fn rotation_and_derivatives(roll: f64, pitch: f64, yaw: f64) -> (Mat3, [Mat3; 3], [[Mat3; 3]; 3]) {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    // the elemental rotations and their first and second derivatives
    let x = [
        Mat3::new(1.0, 0.0, 0.0, 0.0, cr, -sr, 0.0, sr, cr),
        Mat3::new(0.0, 0.0, 0.0, 0.0, -sr, -cr, 0.0, cr, -sr),
        Mat3::new(0.0, 0.0, 0.0, 0.0, -cr, sr, 0.0, -sr, -cr),
    ];
    let y = [
        Mat3::new(cp, 0.0, sp, 0.0, 1.0, 0.0, -sp, 0.0, cp),
        Mat3::new(-sp, 0.0, cp, 0.0, 0.0, 0.0, -cp, 0.0, -sp),
        Mat3::new(-cp, 0.0, -sp, 0.0, 0.0, 0.0, sp, 0.0, -cp),
    ];
    let z = [
        Mat3::new(cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0),
        Mat3::new(-sy, -cy, 0.0, cy, -sy, 0.0, 0.0, 0.0, 0.0),
        Mat3::new(-cy, sy, 0.0, -sy, -cy, 0.0, 0.0, 0.0, 0.0),
    ];
    // order of differentiation of each factor for a multi-index over (roll, pitch, yaw)
    let term = |n: [usize; 3]| z[n[2]] * y[n[1]] * x[n[0]];
    let unit = |j: usize| {
        let mut n = [0; 3];
        n[j] = 1;
        n
    };
    let r = term([0, 0, 0]);
    let d1 = [term(unit(0)), term(unit(1)), term(unit(2))];
    let d2 = std::array::from_fn(|j| {
        std::array::from_fn(|k| {
            let mut n = unit(j);
            n[k] += 1;
            term(n)
        })
    });
    (r, d1, d2)
}

/// The legs at one pose `q = [x, y, z, roll, pitch, yaw]` (m, rad), in the platform's
/// axes: `eᵢ`, the lengths, and (optionally) the first and second partial derivatives of
/// `eᵢ`.
pub(crate) struct LegsAt {
    pub(crate) e: [Vec3; 6],
    pub(crate) len: [f64; 6],
    /// `∂eᵢ/∂q_j`, column `j`.
    pub(crate) de: [SMatrix<f64, 3, 6>; 6],
    /// `∂²eᵢ/∂q_j∂q_k`, `[i][j][k]`.
    pub(crate) dde: Box<[[[Vec3; 6]; 6]; 6]>,
}

impl Model {
    pub(crate) fn legs_at(&self, q: &[f64; 6], derivatives: bool) -> LegsAt {
        let (r, dr, ddr) = rotation_and_derivatives(q[3], q[4], q[5]);
        let p = Vec3::new(q[0], q[1], q[2]);
        let rt = r.transpose();
        let mut out = LegsAt {
            e: [Vec3::zeros(); 6],
            len: [0.0; 6],
            de: [SMatrix::zeros(); 6],
            dde: Box::new([[[Vec3::zeros(); 6]; 6]; 6]),
        };
        for i in 0..6 {
            let g = p - self.a[i];
            let e = self.b[i] + rt * g;
            out.e[i] = e;
            out.len[i] = e.norm();
            if derivatives {
                // e = bᴾ + Rᵀ(p − a): ∂e/∂p_j = Rᵀe_j, ∂e/∂φ_j = (∂_jR)ᵀ g,
                // ∂²e/∂p_j∂φ_k = (∂_kR)ᵀ e_j, ∂²e/∂φ_j∂φ_k = (∂_jkR)ᵀ g, ∂²e/∂p∂p = 0
                let de = &mut out.de[i];
                for j in 0..3 {
                    de.set_column(j, &rt.column(j));
                    de.set_column(3 + j, &(dr[j].transpose() * g));
                }
                let dde = &mut out.dde[i];
                for j in 0..3 {
                    for k in 0..3 {
                        let mixed: Vec3 = dr[k].row(j).transpose();
                        dde[j][3 + k] = mixed;
                        dde[3 + k][j] = mixed;
                        dde[3 + j][3 + k] = ddr[j][k].transpose() * g;
                    }
                }
            }
        }
        out
    }

    /// `J(q)` from the leg directions `vᵢ` (rows `vᵢᵀ Cᵢ`).
    pub(crate) fn jacobian(&self, v: &[Vec3; 6]) -> Mat6 {
        let mut j = Mat6::zeros();
        for i in 0..6 {
            let row = v[i].transpose() * self.c[i];
            j.set_row(i, &row);
        }
        j
    }

    /// `μ_min` and `μ_max` at the pose of coordinates `c` (m, deg) (rad/s), and whether
    /// every leg is in its stroke; the singular values of `J` by nalgebra's SVD. The pose
    /// and the leg lengths are computed as [`Platform::legs_at`] does (the same bits), so
    /// reachability agrees with the reference model's at the pose `--pose` would name.
    pub(crate) fn mu_at_deg(&self, c: &[f64; 6]) -> PoseValue {
        let pose = crate::pose::Pose::from_array_deg(c);
        let rt = pose.rotation.matrix().transpose();
        let mut reachable = true;
        let mut v = [Vec3::zeros(); 6];
        for i in 0..6 {
            let d = pose.transform_point(&self.b[i]) - self.a[i];
            let l = d.norm();
            reachable &= l.is_finite() && self.in_stroke(l);
            v[i] = rt * d / l;
        }
        let j = self.jacobian(&v);
        let sv = j.singular_values();
        let det = j.determinant();
        let finite = sv.iter().all(|s| s.is_finite());
        PoseValue {
            mu_min: if finite { sv.min() } else { f64::NAN },
            mu_max: if finite { sv.max() } else { f64::NAN },
            reachable: reachable && finite,
            det,
        }
    }
}

/// `μ` at one pose.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PoseValue {
    pub(crate) mu_min: f64,
    pub(crate) mu_max: f64,
    pub(crate) reachable: bool,
    /// `det J`: its sign changes across a singular pose.
    pub(crate) det: f64,
}
