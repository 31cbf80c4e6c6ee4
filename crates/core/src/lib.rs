//! # stewart-vib
//!
//! Vibration and over-damping analysis of Stewart platforms after Selig & Ding, *Theory of
//! Vibrations in Stewart Platforms*: legs as spring-dashpots, the stiffness `K`, damping `D`
//! and inertia `N` matrices, Ball's harmonic screws, the 12 damped eigen-solutions, the
//! over-damping condition `ξ²K − 4N ≻ 0` (and Duffin's for non-proportional damping), and
//! Patterson–Lipkin eigenstiffnesses.
//!
//! Conventions: screws (twists) are `(ω; v)`, angular part first, `v` the velocity of the
//! point at the frame's origin; wrenches are `(M; F)`. SI units (m, kg, s, N, rad).
//! Orientation `R = Rz(yaw)·Ry(pitch)·Rx(roll)`. Eigenvalues are sorted ascending.
//!
//! ```
//! use stewart_vib::{FrameChoice, Platform};
//! let platform = Platform::default_platform();
//! let a = platform.analyze(&platform.home, FrameChoice::Com).unwrap();
//! let f_min = a.modes.frequencies_hz()[0];
//! assert!((f_min - 83.12).abs() < 0.01);
//! assert!(a.overdamping.overdamped);
//! ```

pub extern crate nalgebra;

mod analysis;
mod config;
mod eigenstiffness;
mod error;
mod evaluate;
mod extreme;
mod frame;
mod grid;
mod inertia;
mod kernel;
mod lanes;
mod legs;
mod linalg;
mod math;
mod modes;
mod overdamping;
mod platform;
mod pose;
mod screw;

pub use analysis::{Analysis, SINGULAR_CONDITION, condition_number};
pub use config::{GeometryFile, HomeFile, LegsFile, PayloadFile, PerLeg, PlatformFile, SymmetricFile};
pub use eigenstiffness::{Eigenstiffnesses, eigenstiffnesses};
pub use error::{Error, Result};
pub use evaluate::{
    Column, ColumnType, DEFAULT_COLUMNS, Evaluator, ModeValues, Row, RowValues, Value, WARM_BLOCK, parse_columns,
    row_values, warm_pieces,
};
pub use extreme::{
    IterationStats, extreme_eigenvalues, iteration_stats, kernel_extremes, kernel_extremes_warm, min_eigenvalue,
    reset_iteration_stats,
};
pub use frame::{Frame, FrameChoice};
pub use grid::{AXES, Axis, Grid, Shard, pose_from_coordinates};
pub use kernel::DefaultValues;
pub use legs::{LegState, MIN_LEG_LENGTH};
pub use math::{Complex, Mat3, Mat6, Rot3, Screw, Vec3, Wrench, q0, symmetrize};
pub use modes::{
    DampedModes, GeneralSolution, HarmonicModes, damped_general, damped_proportional, first_order_matrix,
    harmonic_modes, proportional_pair,
};
pub use overdamping::{
    Overdamping, duffin_certificate, leg_wise_terms, overdamping_general, overdamping_matrix, overdamping_proportional,
    xi_required,
};
pub use platform::{Legs, Payload, Platform, Symmetric};
pub use pose::Pose;
pub use screw::{ScrewAxis, reciprocal_product, screw_axis, skew};

/// The README's Rust example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;

/// The names most programs need.
pub mod prelude {
    pub use crate::{Analysis, Error, FrameChoice, Mat6, Platform, Pose, Screw, Wrench};
}
