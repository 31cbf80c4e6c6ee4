//! The 6×6 inertia matrix `N` of the payload.

use crate::frame::{Frame, FrameChoice};
use crate::math::{Mat6, Vec3};
use crate::platform::Payload;
use crate::pose::Pose;
use crate::screw::skew;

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

impl FrameChoice {
    /// The concrete frame at a pose.
    pub fn resolve(&self, pose: &Pose, payload: &Payload) -> Frame {
        match self {
            FrameChoice::Base => Frame::base(),
            FrameChoice::Platform => Frame::new(pose.rotation, pose.position),
            FrameChoice::Com => payload.com_frame(pose),
            FrameChoice::Custom(f) => *f,
        }
    }
}
