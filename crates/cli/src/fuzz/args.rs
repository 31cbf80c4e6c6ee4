//! Generated values of the typed arguments, through clap as the command line parses them:
//! a value refused is a `ValueValidation` error whose message names the flag and the value;
//! a value accepted is the one written. And `inspect --pose`, `certify --box` and
//! `sweep --grid` as their commands parse them.

use clap::Parser;
use clap::error::ErrorKind;
use proptest::prelude::*;
use proptest::sample::select;
use stewart_vib::{AXES, Column, FrameChoice, Platform, Shard, parse_columns};

use super::harness::{check, ensure};
use crate::cli::{Cli, Command, ShardArg, Size};

/// Cases of each test in the test command.
const CASES: u32 = 3000;

/// Text near each argument's syntax, or anything.
fn text() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => "[xX0-9/ .,=:+\\-eautoinfa_a-z]{0,16}",
        1 => any::<String>(),
    ]
}

/// The sweep's command line with `flag value`, or the error's kind and first line.
fn sweep(flag: &str, value: &str) -> Result<Cli, (ErrorKind, String)> {
    let arg = format!("{flag}={value}");
    Cli::try_parse_from(["stewart-sweep", "--out", "m.parquet", &arg]).map_err(|e| (e.kind(), e.to_string()))
}

/// `plot` with `flag value`.
fn plot(flag: &str, value: &str) -> Result<Cli, (ErrorKind, String)> {
    let arg = format!("{flag}={value}");
    let mut argv = vec!["stewart-sweep", "plot", "m.parquet", "-o", "m.png"];
    for (f, default) in [("--x", "x"), ("--y", "y")] {
        if f != flag {
            argv.extend([f, default]);
        }
    }
    argv.push(&arg);
    Cli::try_parse_from(argv).map_err(|e| (e.kind(), e.to_string()))
}

/// A refusal of `flag`'s value: clap's validation error, naming the flag and the value.
fn refused(flag: &str, value: &str, (kind, e): &(ErrorKind, String)) -> Result<(), TestCaseError> {
    // clap quotes the value as given (a value with an invalid UTF-8 escape never comes here)
    ensure!(*kind == ErrorKind::ValueValidation, "{flag} {value:?}: {kind:?}: {e}");
    ensure!(e.contains(flag), "{flag} {value:?}: the error names no flag: {e}");
    ensure!(e.contains(&format!("'{value}'")), "{flag} {value:?}: the error names no value: {e}");
    Ok(())
}

#[test]
fn fuzz_shard_argument() {
    let value = prop_oneof![
        (0u64..6, 0u64..6).prop_map(|(k, n)| format!("{k}/{n}")),
        select(&["auto", " auto ", "Auto", "auto/1"][..]).prop_map(String::from),
        text(),
    ];
    check("--shard", CASES, value, |v| {
        match sweep("--shard", &v) {
            Ok(cli) => {
                let want = if v.trim() == "auto" { ShardArg::SlurmArray } else { ShardArg::Fixed(v.parse().unwrap()) };
                ensure!(cli.sweep.shard == Some(want), "{v:?}: {:?}", cli.sweep.shard);
            }
            Err(e) => {
                ensure!(v.trim() != "auto" && v.parse::<Shard>().is_err(), "{v:?} refused: {e:?}");
                refused("--shard", &v, &e)?;
            }
        }
        Ok(())
    });
}

#[test]
fn fuzz_columns_argument() {
    let names: Vec<String> =
        Column::all().iter().map(|c| c.name().to_owned()).chain(["legs", "modes", "all"].map(String::from)).collect();
    let value = prop_oneof![proptest::collection::vec(select(names), 0..5).prop_map(|v| v.join(",")), text(),];
    check("--columns", CASES, value, |v| {
        match sweep("--columns", &v) {
            Ok(cli) => ensure!(Ok(cli.sweep.columns.0.clone()) == parse_columns(&v).map_err(|_| ()), "{v:?}"),
            Err(e) => {
                ensure!(parse_columns(&v).is_err(), "{v:?} refused: {e:?}");
                refused("--columns", &v, &e)?;
            }
        }
        Ok(())
    });
}

#[test]
fn fuzz_frame_argument() {
    let value = prop_oneof![select(&["base", "platform", "com", "custom", "COM"][..]).prop_map(String::from), text()];
    check("--frame", CASES, value, |v| {
        match sweep("--frame", &v) {
            Ok(cli) => ensure!(cli.sweep.model.frame == v.parse::<FrameChoice>().unwrap(), "{v:?}"),
            Err(e) => refused("--frame", &v, &e)?,
        }
        Ok(())
    });
}

#[test]
fn fuzz_tol_argument() {
    let value =
        prop_oneof![any::<f64>().prop_map(|v| format!("{v}")), (0.0..1.0f64).prop_map(|v| format!("{v:e}")), text(),];
    check("--tol", CASES, value, |v| {
        let r = Cli::try_parse_from(["stewart-sweep", "certify", "--box", "x=0:0.1", &format!("--tol={v}")]);
        match r {
            Ok(Cli { command: Some(Command::Certify(a)), .. }) => {
                let want: f64 = v.trim().parse().unwrap();
                ensure!(a.tol.to_bits() == want.to_bits() && want > 0.0 && want < 1.0, "{v:?}: {}", a.tol);
            }
            Ok(c) => return Err(TestCaseError::fail(format!("{c:?}"))),
            Err(e) => {
                ensure!(v.trim().parse::<f64>().map_or(true, |t| !(t > 0.0 && t < 1.0)), "{v:?} refused: {e}");
                refused("--tol", &v, &(e.kind(), e.to_string()))?;
            }
        }
        Ok(())
    });
}

