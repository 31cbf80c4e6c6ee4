//! End-to-end tests of the `stewart-sweep` binary: bad input, sweep output read back with
//! the parquet crate, CSV vs Parquet, thread- and shard-independence, inspect against the
//! core library, summaries and merges of shards, a real Slurm job array's maps, plots of maps, init
//! and the example platform files, interruptions and closed pipes.

mod certify;
mod common;
mod docs;
mod errors;
mod help;
mod init;
mod inspect;
mod integrity;
mod interrupt;
mod merge;
mod plot;
mod shell;
mod slurm;
mod struts;
mod summary;
mod sweep;
mod version;
