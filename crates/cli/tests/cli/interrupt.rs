//! A sweep stopped from outside: signals (as Ctrl-C, `scancel`, `timeout` and a closed
//! terminal send them), SIGKILL, a reader of stdout that goes away; and a destination
//! that appears only complete.
#![cfg(unix)]

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::common::files;

/// 10^7 poses: minutes of work on the test profile, so a signal always arrives mid-sweep.
const BIG: &str = "x=-0.1:0.1:1000,y=-0.1:0.1:1000,yaw=-5:5:10";

fn spawn(args: &[&str], out: &Path) -> Child {
    Command::new(assert_cmd::cargo::cargo_bin!("stewart-sweep"))
        .args(args)
        .arg("--out")
        .arg(out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn kill(child: &Child, signal: &str) {
    let status = Command::new("kill").args([&format!("-{signal}"), &child.id().to_string()]).status().unwrap();
    assert!(status.success(), "kill -{signal}");
}

/// Wait until the sweep is under way (it has read its platform and opened its output).
fn settle() {
    std::thread::sleep(Duration::from_millis(1200));
}

#[test]
fn term_hup_and_int_stop_the_sweep_and_leave_nothing() {
    for (signal, name, code) in [("TERM", "SIGTERM", 143), ("HUP", "SIGHUP", 129), ("INT", "SIGINT", 130)] {
        let dir = tempfile::tempdir().unwrap();
        let child = spawn(&["--grid", BIG, "-q"], &dir.path().join("big.parquet"));
        settle();
        #[cfg(target_os = "linux")]
        assert!(files(dir.path()).is_empty(), "{name}: visible while running: {:?}", files(dir.path()));
        kill(&child, signal);
        let output = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(code), "{name}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{name}: not one line: {stderr}");
        assert!(stderr.starts_with(&format!("Error: interrupted by {name}; no output was written")), "{stderr}");
        assert!(files(dir.path()).is_empty(), "{name} left {:?}", files(dir.path()));
    }
}

#[cfg(target_os = "linux")]
#[test]
fn sigkill_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let child = spawn(&["--grid", BIG, "-q"], &dir.path().join("big.parquet"));
    settle();
    kill(&child, "KILL");
    let output = child.wait_with_output().unwrap();
    assert_eq!(output.status.code(), None, "killed by a signal");
    assert!(files(dir.path()).is_empty(), "left {:?}", files(dir.path()));
}

#[test]
fn the_destination_appears_only_complete() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("map.parquet");
    // 1.2·10^6 poses: long enough to be seen running many times
    let mut child = spawn(&["--grid", "x=-0.1:0.1:200,y=-0.1:0.1:200,yaw=-5:5:30", "-q"], &dest);
    let (mut running_polls, started) = (0, Instant::now());
    loop {
        let exited = child.try_wait().unwrap().is_some();
        if dest.exists() {
            // it is whole the moment it is there
            let r = SerializedFileReader::new(std::fs::File::open(&dest).unwrap()).expect("a complete Parquet file");
            assert_eq!(r.metadata().file_metadata().num_rows(), 1_200_000);
            break;
        }
        assert!(!exited, "the sweep ended without its file");
        #[cfg(target_os = "linux")]
        assert!(files(dir.path()).is_empty(), "visible while running: {:?}", files(dir.path()));
        running_polls += 1;
        assert!(started.elapsed() < Duration::from_secs(600), "the sweep takes too long");
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(running_polls >= 3, "the sweep was seen running only {running_polls} times");
    assert!(child.wait().unwrap().success());
    assert_eq!(files(dir.path()), ["map.parquet"]);
}

#[test]
fn a_reader_of_stdout_that_goes_away_is_not_an_error() {
    let mut child = Command::new(assert_cmd::cargo::cargo_bin!("stewart-sweep"))
        .args(["--grid", "x=-0.1:0.1:300,y=-0.1:0.1:300", "--out", "-"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // read the header and one row, then close the pipe (what `| head -2` does)
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    assert!(lines.next().unwrap().unwrap().starts_with("pose_id,x_m,"));
    assert!(lines.next().unwrap().unwrap().starts_with("0,"));
    drop(lines);
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("Error"), "{stderr}");
}
