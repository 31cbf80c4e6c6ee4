//! Truncated and bit-flipped map files through `summary` (the report and `--json`) and
//! `plot` (in-process: the commands' own functions). A damaged file is either refused with
//! an error naming it, and no picture written, or read exactly as the undamaged file is:
//! never other numbers. The undamaged file reads as the sweep wrote it.

use std::path::{Path, PathBuf};

use parquet::file::metadata::{FileMetaData, KeyValue, ParquetMetaData, ParquetMetaDataReader, ParquetMetaDataWriter};
use proptest::prelude::*;
use proptest::sample::Index;
use stewart_vib::{DEFAULT_COLUMNS, Shard};

use super::footer::Map;
use super::harness::{check, ensure};
use crate::cli::{PlotArgs, Size, SummaryArgs};
use crate::commands::{plot, summary};
use crate::maps::quoted;

/// Cases in the test command.
const CASES: u32 = 1500;

/// 6 × 5 poses at a height where some corners are out of the stroke, in row groups of 4.
const GRID: &str = "x=-0.15:0.15:6,y=-0.15:0.15:5,z=0.58";

/// What `summary` and `plot` make of the file at `path`: the report, the JSON, the picture.
fn read(path: &Path, picture: &Path) -> [Result<Vec<u8>, String>; 3] {
    let text = |json| {
        summary::text(&SummaryArgs { maps: vec![path.to_owned()], json })
            .map(String::into_bytes)
            .map_err(|e| format!("{e:#}"))
    };
    let _ = std::fs::remove_file(picture);
    let args = PlotArgs {
        maps: vec![path.to_owned()],
        x: 0,
        y: 1,
        value: stewart_vib::Column::MARGIN,
        wheres: None,
        reduce: None,
        size: Size(200, 200),
        out: picture.to_owned(),
        quiet: true,
    };
    let drawn = plot::run(&args).map_err(|e| format!("{e:#}")).map(|()| std::fs::read(picture).unwrap());
    if drawn.is_err() && picture.exists() {
        return [text(false), text(true), Err("a picture written for a refused map".into())];
    }
    [text(false), text(true), drawn]
}

/// How a file is damaged.
#[derive(Clone, Debug)]
enum Damage {
    /// Cut to its first `len` bytes.
    Truncate(Index),
    /// Bits flipped: (byte, bit).
    Flip(Vec<(Index, u8)>),
    /// A run of bytes overwritten with zeros (a block of a disk lost).
    Zeros(Index, usize),
}

fn damaged(good: &[u8], d: &Damage) -> Vec<u8> {
    let mut b = good.to_vec();
    match d {
        Damage::Truncate(at) => b.truncate(at.index(good.len())),
        Damage::Flip(bits) => {
            for (at, bit) in bits {
                b[at.index(good.len())] ^= 1 << (bit % 8);
            }
        }
        Damage::Zeros(at, len) => {
            let i = at.index(good.len());
            b[i..(i + len).min(good.len())].fill(0);
        }
    }
    b
}

#[test]
fn fuzz_damaged_maps_through_summary_and_plot() {
    let map = Map::new(GRID, Shard::whole(), &DEFAULT_COLUMNS);
    let good = map.bytes(map.keys.clone());
    let dir = tempfile::tempdir().unwrap();
    let (path, picture): (PathBuf, PathBuf) = (dir.path().join("map.parquet"), dir.path().join("map.svg"));
    std::fs::write(&path, &good).unwrap();
    let want = read(&path, &picture);
    for w in &want {
        assert!(w.is_ok(), "the undamaged map: {w:?}");
    }
    let damage = prop_oneof![
        1 => any::<Index>().prop_map(Damage::Truncate),
        4 => proptest::collection::vec((any::<Index>(), 0u8..8), 1..=3).prop_map(Damage::Flip),
        1 => (any::<Index>(), 1usize..64).prop_map(|(at, n)| Damage::Zeros(at, n)),
    ];
    check("damaged maps (summary, plot)", CASES, damage, |d| {
        let bytes = damaged(&good, &d);
        if bytes == good {
            return Ok(());
        }
        std::fs::write(&path, &bytes).unwrap();
        let got = read(&path, &picture);
        for (what, (g, w)) in ["summary", "summary --json", "plot"].iter().zip(got.iter().zip(&want)) {
            match g {
                // read: exactly as the undamaged file
                Ok(g) => ensure!(
                    g == w.as_ref().unwrap(),
                    "{d:?}: {what} read the damaged map as other data:\n{}",
                    String::from_utf8_lossy(g)
                ),
                Err(e) => ensure!(e.contains(&quoted(&path)), "{d:?}: {what}: the error names no file: {e}"),
            }
        }
        Ok(())
    });
}

