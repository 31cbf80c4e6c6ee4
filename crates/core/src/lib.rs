//! # stewart-vib
//!
//! Vibration and over-damping analysis of Stewart platforms after Selig & Ding, *Theory of
//! Vibrations in Stewart Platforms*: legs as spring-dashpots, the stiffness `K`, damping `D`
//! and inertia `N` matrices, Ball's harmonic screws, the 12 damped eigen-solutions, the
//! over-damping condition `ξ²K − 4N ≻ 0` (and Duffin's for non-proportional damping), and
//! Patterson–Lipkin eigenstiffnesses.
//!
//! Conventions: screws (twists) are `(ω; v)`, angular part first, `v` the velocity of the
//! point at the frame's origin; wrenches are `(M; F)`. Orientation
//! `R = Rz(yaw)·Ry(pitch)·Rx(roll)`. Eigenvalues are sorted ascending.
//!
//! **Units.** SI everywhere (m, kg, s, N, rad). The one exception is named: a function,
//! method or field whose name ends in `_deg` takes or gives `[x, y, z, roll, pitch, yaw]`
//! with the angles in degrees — a grid's axes and a map's pose columns
//! ([`Pose::from_xyz_rpy_deg`], [`Pose::from_array_deg`], [`Pose::to_array_deg`],
//! [`Grid::coordinates_deg`], [`Row::coordinates_deg`], [`Evaluator::evaluate_table_deg`]).
//! Every other angle is in radians ([`Pose::from_xyz_rpy`], [`Pose::try_from_array_rad`],
//! [`Pose::to_array_rad`]). Other units are in the names where they are not SI base units
//! (`frequencies_hz`, `xi_req_s`).
//!
//! **Validity.** Validated types cannot be made invalid from outside: [`Platform`],
//! [`Legs`], [`Payload`], [`Grid`] and [`Shard`] have read-only fields (getters) and are
//! changed by `with_*` methods that check again; result types are `#[non_exhaustive]`.
//!
//! The crate's folders say what the code is: `platform` (the model's inputs, validated),
//! `analysis` (the reference model, per pose), `sweep` (what a map is: grid, columns,
//! evaluator, metadata, summary), `fast` (the SIMD kernel behind the evaluator, private),
//! `certify` (the workspace certificate over a box of poses, [`Platform::certify`]).
//!
//! ```
//! use stewart_vib::{FrameChoice, Platform};
//! let platform = Platform::default();
//! let a = platform.analyze(platform.home(), FrameChoice::Com).unwrap();
//! let f_min = a.modes.frequencies_hz()[0];
//! // μ² solve K s = μ² N s: the eigenvalues of L⁻¹ K L⁻ᵀ, N = L Lᵀ
//! let l_inv = a.inertia.cholesky().unwrap().l().try_inverse().unwrap();
//! let mu2 = (l_inv * a.stiffness * l_inv.transpose()).symmetric_eigenvalues().min();
//! assert!((f_min - mu2.sqrt() / std::f64::consts::TAU).abs() < 1e-9 * f_min);
//! assert!(a.overdamping.overdamped);
//! ```

pub extern crate nalgebra;

mod analysis;
mod certify;
mod error;
mod fast;
mod frame;
mod math;
mod platform;
mod pose;
mod screw;
mod sweep;

pub use analysis::eigenstiffness::{Eigenstiffnesses, eigenstiffnesses};
pub use analysis::modes::{
    DampedModes, GeneralSolution, HarmonicModes, damped_general, damped_proportional, first_order_matrix,
    harmonic_modes, proportional_pair,
};
pub use analysis::overdamping::{
    Overdamping, damping_scale_req, duffin_certificate, leg_wise_terms, overdamping_general, overdamping_matrix,
    overdamping_proportional, xi_req,
};
pub use analysis::statics::Statics;
pub use analysis::{Analysis, Matrices, SINGULAR_CONDITION, condition_number};
pub use certify::{CellRecord, CellStatus, Certificate, CertifyOptions, CertifyVerdict, PoseBox};
pub use error::{Error, Result};
pub use frame::{Frame, FrameChoice};
pub use math::{Complex, Mat3, Mat6, Rot3, Screw, Vec3, Wrench, q0, symmetrize};
pub use platform::config::{
    ActuatorFile, GeometryFile, HomeFile, JointFile, JointsFile, LegBodyFile, LegMassFile, LegsFile, LoadFile,
    PayloadFile, PerLeg, PlatformFile, SymmetricFile,
};
pub use platform::{
    Actuator, Joint, Joints, LegBody, LegDamping, LegMass, LegState, LegStiffness, Legs, Load, MIN_LEG_LENGTH, Payload,
    Platform,
};
pub use pose::{AXES, Pose};
pub use screw::{ScrewAxis, reciprocal_product, screw_axis, skew};
pub use sweep::{
    Axis, COLUMNS, Column, ColumnDef, ColumnType, DEFAULT_COLUMNS, DampingBasis, DesignedDamping, Evaluator, Extreme,
    Grid, Group, METADATA_PREFIX, ModeValues, PIECE_POSES, Read, Row, RowValues, Shard, Source, Summary, Value,
    Verdict, WINDOW_POSES, default_columns, fmt_pose, markdown_table, metadata, parse_columns, pieces, select_columns,
    with_platform_defaults,
};

/// This crate's version (`0.1.0`), e.g. for [`metadata`].
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The fast kernel's parts, for the project's own tests, benches and profiling examples:
/// not a stable API. Enabled by the `internals` feature.
#[cfg(feature = "internals")]
pub mod internals {
    pub use crate::fast::driver::WARM_BLOCK;
    pub use crate::fast::extreme::{
        IterationStats, extreme_eigenvalues, iteration_stats, kernel_extremes, kernel_extremes_warm, min_eigenvalue,
        reset_iteration_stats,
    };
}

/// The crate README's examples, compiled and run as doctests (the project README's Rust
/// section is the same text, checked by a test of the workspace).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

/// The names most programs need: `use stewart_vib::prelude::*;`.
pub mod prelude {
    pub use crate::{
        Analysis, COLUMNS, Column, DEFAULT_COLUMNS, Error, Evaluator, FrameChoice, Grid, Legs, Mat6, Payload, Platform,
        Pose, Row, Screw, Shard, Summary, Value, Wrench,
    };
}
