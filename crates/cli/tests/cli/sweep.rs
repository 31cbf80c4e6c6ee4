//! Sweeps read back: Parquet with the parquet crate, CSV by hand, against each other and
//! against the core library evaluated pose by pose.

use std::path::{Path, PathBuf};

use parquet::basic::Compression;
use stewart_vib::{Column, Evaluator, FrameChoice, Grid, Platform, Value};

use crate::common::{Cell, bin, files, parse_csv, read_parquet};

/// 7 × 5 × 4 = 140 poses; z = 0.9 m is beyond the stroke (unreachable rows).
const GRID: &str = "x=-0.1:0.1:7,y=-0.1:0.1:5,z=0.55:0.9:4";

fn sweep(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let out = dir.join(name);
    bin().args(["--grid", GRID, "--columns", "all", "-q"]).args(extra).arg("--out").arg(&out).assert().success();
    out
}

fn cell(v: Value) -> Cell {
    match v {
        Value::UInt64(x) => Cell::U(x),
        Value::Float64(x) => Cell::F(x),
        Value::Boolean(x) => Cell::B(x),
    }
}

/// Equal, floats to 1e-9 (the sweep may use a faster kernel than the full analysis).
fn agree(a: Cell, b: Cell) -> bool {
    match (a, b) {
        (Cell::F(Some(x)), Cell::F(Some(y))) => x == y || (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1.0),
        (a, b) => a == b,
    }
}

#[test]
fn parquet_rows_columns_types_nulls_and_metadata() {
    let dir = tempfile::tempdir().unwrap();
    let path = sweep(dir.path(), "map.parquet", &[]);
    assert_eq!(files(dir.path()), ["map.parquet"], "no temporary file may remain");
    let pq = read_parquet(&path);
    let t = &pq.table;

    // columns: every column, in the canonical order, with its type and nullability
    let all = Column::all();
    assert_eq!(t.names, all.iter().map(|c| c.name()).collect::<Vec<_>>());
    for (f, c) in pq.schema.fields().iter().zip(&all) {
        let want = match c.column_type() {
            stewart_vib::ColumnType::UInt64 => arrow_schema::DataType::UInt64,
            stewart_vib::ColumnType::Float64 => arrow_schema::DataType::Float64,
            stewart_vib::ColumnType::Boolean => arrow_schema::DataType::Boolean,
        };
        assert_eq!(f.data_type(), &want, "{}", f.name());
        assert_eq!(f.is_nullable(), c.nullable(), "{}", f.name());
    }

    // rows in pose-id order, equal to the core library's full evaluation of the same poses
    let platform = Platform::default();
    let grid = Grid::parse(GRID, platform.home()).unwrap();
    assert_eq!(t.rows.len() as u64, grid.pose_count());
    assert_eq!(pq.meta.file_metadata().num_rows(), 140);
    let e = Evaluator::reference(platform.clone(), FrameChoice::Com);
    let (mut reachable, mut unreachable) = (0, 0);
    for (i, row) in t.rows.iter().enumerate() {
        let id = i as u64;
        assert_eq!(row[0], Cell::U(id));
        let want = e.evaluate_id(&grid, id).unwrap();
        for (c, got) in all.iter().zip(row) {
            assert!(agree(*got, cell(want.value(*c))), "pose {id} {}: {got:?} vs {:?}", c.name(), want.value(*c));
        }
        // nulls exactly on the analysis columns of unreachable poses
        let r = t.get(i, "reachable").b().unwrap();
        for name in ["singular", "f_min_hz", "zeta_min", "min_eig", "margin", "overdamped", "xi_req_s", "f6_hz", "h1_m"]
        {
            let null = match t.get(i, name) {
                Cell::F(x) => x.is_none(),
                Cell::B(x) => x.is_none(),
                Cell::U(_) => false,
            };
            assert_eq!(null, !r, "pose {id} {name}");
        }
        assert!(t.get(i, "l1_m").f().is_some() && t.get(i, "x_m").f().is_some());
        if r { reachable += 1 } else { unreachable += 1 }
    }
    assert!(reachable > 0 && unreachable > 0, "the grid must mix both: {reachable} / {unreachable}");

    // zstd everywhere, no dictionary pages on float columns
    for rg in pq.meta.row_groups() {
        for c in rg.columns() {
            assert!(matches!(c.compression(), Compression::ZSTD(_)), "{:?}", c.column_path());
            if c.column_descr().physical_type() == parquet::basic::Type::DOUBLE {
                assert!(c.dictionary_page_offset().is_none(), "dictionary on {:?}", c.column_path());
            }
        }
    }

    // footer metadata
    let kv = &pq.kv;
    assert_eq!(kv["stewart_vib.version"], crate::version::expected());
    assert_eq!(kv["stewart_vib.tool"], format!("stewart-sweep {}", crate::version::expected()));
    assert_eq!(kv["stewart_vib.frame"], "com");
    assert_eq!(kv["stewart_vib.shard"], "1/1");
    assert_eq!(kv["stewart_vib.grid"], grid.to_string());
    assert_eq!(kv["stewart_vib.grid_spec"], GRID);
    assert_eq!(kv["stewart_vib.pose_ids"], "0..140");
    assert_eq!(kv["stewart_vib.columns"], t.names.join(","));
    assert_eq!(Platform::from_json_str(&kv["stewart_vib.platform"]).unwrap(), platform);
}

