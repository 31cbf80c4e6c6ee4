//! The moving body: mass, centre of mass, inertia (validated), and its 6×6 inertia matrix
//! `N` at a pose.

use nalgebra::SymmetricEigen;

use crate::error::{Error, Result, finite};
use crate::frame::Frame;
use crate::math::{Mat3, Mat6, Rot3, Vec3};
use crate::pose::Pose;
use crate::screw::skew;

/// The moving platform with what it carries: validated on construction, read-only after
/// (its principal moments and axes are derived from the inertia once, so a changed field
/// could leave them stale):
///
/// ```compile_fail,E0616
/// let mut payload = stewart_vib::Platform::default().payload().clone();
/// payload.inertia = stewart_vib::Mat3::identity(); // private: build a new Payload instead
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Payload {
    mass: f64,
    com: Vec3,
    inertia: Mat3,
    principal_moments: Vec3,
    principal_axes: Rot3,
}

impl Payload {
    /// A validated payload.
    pub fn new(mass: f64, com: Vec3, inertia: Mat3) -> Result<Self> {
        finite("payload.mass", mass)?;
        if mass <= 0.0 {
            return Err(Error::invalid("payload.mass", mass, "must be > 0 kg"));
        }
        for (i, c) in com.iter().enumerate() {
            finite(&format!("payload.com[{i}]"), *c)?;
        }
        for (k, v) in inertia.iter().enumerate() {
            finite(&format!("payload.inertia[{}][{}]", k % 3, k / 3), *v)?;
        }
        let scale = inertia.abs().max().max(f64::MIN_POSITIVE);
        if (inertia - inertia.transpose()).abs().max() > 1e-9 * scale {
            return Err(Error::invalid("payload.inertia", fmt_mat3(&inertia), "must be symmetric"));
        }
        let sym = (inertia + inertia.transpose()) * 0.5;
        let eig = SymmetricEigen::try_new(sym, 1e-15, 1000)
            .ok_or_else(|| Error::Numerical("eigen-decomposition of payload.inertia did not converge".into()))?;
        let mut idx = [0usize, 1, 2];
        idx.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let moments = Vec3::new(eig.eigenvalues[idx[0]], eig.eigenvalues[idx[1]], eig.eigenvalues[idx[2]]);
        if moments[0] <= 0.0 {
            return Err(Error::invalid(
                "payload.inertia",
                fmt_mat3(&inertia),
                format!("must be positive definite (least principal moment {:e} kg m²)", moments[0]),
            ));
        }
        if moments[0] + moments[1] < moments[2] * (1.0 - 1e-9) {
            return Err(Error::invalid(
                "payload.inertia",
                fmt_mat3(&inertia),
                format!(
                    "is not physically realisable: principal moments {:e}, {:e}, {:e} break the triangle inequality I1 + I2 >= I3",
                    moments[0], moments[1], moments[2]
                ),
            ));
        }
        let mut axes = Mat3::from_columns(&[
            eig.eigenvectors.column(idx[0]).into_owned(),
            eig.eigenvectors.column(idx[1]).into_owned(),
            eig.eigenvectors.column(idx[2]).into_owned(),
        ]);
        // deterministic signs (largest-|·| component positive) then a right-handed triad
        for j in 0..3 {
            let c = axes.column(j);
            let imax = c.iamax();
            if c[imax] < 0.0 {
                axes.column_mut(j).neg_mut();
            }
        }
        if axes.determinant() < 0.0 {
            axes.column_mut(2).neg_mut();
        }
        let principal_axes = Rot3::from_matrix_unchecked(axes);
        Ok(Payload { mass, com, inertia: sym, principal_moments: moments, principal_axes })
    }

    /// Mass, kg, > 0.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Centre of mass in the platform frame, m.
    pub fn com(&self) -> Vec3 {
        self.com
    }

    /// Inertia about the centre of mass in platform axes, kg m²: symmetric, positive
    /// definite, principal moments obeying the triangle inequality.
    pub fn inertia(&self) -> Mat3 {
        self.inertia
    }

    /// Principal moments about the centre of mass, ascending, kg m².
    pub fn principal_moments(&self) -> Vec3 {
        self.principal_moments
    }

    /// Principal axes (columns) in platform axes, in the order of
    /// [`principal_moments`](Self::principal_moments), right-handed.
    pub fn principal_axes(&self) -> Rot3 {
        self.principal_axes
    }
}

impl Payload {
    /// Centre of mass in the base frame at a pose, `c = p + R cᴾ`.
    pub fn com_at(&self, pose: &Pose) -> Vec3 {
        pose.transform_point(&self.com)
    }

    /// `N = [[I_o, mC], [mCᵀ, m I₃]]` about the base frame's origin, `C = [c]×`,
    /// `I_o = R I_c Rᵀ − m C²` (parallel axis); `½ sᵀ N s` is the kinetic energy of the
    /// twist `s` (base frame, `(ω; v)`).
    pub fn inertia_base(&self, pose: &Pose) -> Mat6 {
        let c = self.com_at(pose);
        let cm = skew(&c);
        let r = pose.rotation.matrix();
        let m = self.mass;
        let io = r * self.inertia * r.transpose() - m * cm * cm;
        let mut n = Mat6::zeros();
        n.fixed_view_mut::<3, 3>(0, 0).copy_from(&io);
        n.fixed_view_mut::<3, 3>(0, 3).copy_from(&(m * cm));
        n.fixed_view_mut::<3, 3>(3, 0).copy_from(&(m * cm.transpose()));
        for i in 3..6 {
            n[(i, i)] = m;
        }
        (n + n.transpose()) * 0.5
    }

    /// The `com` frame at a pose: origin at the centre of mass, axes along the principal
    /// axes (ascending moments). `N` there is `diag(I₁, I₂, I₃, m, m, m)`.
    pub fn com_frame(&self, pose: &Pose) -> Frame {
        Frame::new(pose.rotation * self.principal_axes(), self.com_at(pose))
    }
}

fn fmt_mat3(m: &Mat3) -> String {
    format!(
        "[[{}, {}, {}], [{}, {}, {}], [{}, {}, {}]]",
        m[(0, 0)],
        m[(0, 1)],
        m[(0, 2)],
        m[(1, 0)],
        m[(1, 1)],
        m[(1, 2)],
        m[(2, 0)],
        m[(2, 1)],
        m[(2, 2)]
    )
}
