//! Generated `stewart_vib.*` footer keys: a map written with one or two of its keys deleted
//! or changed (any text, the value edited by a character, or another valid value) is read
//! by [`MapFile::open`] either as what the keys now say, or refused with an error naming the
//! file and one of the keys changed.

use proptest::prelude::*;
use proptest::sample::Index;
use stewart_vib::{
    Column, DEFAULT_COLUMNS, FrameChoice, Grid, METADATA_PREFIX, Platform, Row, Shard, Source, metadata,
};

use super::harness::{check, ensure};
use crate::format;
use crate::maps::{MapFile, quoted};

/// Cases in the test command.
const CASES: u32 = 1000;

/// 5 × 4 poses; the files are shard 1/2 (pose ids 0..10), in row groups of 4 rows.
const GRID: &str = "x=-0.1:0.1:5,y=-0.1:0.1:4";

/// The keys `open` reads (the others, `version`, `tool` and `grid_spec`, it does not).
const READ: [&str; 7] = ["platform", "grid", "grid_poses", "frame", "shard", "pose_ids", "columns"];

/// A map's rows and footer, to be written with other keys.
pub(crate) struct Map {
    pub(crate) platform: Platform,
    pub(crate) columns: Vec<Column>,
    pub(crate) rows: Vec<Row>,
    pub(crate) keys: Vec<(String, String)>,
}

impl Map {
    /// Shard `shard` of `spec` of the default platform, `columns`.
    pub(crate) fn new(spec: &str, shard: Shard, columns: &[Column]) -> Map {
        let platform = Platform::default();
        let grid = Grid::parse(spec, platform.home()).unwrap();
        let ids = shard.range(grid.pose_count());
        let keys = metadata(
            "test",
            crate::VERSION,
            &platform,
            FrameChoice::Com,
            columns,
            Source::Grid { grid: &grid, shard, ids: &ids },
        );
        let rows = crate::maps::tests::rows(&platform, &grid, shard, columns);
        Map { platform, columns: columns.to_vec(), rows, keys }
    }

    /// The file's bytes with `keys` in its footer (and on its Arrow schema).
    pub(crate) fn bytes(&self, keys: Vec<(String, String)>) -> Vec<u8> {
        format::tests::encode_all(|out| format::parquet::open_grouped(out, &self.columns, keys, 4), &self.rows)
    }
}

/// One change to a key: deleted, or a new value.
#[derive(Clone, Debug)]
enum Change {
    Delete,
    Set(String),
}

/// Another valid value of `key` (the map's own written otherwise, or another shard, frame …).
fn alternatives(key: &str, map: &Map) -> Vec<String> {
    let own = map.keys.iter().find(|(k, _)| k.strip_prefix(METADATA_PREFIX) == Some(key)).unwrap().1.clone();
    let names: Vec<&str> = map.columns.iter().map(|c| c.name()).collect();
    let mut v = vec![own];
    match key {
        "platform" => {
            let mut f = map.platform.to_file();
            f.legs.damping = Some(stewart_vib::PerLeg::One(9.0e4));
            v.push(Platform::from_file(f).unwrap().to_json());
            v.push("{}".into());
            v.push(format!("{{\"name\":\"x\",{}", &v[0][1..]));
        }
        "grid" => v.extend(
            [
                " x = -0.1:0.1:5 , y=-0.1:0.1:4",
                "x=-0.1:0.1:4,y=-0.1:0.1:5",
                "x=-0.1:0.1:5",
                "y=-0.1:0.1:4,x=-0.1:0.1:5",
            ]
            .map(String::from),
        ),
        "grid_poses" => v.extend(["10", "020", "+20", " 20", "18446744073709551616"].map(String::from)),
        "frame" => v.extend(["base", "platform", "com", "custom"].map(String::from)),
        "shard" => v.extend(["2/2", "1/1", "1/2", "2/4", "0/2", " 1/2"].map(String::from)),
        "pose_ids" => v.extend(["10..20", "0..20", "0..10", "0..9", "10..0", "0.. 10", "0..10..20"].map(String::from)),
        "columns" => {
            v.push(names[..names.len() - 1].join(","));
            v.push(names.iter().rev().copied().collect::<Vec<_>>().join(","));
            v.push(format!("{},l1_m", names.join(",")));
            v.push(format!("{},", names.join(",")));
        }
        _ => v.extend(["", "0.0.0"].map(String::from)),
    }
    v
}

/// `s` with one character deleted, inserted or replaced at `at`.
fn edit_char(s: &str, at: Index, how: u8, c: char) -> String {
    let mut chars: Vec<char> = s.chars().collect();
    let i = at.index(chars.len() + 1);
    match how % 3 {
        0 if i < chars.len() => {
            chars.remove(i);
        }
        1 if i < chars.len() => chars[i] = c,
        _ => chars.insert(i, c),
    }
    chars.into_iter().collect()
}

