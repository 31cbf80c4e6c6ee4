//! The key-value metadata of a map (`stewart_vib.*`): what the CLI writes in the Parquet
//! footer and on the embedded Arrow schema, and what the Python tables carry, so that a
//! map file says which platform, grid, frame, shard and columns made it.

use std::ops::Range;

use super::columns::Column;
use super::grid::{Grid, Shard};
use crate::frame::FrameChoice;
use crate::platform::Platform;

/// The prefix of every key.
pub const PREFIX: &str = "stewart_vib.";

/// Where the rows of a map come from: a grid's shard, or a table of poses.
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub enum Source<'a> {
    /// Pose ids `ids` of `grid`, the shard `shard` of it.
    Grid {
        /// The grid.
        grid: &'a Grid,
        /// Its shard.
        shard: Shard,
        /// The pose ids of the rows.
        ids: &'a Range<u64>,
    },
    /// Poses given as a table (no grid).
    Table,
}

/// The metadata of a map made by `tool` (e.g. `stewart-sweep`) of version `version` (what
/// `--version` prints after the name, e.g. `0.1.0 (abc1234)`: the version and the commit it
/// was built from; [`crate::VERSION`] for this crate's version alone) of `platform` in `frame`,
/// with `columns`, from `source`: the keys `stewart_vib.version` (`version`), `.tool`
/// (`tool version`), `.platform` (the normalised platform file as JSON), then for a grid
/// `.grid` (every axis), `.grid_spec` (as given), `.grid_poses`, and `.frame`, `.shard`
/// (`K/N`), `.pose_ids` (`lo..hi`), then `.columns` (comma list); a table has no grid,
/// shard or pose-id keys.
pub fn metadata(
    tool: &str,
    version: &str,
    platform: &Platform,
    frame: FrameChoice,
    columns: &[Column],
    source: Source<'_>,
) -> Vec<(String, String)> {
    let mut kv =
        vec![("version", version.to_owned()), ("tool", format!("{tool} {version}")), ("platform", platform.to_json())];
    match source {
        Source::Grid { grid, shard, ids } => kv.extend([
            ("grid", grid.to_string()),
            ("grid_spec", grid.spec().to_owned()),
            ("grid_poses", grid.pose_count().to_string()),
            ("frame", frame.name().to_owned()),
            ("shard", shard.to_string()),
            ("pose_ids", format!("{}..{}", ids.start, ids.end)),
        ]),
        Source::Table => kv.push(("frame", frame.name().to_owned())),
    }
    let names: Vec<&str> = columns.iter().map(|c| c.name()).collect();
    kv.push(("columns", names.join(",")));
    kv.into_iter().map(|(k, v)| (format!("{PREFIX}{k}"), v)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::columns::DEFAULT_COLUMNS;

    #[test]
    fn keys_in_order_and_values_from_their_sources() {
        let p = Platform::default();
        let grid = Grid::parse("x=-0.1:0.1:3,yaw=5", &p.home).unwrap();
        let shard = Shard::new(2, 3).unwrap();
        let ids = shard.range(grid.pose_count());
        let kv = metadata(
            "t",
            "1.2.3 (abc1234)",
            &p,
            FrameChoice::Base,
            &DEFAULT_COLUMNS,
            Source::Grid { grid: &grid, shard, ids: &ids },
        );
        let keys: Vec<&str> = kv.iter().map(|(k, _)| k.strip_prefix(PREFIX).unwrap()).collect();
        assert_eq!(
            keys,
            ["version", "tool", "platform", "grid", "grid_spec", "grid_poses", "frame", "shard", "pose_ids", "columns"]
        );
        let get = |k: &str| kv.iter().find(|(key, _)| key == &format!("{PREFIX}{k}")).unwrap().1.clone();
        assert_eq!(get("version"), "1.2.3 (abc1234)");
        assert_eq!(get("tool"), "t 1.2.3 (abc1234)");
        assert_eq!(get("grid_poses"), "3");
        assert_eq!(get("grid_spec"), "x=-0.1:0.1:3,yaw=5");
        assert_eq!(get("shard"), "2/3");
        assert_eq!(get("pose_ids"), "1..2");
        assert_eq!(get("frame"), "base");
        assert_eq!(Platform::from_json_str(&get("platform")).unwrap(), p);
        assert!(get("columns").starts_with("pose_id,x_m,") && get("columns").ends_with(",xi_req_s"));
        let table = metadata("t", crate::VERSION, &p, FrameChoice::Com, &DEFAULT_COLUMNS, Source::Table);
        let keys: Vec<&str> = table.iter().map(|(k, _)| k.strip_prefix(PREFIX).unwrap()).collect();
        assert_eq!(keys, ["version", "tool", "platform", "frame", "columns"]);
    }
}