#[test]
fn fuzz_size_argument() {
    let px = prop_oneof![150u32..10_100, any::<u32>()];
    let value = prop_oneof![
        (px.clone(), px, select(&["x", "X"][..]), select(&["", " "][..]))
            .prop_map(|(w, h, x, b)| format!("{b}{w}{x}{h}{b}")),
        text(),
    ];
    check("--size", CASES, value, |v| {
        match plot("--size", &v) {
            Ok(Cli { command: Some(Command::Plot(a)), .. }) => {
                let (w, h) = v.trim().split_once(['x', 'X']).unwrap();
                let (w, h): (u32, u32) = (w.trim().parse().unwrap(), h.trim().parse().unwrap());
                ensure!(a.size == Size(w, h), "{v:?}: {:?}", a.size);
                ensure!((200..=10_000).contains(&w) && (200..=10_000).contains(&h), "{v:?} accepted");
            }
            Ok(c) => return Err(TestCaseError::fail(format!("{c:?}"))),
            Err(e) => refused("--size", &v, &e)?,
        }
        Ok(())
    });
}

#[test]
fn fuzz_plot_axis_value_and_where_arguments() {
    let axis = prop_oneof![select(AXES.to_vec()).prop_map(String::from), text()];
    let column = prop_oneof![select(Column::all()).prop_map(|c| c.name().to_owned()), text()];
    let part = (select(AXES.to_vec()), prop_oneof![any::<f64>().prop_map(|v| v.to_string()), text()])
        .prop_map(|(a, v)| format!("{a}={v}"));
    let wheres = prop_oneof![proptest::collection::vec(part, 0..4).prop_map(|p| p.join(",")), text()];
    let value = prop_oneof![
        axis.clone().prop_map(|v| ("--x", v)),
        axis.prop_map(|v| ("--y", v)),
        column.prop_map(|v| ("--value", v)),
        wheres.prop_map(|v| ("--where", v)),
    ];
    check("--x/--y/--value/--where", CASES, value, |(flag, v)| {
        match plot(flag, &v) {
            Ok(Cli { command: Some(Command::Plot(a)), .. }) => match flag {
                "--x" => ensure!(AXES[a.x] == v.trim(), "{v:?}"),
                "--y" => ensure!(AXES[a.y] == v.trim(), "{v:?}"),
                "--value" => ensure!(a.value.name() == v.trim(), "{v:?}"),
                _ => {
                    // every axis named once, with the finite number written
                    let w = a.wheres.unwrap().0;
                    let parts: Vec<&str> = v.split(',').map(str::trim).filter(|p| !p.is_empty()).collect();
                    ensure!(w.len() == parts.len(), "{v:?}: {w:?}");
                    for ((axis, x), p) in w.iter().zip(&parts) {
                        let (name, num) = p.split_once('=').unwrap();
                        let num: f64 = num.trim().parse().unwrap();
                        ensure!(AXES[*axis] == name.trim() && x.to_bits() == num.to_bits() && x.is_finite(), "{v:?}");
                    }
                }
            },
            Ok(c) => return Err(TestCaseError::fail(format!("{c:?}"))),
            Err(e) => refused(flag, &v, &e)?,
        }
        Ok(())
    });
}

/// `inspect --pose` (the grid's syntax, one value per axis): the coordinates written, or an
/// error naming `--pose` (and the axis given several values).
#[test]
fn fuzz_pose_argument() {
    let platform = Platform::default();
    let home = {
        let h = platform.home().to_array_rad();
        std::array::from_fn::<f64, 6, _>(|i| if i < 3 { h[i] } else { h[i].to_degrees() })
    };
    let value = prop_oneof![-1e3..1e3f64, any::<f64>()];
    let part = (0usize..6, value, 0u64..4, any::<bool>());
    let spec = prop_oneof![proptest::collection::vec(part, 0..7).prop_map(Ok), text().prop_map(Err)];
    check("inspect --pose", CASES, spec, |parts| {
        let parts = match parts {
            Ok(parts) => parts,
            Err(raw) => {
                if let Err(e) = crate::commands::inspect::parse_pose(&raw, &platform) {
                    let e = format!("{e:#}");
                    ensure!(e.starts_with("--pose "), "{raw:?}: {e}");
                }
                return Ok(());
            }
        };
        let text: Vec<String> = parts
            .iter()
            .map(
                |&(a, v, n, range)| if range { format!("{}={v}:{v}:{n}", AXES[a]) } else { format!("{}={v}", AXES[a]) },
            )
            .collect();
        let spec = text.join(",");
        let r = crate::commands::inspect::parse_pose(&spec, &platform);
        let twice = (0..6).any(|a| parts.iter().filter(|p| p.0 == a).count() > 1);
        let bad = parts.iter().find(|p| !p.1.is_finite() || (p.3 && p.2 == 0));
        let several = parts.iter().filter(|p| p.3 && p.2 > 1).min_by_key(|p| p.0);
        match r {
            Ok(c) => {
                ensure!(!twice && bad.is_none() && several.is_none(), "{spec:?} accepted: {c:?}");
                let mut want = home;
                for &(a, v, ..) in &parts {
                    want[a] = v;
                }
                ensure!(c.map(f64::to_bits) == want.map(f64::to_bits), "{spec:?}: {c:?}");
            }
            Err(e) => {
                let e = format!("{e:#}");
                ensure!(e.starts_with(&format!("--pose {spec:?}: ")), "{spec:?}: {e}");
                ensure!(twice || bad.is_some() || several.is_some(), "{spec:?} refused: {e}");
                if let (false, None, Some(p)) = (twice, bad, several) {
                    ensure!(e.contains(&format!("axis {} has {} values", AXES[p.0], p.2)), "{spec:?}: {e}");
                }
            }
        }
        Ok(())
    });
}
