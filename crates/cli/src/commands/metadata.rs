//! The key-value metadata of a Parquet sweep's footer.

use std::ops::Range;

use stewart_vib::{Grid, Platform, Shard};

use crate::cli::SweepArgs;

/// Footer key-value metadata of a Parquet sweep.
pub(super) fn footer_metadata(
    platform: &Platform,
    grid: &Grid,
    args: &SweepArgs,
    shard: Shard,
    ids: &Range<u64>,
) -> Vec<(String, String)> {
    let cols: Vec<String> = args.columns.0.iter().map(stewart_vib::Column::name).collect();
    [
        ("stewart_vib.version", env!("CARGO_PKG_VERSION").to_owned()),
        ("stewart_vib.tool", format!("stewart-sweep {}", env!("CARGO_PKG_VERSION"))),
        ("stewart_vib.platform", platform.to_json()),
        ("stewart_vib.grid", grid.to_string()),
        ("stewart_vib.grid_spec", grid.spec().to_owned()),
        ("stewart_vib.grid_poses", grid.len().to_string()),
        ("stewart_vib.frame", args.model.frame.name().to_owned()),
        ("stewart_vib.shard", shard.to_string()),
        ("stewart_vib.pose_ids", format!("{}..{}", ids.start, ids.end)),
        ("stewart_vib.columns", cols.join(",")),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_owned(), v))
    .collect()
}
