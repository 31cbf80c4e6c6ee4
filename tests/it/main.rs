//! Cross-crate integration tests of the core model: every quantity checked against the same
//! quantity computed another way.

mod api;
mod certify;
mod common;
mod docs;
mod errors;
mod frames;
mod fuzz;
mod grid;
mod inertia;
mod integration;
mod kernel;
mod kernel_general;
mod kernel_load;
mod kernel_modes;
mod kernel_struts;
mod load;
mod load_dynamics;
mod modes;
mod overdamping;
mod singular;
mod stiffness;
mod struts;
