//! A build of stewart-vib with pulp's `x86-v4` (AVX-512) enabled compiles — the sweep
//! kernel caps its instruction set at AVX2, so the 8-lane instance is never instantiated —
//! and gives the default build's bits: the rows of a small sweep evaluated here equal,
//! bit for bit, the CSV that the default build of `stewart-sweep` writes (its path in
//! `STEWART_SWEEP_BIN`, set by `scripts/test.sh`; CSV floats are shortest round-trip), for
//! the default platform, for real struts on the fast kernel, and on its general path.

use std::process::Command;

use stewart_vib::{Column, DEFAULT_COLUMNS, Evaluator, FrameChoice, Grid, Group, Joints, Platform, Value};

/// Whether pulp, as built here, dispatches to AVX-512 on this machine.
fn pulp_picks_avx512() -> bool {
    format!("{:?}", pulp::Arch::new()).starts_with("V4")
}

#[test]
fn x86_v4_build_gives_the_default_builds_bits() {
    // the feature is really on in this build: pulp's own dispatch picks AVX-512 where the
    // CPU has it (otherwise this test would prove nothing about the 8-lane instance)
    #[cfg(target_arch = "x86_64")]
    {
        let avx512 = std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512bw")
            && std::arch::is_x86_feature_detected!("avx512dq")
            && std::arch::is_x86_feature_detected!("avx512vl");
        assert_eq!(pulp_picks_avx512(), avx512, "pulp::Arch::new() = {:?}", pulp::Arch::new());
        if !avx512 {
            eprintln!(
                "this CPU has no AVX-512: pulp's dispatch falls back to AVX2 here; the test still checks \
                 that the x86-v4 build compiles and gives the default build's bits"
            );
        }
    }
    same_bits_as_the_default_build(&Platform::default(), None);
}

/// The struts the fast kernel serves: `examples/hydraulic-struts.toml`'s massive legs and
/// cylinder `k(L)`, with `legs.xi` and free joints (proportional damping).
#[test]
fn x86_v4_build_gives_the_default_builds_bits_on_real_struts() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/hydraulic-struts.toml");
    let h = Platform::from_path(path).unwrap().with_joints(Joints::default()).unwrap();
    let p = h.clone().with_legs(h.legs().with_xi(0.004).unwrap()).unwrap();
    assert!(p.legs().mass().is_some() && p.legs().actuator().is_some());
    let file = std::env::temp_dir().join(format!("stewart-vib-x86-v4-struts-{}.json", std::process::id()));
    std::fs::write(&file, p.to_json()).unwrap();
    same_bits_as_the_default_build(&p, Some(&file));
    std::fs::remove_file(&file).unwrap();
}

/// The general path (non-proportional damping: the 12 damped eigenvalues by the lanes' QR
/// iteration): `examples/hydraulic-struts.toml` as it is, with joint friction and a
/// constant `δ` on `k(L)`.
#[test]
fn x86_v4_build_gives_the_default_builds_bits_on_the_general_path() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/hydraulic-struts.toml");
    let p = Platform::from_path(path).unwrap();
    assert!(p.proportional_xi().is_none() && !p.joints().is_free());
    same_bits_as_the_default_build(&p, Some(std::path::Path::new(path)));
}

/// The default build's CSV of a small sweep of `platform` (written to `file`; `None`: the
/// embedded default) against the rows evaluated here, bit for bit.
fn same_bits_as_the_default_build(platform: &Platform, file: Option<&std::path::Path>) {
    let bin = std::env::var("STEWART_SWEEP_BIN")
        .expect("STEWART_SWEEP_BIN: the default build's stewart-sweep (scripts/test.sh sets it)");
    let spec = "x=-0.25:0.25:23,y=-0.1:0.1:5,yaw=-12:12:7";
    let columns: Vec<Column> = DEFAULT_COLUMNS.iter().copied().chain(Column::group(Group::Legs)).collect();
    let mut cmd = Command::new(&bin);
    if let Some(file) = file {
        cmd.arg("--platform").arg(file);
    }
    let out = cmd
        .args(["--grid", spec, "--columns", "default,legs", "--format", "csv", "--out", "-", "--quiet"])
        .output()
        .unwrap_or_else(|e| panic!("{bin}: {e}"));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header, columns.iter().map(|c| c.name()).collect::<Vec<_>>());

    let grid = Grid::parse(spec, platform.home()).unwrap();
    let ev = Evaluator::new(platform.clone(), FrameChoice::Com, &columns);
    assert!(ev.is_fast());
    let mut rows = Vec::new();
    ev.evaluate_ids(&grid, grid.ids(), &mut rows).unwrap();
    let mut reachable = 0;
    for (row, line) in rows.iter().zip(lines.by_ref()) {
        reachable += usize::from(row.reachable);
        for (c, cell) in columns.iter().zip(line.split(',')) {
            let same = match row.value(*c) {
                Value::UInt64(v) => cell.parse::<u64>().ok() == Some(v),
                Value::Float64(None) | Value::Boolean(None) => cell.is_empty(),
                Value::Float64(Some(v)) => cell.parse::<f64>().is_ok_and(|x| x.to_bits() == v.to_bits()),
                Value::Boolean(Some(b)) => cell == if b { "true" } else { "false" },
            };
            assert!(same, "pose {} column {}: here {:?}, default build {cell:?}", row.pose_id, c.name(), row.value(*c));
        }
    }
    assert_eq!(lines.next(), None, "the default build wrote more rows");
    assert_eq!(rows.len() as u64, grid.pose_count());
    // the grid holds both reachable and unreachable poses
    assert!(reachable > 0 && reachable < rows.len(), "{reachable} of {} reachable", rows.len());
}
