//! The key-value metadata of a Parquet sweep's footer: the core's keys for this sweep.

use std::ops::Range;

use stewart_vib::{Grid, Platform, Shard, Source, metadata};

use crate::cli::SweepArgs;

/// Footer key-value metadata of a Parquet sweep.
pub(super) fn footer_metadata(
    platform: &Platform,
    grid: &Grid,
    args: &SweepArgs,
    columns: &[stewart_vib::Column],
    shard: Shard,
    ids: &Range<u64>,
) -> Vec<(String, String)> {
    metadata("stewart-sweep", crate::VERSION, platform, args.model.frame, columns, Source::Grid { grid, shard, ids })
}