/// `good` with its footer's metadata replaced by what `edit` makes of it.
fn with_footer(good: &[u8], edit: impl FnOnce(ParquetMetaData) -> ParquetMetaData) -> Vec<u8> {
    let md = ParquetMetaDataReader::new().parse_and_finish(&bytes::Bytes::from(good.to_vec())).unwrap();
    let n = good.len();
    let footer = u32::from_le_bytes(good[n - 8..n - 4].try_into().unwrap()) as usize;
    let mut out = good[..n - 8 - footer].to_vec();
    ParquetMetaDataWriter::new(&mut out, &edit(md)).finish().unwrap();
    out
}

/// Found by the test above: a row group's row count damaged in the footer (a negative one,
/// read as a huge unsigned count) made the Parquet reader's sum of the counts overflow (a
/// panic in a build with overflow checks, the test command's), where it is now an error
/// naming the file and the row group.
#[test]
fn a_damaged_row_count_in_the_footer_is_an_error() {
    let map = Map::new(GRID, Shard::whole(), &DEFAULT_COLUMNS);
    let good = map.bytes(map.keys.clone());
    let dir = tempfile::tempdir().unwrap();
    let (path, picture) = (dir.path().join("map.parquet"), dir.path().join("map.svg"));
    for (group, rows, want) in [
        (0, 1 << 40, "column pose_id, row group 0: 4 values in the footer, but the row group has 1099511627776 rows"),
        (1, -1, "row group 1 has -1 rows in its footer"),
        (7, 3, "column pose_id, row group 7: 2 values in the footer, but the row group has 3 rows"),
    ] {
        let bytes = with_footer(&good, |md| {
            let mut groups = md.row_groups().to_vec();
            groups[group] = groups[group].clone().into_builder().set_num_rows(rows).build().unwrap();
            md.into_builder().set_row_groups(groups).build()
        });
        std::fs::write(&path, bytes).unwrap();
        for r in read(&path, &picture) {
            let e = r.unwrap_err();
            assert!(e.starts_with(&format!("{}: damaged: ", quoted(&path))) && e.contains(want), "{e}");
        }
    }
}

/// Found by the test above: a bit flipped in a footer key's value (a digit of the platform's
/// damping) was read as another map. The keys are both in the footer and on the embedded
/// Arrow schema: two copies that differ are damage, named with the key.
#[test]
fn a_footer_key_unlike_its_copy_on_the_arrow_schema_is_damage() {
    let map = Map::new(GRID, Shard::whole(), &DEFAULT_COLUMNS);
    let good = map.bytes(map.keys.clone());
    let dir = tempfile::tempdir().unwrap();
    let (path, picture) = (dir.path().join("map.parquet"), dir.path().join("map.svg"));
    let platform = map.keys.iter().find(|(k, _)| k.ends_with(".platform")).unwrap().1.clone();
    let damped = platform.replacen("80000.0", "88000.0", 1);
    assert_ne!(damped, platform);
    for (key, value, want) in [
        (
            "stewart_vib.platform",
            Some(damped.as_str()),
            "its footer key stewart_vib.platform is 88000.0 at legs.damping[0], but 80000.0 on its Arrow schema",
        ),
        (
            "stewart_vib.frame",
            Some("base"),
            "its footer key stewart_vib.frame is \"base\", but \"com\" on its Arrow schema",
        ),
        (
            "stewart_vib.grid_spec",
            None,
            "its footer key stewart_vib.grid_spec is on its Arrow schema, not in its footer",
        ),
    ] {
        let bytes = with_footer(&good, |md| {
            let f = md.file_metadata();
            let mut kv: Vec<KeyValue> = f.key_value_metadata().unwrap().clone();
            kv.retain(|e| e.key != key || value.is_some());
            kv.iter_mut().filter(|e| e.key == key).for_each(|e| e.value = value.map(String::from));
            let file = FileMetaData::new(
                f.version(),
                f.num_rows(),
                f.created_by().map(String::from),
                Some(kv),
                f.schema_descr_ptr(),
                f.column_orders().cloned(),
            );
            ParquetMetaData::new(file, md.row_groups().to_vec())
        });
        std::fs::write(&path, bytes).unwrap();
        for r in read(&path, &picture) {
            let e = r.unwrap_err();
            assert!(e.starts_with(&format!("{}: damaged: ", quoted(&path))) && e.contains(want), "{e}");
        }
    }
    // the undamaged file reads
    std::fs::write(&path, &good).unwrap();
    assert!(read(&path, &picture).iter().all(Result::is_ok));
}
