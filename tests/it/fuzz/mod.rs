//! Generated input for every parser of the core (proptest): the specs of the command line's
//! arguments and the platform files. Each test runs a few thousand cases in the test command
//! and as many as `scripts/fuzz.sh` asks for (PROPTEST_CASES, PROPTEST_RNG_SEED).

// the runner the CLI's generated-input tests use too
#[path = "../../../crates/cli/src/fuzz/harness.rs"]
mod harness;
mod platform;
mod specs;
