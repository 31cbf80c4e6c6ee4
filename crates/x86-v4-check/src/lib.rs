//! Nothing to call: the crate exists for its test (`tests/bits.rs`), which builds
//! stewart-vib with pulp's `x86-v4` feature enabled.
