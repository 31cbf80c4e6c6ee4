//! The maps of a real Slurm job array, against the same sweep unsharded: run by
//! `scripts/slurm-test.sh`, which starts Slurm, runs `examples/slurm/map.sbatch` and says
//! where the files are.

use std::path::PathBuf;

use crate::common::read_parquet;

/// `STEWART_SLURM_MAPS` holds `shard-1.parquet … shard-N.parquet` from an array of N tasks
/// (task K wrote shard K/N); `STEWART_SLURM_WHOLE` is the same sweep unsharded. The shards'
/// rows, in shard order, are the whole sweep's, cell for cell and bit for bit, and their
/// footers are its footer but for the shard and pose-id keys.
#[test]
#[ignore = "needs the maps of a real Slurm job array: scripts/slurm-test.sh runs it"]
fn shards_are_the_whole_sweep() {
    let var = |v: &str| PathBuf::from(std::env::var(v).unwrap_or_else(|_| panic!("{v} is not set")));
    let (maps, whole) = (var("STEWART_SLURM_MAPS"), read_parquet(&var("STEWART_SLURM_WHOLE")));
    let mut files: Vec<(u64, PathBuf)> = std::fs::read_dir(&maps)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "parquet"))
        .map(|p| {
            let k = p.file_stem().unwrap().to_str().unwrap().strip_prefix("shard-").unwrap().parse().unwrap();
            (k, p)
        })
        .collect();
    files.sort();
    let n = files.len() as u64;
    assert!(n >= 2, "{n} shards in {}", maps.display());
    let mut rows = Vec::new();
    for (k, path) in &files {
        let shard = read_parquet(path);
        assert_eq!(shard.kv["stewart_vib.shard"], format!("{k}/{n}"), "{}: task {k} of {n}", path.display());
        for (key, value) in &whole.kv {
            if !matches!(key.as_str(), "stewart_vib.shard" | "stewart_vib.pose_ids" | "ARROW:schema") {
                assert_eq!(&shard.kv[key], value, "{}: {key}", path.display());
            }
        }
        assert_eq!(shard.table.names, whole.table.names);
        assert!(!shard.table.rows.is_empty(), "{}", path.display());
        rows.extend(shard.table.rows);
    }
    assert_eq!(files.iter().map(|f| f.0).collect::<Vec<_>>(), (1..=n).collect::<Vec<_>>());
    assert_eq!(rows.len().to_string(), whole.kv["stewart_vib.grid_poses"]);
    assert_eq!(rows.len(), whole.table.rows.len());
    for (i, (a, b)) in rows.iter().zip(&whole.table.rows).enumerate() {
        for (j, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(x.same(*y), "row {i} {}: shards {x:?}, whole {y:?}", whole.table.names[j]);
        }
    }
}
