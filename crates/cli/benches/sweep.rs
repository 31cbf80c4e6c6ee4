//! The sweep end to end: whole `stewart-sweep` processes (start, evaluation, encoding,
//! writing, rename) on 10⁵ poses of the embedded default platform, in the profile the bench
//! is built with (release: what users run). The baseline is the same Parquet sweep on one
//! thread, measured in the same run; the other rows are read as ratios against it (threads
//! speed-up, CSV against Parquet, the full analysis against the fast kernel).
//! `cargo bench -p stewart-sweep --bench sweep`.

use std::path::Path;
use std::process::Command;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};

/// 100 000 poses, all reachable.
const GRID: &str = "x=-0.1:0.1:50,y=-0.1:0.1:50,yaw=-10:10:40";
const POSES: u64 = 100_000;

fn run(dir: &Path, file: &str, extra: &[&str]) {
    let status = Command::new(env!("CARGO_BIN_EXE_stewart-sweep"))
        .args(["--grid", GRID, "--quiet", "--out"])
        .arg(dir.join(file))
        .args(extra)
        .status()
        .expect("could not start stewart-sweep");
    assert!(status.success(), "stewart-sweep {extra:?} failed");
}

fn end_to_end(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let mut group = c.benchmark_group("sweep 1e5 poses");
    group.throughput(Throughput::Elements(POSES));
    group.sample_size(10);
    for (name, file, extra) in [
        ("parquet, 1 thread (baseline)", "a.parquet", &["--threads", "1"][..]),
        ("parquet, 2 threads", "b.parquet", &["--threads", "2"][..]),
        ("csv, 2 threads", "c.csv", &["--threads", "2"][..]),
        ("parquet, 2 threads, --columns all", "d.parquet", &["--threads", "2", "--columns", "all"][..]),
    ] {
        group.bench_function(name, |b| b.iter(|| run(dir.path(), file, extra)));
    }
    group.finish();
}

criterion_group!(benches, end_to_end);
criterion_main!(benches);