#[test]
fn csv_gives_the_same_numbers_as_parquet() {
    let dir = tempfile::tempdir().unwrap();
    let pq = read_parquet(&sweep(dir.path(), "map.parquet", &[]));
    let csv_text = std::fs::read_to_string(sweep(dir.path(), "map.csv", &[])).unwrap();
    let csv = parse_csv(&csv_text, &pq.table);
    assert_eq!(csv.rows.len(), pq.table.rows.len());
    for (i, (a, b)) in csv.rows.iter().zip(&pq.table.rows).enumerate() {
        for (j, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(x.same(*y), "row {i} {}: csv {x:?} parquet {y:?}", csv.names[j]);
        }
    }
    // `-` is the same CSV on stdout
    let a = bin().args(["--grid", GRID, "--columns", "all", "-q", "--out", "-"]).assert().success();
    assert_eq!(String::from_utf8(a.get_output().stdout.clone()).unwrap(), csv_text);
}

#[test]
fn threads_do_not_change_a_byte() {
    // 40 000 poses: more than one window of the sweep
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let grid = "x=-0.12:0.12:200,y=-0.12:0.12:200";
    for ext in ["parquet", "csv"] {
        let run = |threads: &str| {
            let out = d.join(format!("t{threads}.{ext}"));
            bin().args(["--grid", grid, "-q", "--threads", threads]).arg("--out").arg(&out).assert().success();
            std::fs::read(out).unwrap()
        };
        let (one, two) = (run("1"), run("2"));
        assert!(!one.is_empty());
        assert!(one == two, "{ext}: --threads 1 and --threads 2 differ");
    }
}

#[test]
fn shards_concatenate_to_the_whole_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let whole = std::fs::read_to_string(sweep(d, "whole.csv", &[])).unwrap();
    let mut lines = whole.lines();
    let header = lines.next().unwrap();
    let body: Vec<&str> = lines.collect();
    let mut joined: Vec<String> = Vec::new();
    for k in 1..=3 {
        let text = std::fs::read_to_string(sweep(d, &format!("s{k}.csv"), &["--shard", &format!("{k}/3")])).unwrap();
        let mut l = text.lines();
        assert_eq!(l.next().unwrap(), header);
        let rows: Vec<String> = l.map(str::to_owned).collect();
        assert!(!rows.is_empty());
        joined.extend(rows);
        // the Parquet shard says which block it holds
        let pq = read_parquet(&sweep(d, &format!("s{k}.parquet"), &["--shard", &format!("{k}/3")]));
        assert_eq!(pq.kv["stewart_vib.shard"], format!("{k}/3"));
        let lo = (k - 1) * 140 / 3;
        assert_eq!(pq.table.rows[0][0], Cell::U(lo));
    }
    assert_eq!(joined, body);
}

/// `--shard auto` in the tasks of `sbatch --array=1-5:2` (ids 1, 3, 5) writes what
/// `--shard 1/3`, `2/3` and `3/3` write.
#[test]
fn shard_auto_takes_the_array_tasks_shard() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (k, id) in [(1, "1"), (2, "3"), (3, "5")] {
        let fixed = std::fs::read(sweep(d, &format!("s{k}.csv"), &["--shard", &format!("{k}/3")])).unwrap();
        let out = d.join(format!("auto{k}.csv"));
        bin()
            .envs([
                ("SLURM_ARRAY_TASK_ID", id),
                ("SLURM_ARRAY_TASK_MIN", "1"),
                ("SLURM_ARRAY_TASK_MAX", "5"),
                ("SLURM_ARRAY_TASK_STEP", "2"),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
            ])
            .args(["--grid", GRID, "--columns", "all", "-q", "--shard", "auto", "--out"])
            .arg(&out)
            .assert()
            .success();
        assert_eq!(std::fs::read(&out).unwrap(), fixed, "task {id}");
    }
}

