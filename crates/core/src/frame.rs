//! Frames and the transforms of twists, wrenches and 6×6 matrices between them.
//!
//! A frame is given by its axes (a rotation) and its origin, both in the base frame. A twist
//! in the frame, `s_F`, is the base-frame twist `s_B = X s_F` with
//! `X = [[R, 0], [[o]× R, R]]`; wrenches go the dual way, `W_F = Xᵀ W_B`, so that `Wᵀs`
//! (work) is invariant, and a matrix of the form `sᵀMs` (energy) becomes the congruence
//! `M_F = Xᵀ M_B X`. Rotating the axes is an orthogonal similarity; moving the origin is
//! not, so eigenvalues of a single matrix (e.g. `min_eig`) depend on the origin, while
//! generalised eigenvalues (frequencies) do not depend on the frame at all.

use std::str::FromStr;

use crate::platform::Payload;
use crate::pose::Pose;

use crate::error::{Error, Result};
use crate::math::{Mat6, Rot3, Screw, Vec3, Wrench};
use crate::screw::skew;

/// A frame: axes and origin in the base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Axes of the frame, as a rotation from frame to base coordinates.
    pub rotation: Rot3,
    /// Origin of the frame in the base frame, m.
    pub origin: Vec3,
}

impl Frame {
    /// The base frame itself.
    pub fn base() -> Self {
        Frame { rotation: Rot3::identity(), origin: Vec3::zeros() }
    }

    /// A frame with the given axes and origin (both in the base frame).
    pub fn new(rotation: Rot3, origin: Vec3) -> Self {
        Frame { rotation, origin }
    }

    /// `X`, with `s_B = X s_F` for twists.
    pub fn twist_to_base(&self) -> Mat6 {
        let r = self.rotation.matrix();
        let mut x = Mat6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(r);
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&(skew(&self.origin) * r));
        x
    }

    /// A base-frame twist in this frame: `X⁻¹ s_B`.
    pub fn twist_from_base_frame(&self, s: &Screw) -> Screw {
        let rt = self.rotation.inverse();
        let w: Vec3 = s.fixed_rows::<3>(0).into();
        let v: Vec3 = s.fixed_rows::<3>(3).into();
        // velocity of the point at the new origin: v + ω × o
        let vo = v + w.cross(&self.origin);
        let (wf, vf) = (rt * w, rt * vo);
        Screw::new(wf.x, wf.y, wf.z, vf.x, vf.y, vf.z)
    }

    /// A base-frame wrench in this frame: `Xᵀ W_B`.
    pub fn wrench_from_base_frame(&self, w: &Wrench) -> Wrench {
        self.twist_to_base().transpose() * w
    }

    /// A base-frame 6×6 matrix (stiffness, damping, inertia) in this frame: `Xᵀ M X`.
    pub fn matrix_from_base_frame(&self, m: &Mat6) -> Mat6 {
        let x = self.twist_to_base();
        x.transpose() * m * x
    }
}

/// Which frame a matrix is reported in.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[non_exhaustive]
pub enum FrameChoice {
    /// The fixed base frame.
    Base,
    /// The moving platform frame at the pose.
    Platform,
    /// Origin at the centre of mass at the pose, axes along the payload's principal axes
    /// (the paper's §8 choice: `N` is diagonal there).
    #[default]
    Com,
    /// Any frame given in the base frame.
    Custom(Frame),
}

impl FrameChoice {
    /// The name used on the command line and in file metadata (`custom` for a user frame).
    pub fn name(&self) -> &'static str {
        match self {
            FrameChoice::Base => "base",
            FrameChoice::Platform => "platform",
            FrameChoice::Com => "com",
            FrameChoice::Custom(_) => "custom",
        }
    }
}

impl FromStr for FrameChoice {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "base" => Ok(FrameChoice::Base),
            "platform" => Ok(FrameChoice::Platform),
            "com" => Ok(FrameChoice::Com),
            _ => Err(Error::invalid("frame", format!("{s:?}"), "must be one of base, platform, com")),
        }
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
