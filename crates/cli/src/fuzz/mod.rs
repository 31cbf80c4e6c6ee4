//! Generated input for every parser of the command line (proptest): the arguments as clap
//! parses them (`--shard`, `--columns`, `--frame`, `--tol`, `--size`, `--x`/`--y`,
//! `--value`, `--where`, `inspect --pose`, `certify --box`), the `stewart_vib.*` footer keys
//! of a map read back, and truncated and bit-flipped map files through `summary` and `plot`.
//! In-process (the commands' functions, not a process per case); the core's parsers are
//! tested the same way in tests/it/fuzz.

mod args;
mod damaged;
mod footer;
pub(crate) mod harness;