fn value(v: &str, key: &str, open: &MapFile) -> Result<(), TestCaseError> {
    let home = open.platform().home();
    match key {
        "platform" => ensure!(Platform::from_json_str(v).ok().as_ref() == Some(open.platform()), "{v}"),
        "grid" => ensure!(Grid::parse(v, home).ok().map(|g| *g.axes()) == Some(*open.grid().axes()), "{v}"),
        "grid_poses" => ensure!(v.parse::<u64>().ok() == Some(open.grid().pose_count()), "{v}"),
        "frame" => ensure!(v.parse::<FrameChoice>().ok() == Some(open.frame()), "{v}"),
        "shard" => ensure!(v.parse::<Shard>().ok() == Some(open.shard()), "{v}"),
        "pose_ids" => {
            // LO..HI as whole numbers (`00..10` is 0..10)
            let (lo, hi) = v.split_once("..").unwrap();
            let r = lo.parse::<u64>().unwrap()..hi.parse::<u64>().unwrap();
            ensure!(open.pose_ids() == r, "{v}");
        }
        "columns" => {
            let names: Vec<&str> = open.columns().iter().map(|c| c.name()).collect();
            ensure!(names.join(",") == v, "{v}");
        }
        _ => {}
    }
    ensure!(open.key(key) == Some(v), "{key}: {:?}", open.key(key));
    Ok(())
}

#[test]
fn fuzz_footer_keys() {
    let map = Map::new(GRID, Shard::new(1, 2).unwrap(), &DEFAULT_COLUMNS);
    let keys: Vec<String> = map.keys.iter().map(|(k, _)| k.strip_prefix(METADATA_PREFIX).unwrap().to_owned()).collect();
    let alt: Vec<Vec<String>> = keys.iter().map(|k| alternatives(k, &map)).collect();
    let text = prop_oneof!["[0-9a-z.,:=/{}\\- ]{0,12}", any::<String>()];
    let change = (0usize..keys.len(), 0u8..4, text, any::<Index>(), any::<Index>(), any::<u8>(), any::<char>());
    let changes = proptest::collection::vec(change, 1..=2);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("map.parquet");
    check("footer keys", CASES, changes, |picks| {
        let mut kv = map.keys.clone();
        let mut changed: Vec<(String, Change)> = Vec::new();
        for (k, how, text, pick, at, op, c) in picks {
            let key = &keys[k];
            let own = &kv.iter().find(|(n, _)| n.strip_prefix(METADATA_PREFIX) == Some(key.as_str()));
            let Some((_, own)) = own else { continue }; // deleted already
            let change = match how {
                0 => Change::Delete,
                1 => Change::Set(text),
                2 => Change::Set(edit_char(own, at, op, c)),
                _ => Change::Set(alt[k][pick.index(alt[k].len())].clone()),
            };
            let full = format!("{METADATA_PREFIX}{key}");
            match &change {
                Change::Delete => kv.retain(|(n, _)| *n != full),
                Change::Set(v) => kv.iter_mut().filter(|(n, _)| *n == full).for_each(|(_, x)| x.clone_from(v)),
            }
            changed.retain(|(n, _)| n != key);
            changed.push((key.clone(), change));
        }
        std::fs::write(&path, map.bytes(kv)).unwrap();
        match MapFile::open(&path) {
            Ok(f) => {
                for (key, change) in &changed {
                    match change {
                        Change::Delete => ensure!(!READ.contains(&key.as_str()), "{changed:?}: opened without {key}"),
                        Change::Set(v) => {
                            value(v, key, &f).map_err(|e| TestCaseError::fail(format!("{changed:?}: {e}")))?;
                        }
                    }
                }
                // the rows read as the keys now say, or an error naming the file
                for b in f.batches(f.columns()).unwrap() {
                    if let Err(e) = b {
                        let e = format!("{e:#}");
                        ensure!(e.starts_with(&quoted(&path)), "{changed:?}: {e}");
                    }
                }
            }
            Err(e) => {
                let e = format!("{e:#}");
                ensure!(e.starts_with(&quoted(&path)), "{changed:?}: {e}");
                let named = changed.iter().any(|(k, _)| READ.contains(&k.as_str()) && names_key(&e, k));
                ensure!(named, "{changed:?}: the error names no key changed: {e}");
            }
        }
        Ok(())
    });
}

/// Whether the message `e` names the footer key `key` (`stewart_vib.grid` is not named by
/// `stewart_vib.grid_poses`).
fn names_key(e: &str, key: &str) -> bool {
    let full = format!("{METADATA_PREFIX}{key}");
    e.match_indices(&full).any(|(i, _)| !e[i + full.len()..].starts_with(|c: char| c.is_alphanumeric() || c == '_'))
}