#[test]
fn summary_on_stderr_unless_quiet() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.csv");
    let a = bin().args(["--grid", GRID, "--out"]).arg(&out).assert().success();
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    for want in ["140 poses", "reachable", "over-damped", "smallest margin", "xi = delta/k >=", "N s/m", "poses/s"] {
        assert!(err.contains(want), "{want:?} not in {err}");
    }
    let a = bin().args(["--grid", GRID, "-q", "--out"]).arg(&out).assert().success();
    assert!(a.get_output().stderr.is_empty());
}

#[test]
fn default_grid_and_other_frames() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.parquet");
    bin().args(["-q", "--frame", "base", "--out"]).arg(&out).assert().success();
    let pq = read_parquet(&out);
    assert_eq!(pq.table.rows.len(), 41 * 41);
    assert_eq!(pq.kv["stewart_vib.frame"], "base");
    // margin is frame-invariant, min_eig is not (but its sign is)
    let com = dir.path().join("c.parquet");
    bin().args(["-q", "--out"]).arg(&com).assert().success();
    let pc = read_parquet(&com);
    for (a, b) in pq.table.rows.iter().zip(&pc.table.rows) {
        let (i, j) = (pq.table.col("margin"), pq.table.col("min_eig"));
        match (a[i].f(), b[i].f()) {
            (Some(x), Some(y)) => assert!((x - y).abs() < 1e-9, "margin {x} vs {y}"),
            (x, y) => assert_eq!(x, y),
        }
        if let (Some(x), Some(y)) = (a[j].f(), b[j].f()) {
            assert_eq!(x > 0.0, y > 0.0);
        }
    }
}

/// Whether a column chunk's codec is the one asked for.
type IsCodec = fn(Compression) -> bool;

/// `--compression`: every column chunk carries the codec asked for (LZ4 as Parquet's
/// LZ4_RAW), and the map is the zstd one cell for cell (floats bit for bit, nulls in the
/// same places), with the same schema and footer metadata.
#[test]
fn compression_codecs_in_every_column_chunk() {
    let dir = tempfile::tempdir().unwrap();
    let zstd = read_parquet(&sweep(dir.path(), "zstd.parquet", &[]));
    let codecs: [(&str, IsCodec); 4] = [
        ("zstd", |c| matches!(c, Compression::ZSTD(_))),
        ("lz4", |c| c == Compression::LZ4_RAW),
        ("snappy", |c| c == Compression::SNAPPY),
        ("none", |c| c == Compression::UNCOMPRESSED),
    ];
    for (name, is_it) in codecs {
        let pq = read_parquet(&sweep(dir.path(), &format!("{name}.parquet"), &["--compression", name]));
        for rg in pq.meta.row_groups() {
            for c in rg.columns() {
                assert!(is_it(c.compression()), "--compression {name}: {:?} is {:?}", c.column_path(), c.compression());
            }
        }
        assert_eq!(pq.schema, zstd.schema, "--compression {name}");
        assert_eq!(pq.kv, zstd.kv, "--compression {name}");
        assert_eq!(pq.table.names, zstd.table.names);
        assert_eq!(pq.table.rows.len(), zstd.table.rows.len());
        for (i, (a, b)) in pq.table.rows.iter().zip(&zstd.table.rows).enumerate() {
            for (j, (x, y)) in a.iter().zip(b).enumerate() {
                assert!(x.same(*y), "--compression {name}: row {i} {}: {x:?} vs zstd {y:?}", pq.table.names[j]);
            }
        }
    }
    assert_eq!(files(dir.path()), ["lz4.parquet", "none.parquet", "snappy.parquet", "zstd.parquet"]);
}

/// `--compression` is Parquet's: with a CSV output it is refused, naming the flag, the
/// value and the output, and nothing is written.
#[test]
fn compression_is_refused_for_csv() {
    let dir = tempfile::tempdir().unwrap();
    for out in ["map.csv", "-"] {
        let a = bin()
            .args(["--grid", GRID, "-q", "--compression", "lz4", "--out", out])
            .current_dir(dir.path())
            .assert()
            .code(2);
        let stderr = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
        assert!(
            stderr.contains("--compression lz4") && stderr.contains("Parquet only") && stderr.contains(out),
            "{stderr}"
        );
        assert!(a.get_output().stdout.is_empty());
    }
    assert!(files(dir.path()).is_empty());
}
