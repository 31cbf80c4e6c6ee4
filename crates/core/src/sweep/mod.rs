//! What a map is, shared by the CLI and the Python module: the pose grid and its shards,
//! the columns (one table), the evaluator that turns poses into rows, the metadata a map
//! file carries, and the mergeable summary of a sweep.

pub(crate) mod columns;
mod decimal;
pub(crate) mod evaluator;
pub(crate) mod grid;
pub(crate) mod metadata;
pub(crate) mod summary;

pub use columns::{
    COLUMNS, Column, ColumnDef, ColumnType, DEFAULT_COLUMNS, Group, ModeValues, Read, Row, RowValues, Value,
    default_columns, markdown_table, parse_columns, select_columns, with_platform_defaults,
};
pub use evaluator::{Evaluator, PIECE_POSES, WINDOW_POSES, pieces};
pub use grid::{Axis, Grid, Shard};
pub use metadata::{PREFIX as METADATA_PREFIX, Source, metadata};
pub use summary::{DampingBasis, DesignedDamping, Extreme, Summary, Verdict, fmt_pose};
