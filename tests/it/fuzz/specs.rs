//! Generated specs for the core's parsers of the command line's arguments: the grid
//! (`--grid`), the box (`--box`), the shard (`--shard`, and a Slurm job array's variables),
//! the columns (`--columns`) and the frame (`--frame`). For each: valid specs, written in
//! every way the syntax allows, parse to the values they were generated from; specs broken
//! in one known place are errors naming the argument and the part; arbitrary text never
//! panics and, when refused, names the argument.

use proptest::prelude::*;
use proptest::sample::{select, subsequence};
use stewart_vib::{AXES, Column, DEFAULT_COLUMNS, FrameChoice, Grid, Group, Platform, PoseBox, Shard, parse_columns};

use super::harness::{check, ensure};

/// Cases of each test in the test command (scripts/fuzz.sh sets PROPTEST_CASES).
const CASES: u32 = 4000;

/// A finite double of any magnitude, or a short decimal like those people write.
fn finite() -> impl Strategy<Value = f64> + Clone {
    use proptest::num::f64::{NEGATIVE, NORMAL, POSITIVE, SUBNORMAL, ZERO};
    prop_oneof![
        3 => (-2000i32..2000, 0i32..4).prop_map(|(m, e)| f64::from(m) / 10f64.powi(e)),
        1 => POSITIVE | NEGATIVE | NORMAL | SUBNORMAL | ZERO,
    ]
}

/// `v` as a person might write it: shortest decimal, exponent form, or with a plus sign
/// (every form reads back as exactly `v`).
fn written(v: f64) -> impl Strategy<Value = String> {
    prop_oneof![Just(format!("{v}")), Just(format!("{v:e}")), Just(format!("{v:E}")), Just(format!("{v:+}"))]
}

/// Optional blanks (spaces and tabs) around the parts of a spec.
fn blank() -> impl Strategy<Value = &'static str> {
    select(&["", "", "", " ", "  ", "\t"][..])
}

/// Text in the alphabet of the specs (near-valid input), or anything.
fn text() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => "[xyzrolpitchaw=:,./+\\-eEinfa0-9 ]{0,40}",
        1 => "[0-9/ ,+\\-autoK]{0,12}",
        1 => any::<String>(),
    ]
}

/// One axis of a valid grid: `(axis, start, stop, count, text)`.
fn grid_axis(axis: usize) -> impl Strategy<Value = (usize, f64, f64, u64, String)> {
    let single = finite()
        .prop_flat_map(move |v| (written(v), blank()).prop_map(move |(t, b)| (axis, v, v, 1, format!("{b}{t}{b}"))));
    let range = (finite(), finite(), prop_oneof![2u64..60, 1u64..1000])
        .prop_filter("count 1 needs start == stop", |(a, b, n)| *n > 1 || a == b)
        .prop_flat_map(move |(a, b, n)| {
            (written(a), written(b), blank(), select(&["", "+", " "][..]))
                .prop_map(move |(ta, tb, s, plus)| (axis, a, b, n, format!("{ta}{s}:{s}{tb}{s}:{plus}{n}")))
        });
    prop_oneof![single, range]
}

/// A valid grid spec: some axes in any order, each a value or a range; the axes it names.
fn grid_spec() -> impl Strategy<Value = (String, Vec<(usize, f64, f64, u64)>)> {
    subsequence((0..6).collect::<Vec<usize>>(), 0..=6)
        .prop_shuffle()
        .prop_flat_map(|axes| axes.into_iter().map(grid_axis).collect::<Vec<_>>())
        .prop_flat_map(|parts| {
            let n = parts.len();
            (Just(parts), proptest::collection::vec(blank(), n + 1))
        })
        .prop_map(|(parts, blanks)| {
            let text: Vec<String> =
                parts.iter().zip(&blanks).map(|((i, .., t), b)| format!("{b}{}{b}={t}", AXES[*i])).collect();
            let spec = format!("{}{}", text.join(","), blanks.last().unwrap());
            (spec, parts.into_iter().map(|(i, a, b, n, _)| (i, a, b, n)).collect())
        })
}

/// The home values of the axes (m and deg), as the grid leaves unnamed axes.
fn home() -> [f64; 6] {
    let h = Platform::default().home().to_array_rad();
    std::array::from_fn(|i| if i < 3 { h[i] } else { h[i].to_degrees() })
}

#[test]
fn fuzz_grid_valid_specs_parse_to_their_values() {
    let platform = Platform::default();
    let h = home();
    check("grid (valid)", CASES, grid_spec(), |(spec, axes)| {
        let g = Grid::parse(&spec, platform.home()).map_err(|e| TestCaseError::fail(format!("{spec:?}: {e}")))?;
        let mut want = h.map(|v| (v, v, 1, false));
        for &(i, a, b, n) in &axes {
            want[i] = (a, b, n, true);
        }
        let got = g.axes().map(|a| (a.start, a.stop, a.count, a.named));
        // bit for bit (`0.0` and `-0.0` differ)
        let bits = |w: &[(f64, f64, u64, bool); 6]| w.map(|(a, b, n, k)| (a.to_bits(), b.to_bits(), n, k));
        ensure!(bits(&got) == bits(&want), "{spec:?}: {got:?}, not {want:?}");
        let poses: u64 = axes.iter().map(|a| a.3).product();
        ensure!(g.pose_count() == poses, "{spec:?}: {} poses, not {poses}", g.pose_count());
        // every axis's first value (by index) is its start
        for a in g.axes() {
            ensure!(a.value(0) == a.start, "{spec:?}: first value of {a:?}");
        }
        // the grid as printed (the map's stewart_vib.grid) parses back to the same axes
        let back = Grid::parse(&g.to_string(), platform.home()).unwrap();
        let axes_of = |g: &Grid| g.axes().map(|a| (a.start.to_bits(), a.stop.to_bits(), a.count));
        ensure!(axes_of(&back) == axes_of(&g), "{spec:?} printed as {g}");
        Ok(())
    });
}

/// A valid grid spec broken in one place, and what the error must name.
fn broken_grid() -> impl Strategy<Value = (String, Vec<String>)> {
    let bad_number =
        select(&["nan", "NaN", "inf", "-inf", "1e400", "-1e999", "", "0x10", "1;5", "one", "1..2", "--1"][..]);
    let bad_count = select(&["0", "-1", "1.5", "", "1e3", "18446744073709551616", "two", "0x2", "-0"][..]);
    let unknown = "[a-z]{1,8}".prop_filter("not an axis", |n| !AXES.contains(&n.as_str()));
    (grid_spec(), 0usize..6, 0usize..8, bad_number, bad_count, unknown).prop_map(
        |((spec, axes), pick, how, num, count, name)| {
            let axis = axes.get(pick % axes.len().max(1)).map_or(pick, |a| a.0);
            let n = AXES[axis];
            let named = axes.iter().any(|a| a.0 == axis);
            // the axis broken is named once (in its broken part), but for "given twice"
            let others: Vec<&str> = spec
                .split(',')
                .filter(|p| {
                    p.trim().is_empty()
                        || !p.trim().starts_with(n)
                        || !p.trim()[n.len()..].trim_start().starts_with('=')
                })
                .collect();
            let kept = if how == 6 { spec.clone() } else { others.join(",") };
            let head = if kept.trim().is_empty() { String::new() } else { format!("{kept},") };
            match how {
                0 => (format!("{head}{n}={num}"), vec![format!("grid axis {n}")]),
                1 => (format!("{head}{n}=0:{num}:3"), vec![format!("grid axis {n}")]),
                2 => (format!("{head}{n}=0:1:{count}"), vec![format!("grid axis {n}")]),
                3 => (format!("{head}{n}=0:1"), vec![format!("grid axis {n}"), "START:STOP:COUNT".into()]),
                4 => (format!("{head}{n}=0:1:2:3"), vec![format!("grid axis {n}")]),
                5 => (format!("{head}{name}=0"), vec!["grid axis".into(), format!("{name:?}"), "unknown axis".into()]),
                6 if named => (format!("{head}{n}=0"), vec!["grid axis".into(), format!("{n:?}"), "twice".into()]),
                6 | 7 => (format!("{head}{n}"), vec!["grid".into(), format!("{n:?}"), "NAME=VALUE".into()]),
                _ => unreachable!(),
            }
        },
    )
}

#[test]
fn fuzz_grid_broken_specs_name_the_axis() {
    let platform = Platform::default();
    check("grid (broken)", CASES, broken_grid(), |(spec, want)| {
        let e = match Grid::parse(&spec, platform.home()) {
            Ok(g) => return Err(TestCaseError::fail(format!("{spec:?} accepted as {g}"))),
            Err(e) => e.to_string(),
        };
        ensure!(e.starts_with("grid"), "{spec:?}: {e}");
        for w in &want {
            ensure!(e.contains(w.as_str()), "{spec:?}: {w:?} not in {e}");
        }
        Ok(())
    });
    // a grid of more than 2^64 poses: counts that overflow as a product
    let e = Grid::parse("x=0:1:4294967296,y=0:1:4294967297", platform.home()).unwrap_err().to_string();
    assert!(e.starts_with("grid: has more than 2^64 poses"), "{e}");
}

#[test]
fn fuzz_grid_arbitrary_text() {
    let platform = Platform::default();
    check("grid (text)", CASES, text(), |spec| {
        match Grid::parse(&spec, platform.home()) {
            Err(e) => ensure!(e.to_string().starts_with("grid"), "{spec:?}: {e}"),
            Ok(g) => {
                // accepted: the poses are the product of the axes' counts, every named value
                // finite, and the grid reads back the same
                let n: u128 = g.axes().iter().map(|a| u128::from(a.count)).product();
                ensure!(u128::from(g.pose_count()) == n, "{spec:?}");
                ensure!(g.axes().iter().all(|a| a.start.is_finite() && a.stop.is_finite()), "{spec:?}: {g}");
                let back = Grid::parse(&g.to_string(), platform.home()).unwrap();
                let axes_of = |g: &Grid| g.axes().map(|a| (a.start.to_bits(), a.stop.to_bits(), a.count));
                ensure!(axes_of(&back) == axes_of(&g), "{spec:?} printed as {g}");
            }
        }
        Ok(())
    });
}

/// A valid box spec: `(spec, [(axis, lo, hi)])`, angles within ±360 deg.
fn box_spec() -> impl Strategy<Value = (String, Vec<(usize, f64, f64)>)> {
    let bound = |axis: usize| {
        let f = finite().prop_map(move |v| if axis >= 3 { v.clamp(-360.0, 360.0) } else { v });
        (f.clone(), f, any::<bool>()).prop_flat_map(move |(a, b, single)| {
            let (lo, hi) = if single { (a, a) } else { (a.min(b), a.max(b)) };
            (written(lo), written(hi), blank()).prop_map(move |(tl, th, s)| {
                let text = if single { format!("{s}{tl}{s}") } else { format!("{tl}{s}:{s}{th}") };
                (axis, lo, hi, text)
            })
        })
    };
    subsequence((0..6).collect::<Vec<usize>>(), 1..=6)
        .prop_shuffle()
        .prop_flat_map(move |axes| axes.into_iter().map(bound).collect::<Vec<_>>())
        .prop_map(|parts| {
            let text: Vec<String> = parts.iter().map(|(i, .., t)| format!("{}={t}", AXES[*i])).collect();
            (text.join(","), parts.into_iter().map(|(i, lo, hi, _)| (i, lo, hi)).collect())
        })
}

#[test]
fn fuzz_box_valid_specs_parse_to_their_values() {
    let platform = Platform::default();
    let h = platform.home().to_array_deg();
    check("box (valid)", CASES, box_spec(), |(spec, axes)| {
        let b = PoseBox::parse(&spec, platform.home()).map_err(|e| TestCaseError::fail(format!("{spec:?}: {e}")))?;
        let (mut lo, mut hi) = (h, h);
        for &(i, l, u) in &axes {
            (lo[i], hi[i]) = (l, u);
        }
        let bits = |v: [f64; 6]| v.map(f64::to_bits);
        ensure!(bits(b.lo_deg()) == bits(lo) && bits(b.hi_deg()) == bits(hi), "{spec:?}: {b:?}");
        Ok(())
    });
}

#[test]
fn fuzz_box_broken_specs_name_the_axis() {
    let platform = Platform::default();
    let broken = (box_spec(), 0usize..6, 0usize..6, select(&["nan", "inf", "", "1e999", "x", "1:2:3"][..])).prop_map(
        |((spec, axes), pick, how, num)| {
            let axis = axes[pick % axes.len()].0;
            let n = AXES[axis];
            match how {
                0 => (format!("{spec},{n}=0"), vec!["box axis".to_owned(), format!("{n:?}"), "twice".into()]),
                1 => (format!("{spec},{n}"), vec!["box".to_owned(), "NAME=LO:HI".into()]),
                2 => (format!("{spec},w{n}=0"), vec!["box axis".to_owned(), format!("\"w{n}\"")]),
                3 => (
                    format!(
                        "{},{n}={num}",
                        spec.split(',').filter(|p| !p.starts_with(&format!("{n}="))).collect::<Vec<_>>().join(",")
                    ),
                    vec![format!("box axis {n}")],
                ),
                4 => (
                    format!(
                        "{},{n}=1:-1",
                        spec.split(',').filter(|p| !p.starts_with(&format!("{n}="))).collect::<Vec<_>>().join(",")
                    ),
                    vec![format!("box axis {n}"), "LO must not exceed HI".into()],
                ),
                _ => {
                    let a = AXES[3 + axis % 3];
                    let rest: Vec<&str> = spec.split(',').filter(|p| !p.starts_with(&format!("{a}="))).collect();
                    (format!("{},{a}=-1:361", rest.join(",")), vec![format!("box axis {a}"), "-360:360".into()])
                }
            }
        },
    );
    check("box (broken)", CASES, broken, |(spec, want)| {
        let spec = spec.trim_start_matches(',').to_owned();
        let e = match PoseBox::parse(&spec, platform.home()) {
            Ok(b) => return Err(TestCaseError::fail(format!("{spec:?} accepted as {b:?}"))),
            Err(e) => e.to_string(),
        };
        for w in &want {
            ensure!(e.starts_with("box") && e.contains(w.as_str()), "{spec:?}: {w:?} not in {e}");
        }
        Ok(())
    });
    let e = PoseBox::parse(" ", platform.home()).unwrap_err().to_string();
    assert!(e.starts_with("box: is empty"), "{e}");
}

#[test]
fn fuzz_box_arbitrary_text() {
    let platform = Platform::default();
    check("box (text)", CASES, text(), |spec| {
        match PoseBox::parse(&spec, platform.home()) {
            Err(e) => ensure!(e.to_string().starts_with("box"), "{spec:?}: {e}"),
            Ok(b) => {
                for i in 0..6 {
                    let (lo, hi) = (b.lo_deg()[i], b.hi_deg()[i]);
                    ensure!(lo.is_finite() && hi.is_finite() && lo <= hi, "{spec:?}: {b:?}");
                    ensure!(i < 3 || hi.abs().max(lo.abs()) <= 360.0, "{spec:?}: {b:?}");
                }
            }
        }
        Ok(())
    });
}

#[test]
fn fuzz_shard_specs() {
    // K/N written with blanks and signs, K and N over the whole range of u64
    let number = prop_oneof![0u64..10, 0u64..1000, any::<u64>()];
    let spec = (number.clone(), number, blank(), select(&["", "+"][..]));
    check("shard (K/N)", CASES, spec, |(k, n, b, plus)| {
        let text = format!("{b}{plus}{k}{b}/{b}{n}{b}");
        match text.parse::<Shard>() {
            Ok(s) => {
                ensure!(k >= 1 && k <= n, "{text:?} accepted");
                ensure!((s.index(), s.count()) == (k, n), "{text:?}: {s}");
                ensure!(s.to_string().parse::<Shard>().unwrap() == s, "{s}");
                ensure!(Shard::new(k, n).unwrap() == s, "{s}");
            }
            Err(e) => {
                ensure!(!(k >= 1 && k <= n), "{text:?} refused: {e}");
                let e = e.to_string();
                ensure!(e.starts_with("shard: must be K/N") && e.contains(&format!("{text:?}")), "{text:?}: {e}");
                ensure!(Shard::new(k, n).is_err(), "{text:?}");
            }
        }
        Ok(())
    });
    check("shard (text)", CASES, text(), |text| {
        match text.parse::<Shard>() {
            Ok(s) => ensure!(s.index() >= 1 && s.index() <= s.count(), "{text:?}: {s}"),
            Err(e) => ensure!(e.to_string().starts_with("shard: "), "{text:?}: {e}"),
        }
        Ok(())
    });
}

#[test]
fn fuzz_shards_tile_the_grid() {
    // the shards 1/N … N/N of P poses: contiguous, in order, every pose id once, sizes
    // within one of each other
    let sizes = (prop_oneof![0u64..100, any::<u64>()], 1u64..200);
    check("shard ranges", CASES / 4, sizes, |(poses, n)| {
        let mut at = 0;
        let (mut least, mut most) = (u64::MAX, 0);
        for k in 1..=n {
            let r = Shard::new(k, n).unwrap().range(poses);
            ensure!(r.start == at && r.start <= r.end, "{k}/{n} of {poses}: {r:?}");
            (least, most) = (least.min(r.end - r.start), most.max(r.end - r.start));
            at = r.end;
        }
        ensure!(at == poses && most - least <= 1, "{n} shards of {poses}");
        Ok(())
    });
}

#[test]
fn fuzz_slurm_array_variables() {
    // the five variables: each unset, a number, or text; the array evenly spaced or not
    let var = prop_oneof![
        2 => (0u64..40).prop_map(|v| Some(v.to_string())),
        1 => any::<u64>().prop_map(|v| Some(v.to_string())),
        1 => Just(None),
        1 => "[ 0-9a-z\\-]{0,6}".prop_map(Some),
    ];
    let names = [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_MIN",
        "SLURM_ARRAY_TASK_MAX",
        "SLURM_ARRAY_TASK_STEP",
        "SLURM_ARRAY_TASK_COUNT",
    ];
    // and arrays Slurm would set: MIN, STEP, COUNT and a task id of them
    let even = (0u64..100, 1u64..5, 1u64..20, 0u64..20).prop_map(|(min, step, count, i)| {
        let id = min + (i % count) * step;
        [id, min, min + (count - 1) * step, step, count].map(|v| Some(v.to_string()))
    });
    let env = prop_oneof![proptest::array::uniform5(var), even];
    check("shard (Slurm array)", CASES, env, |vals| {
        let get = |name: &str| names.iter().position(|n| *n == name).and_then(|i| vals[i].clone());
        let num = |i: usize| vals[i].as_deref().map(|v| v.trim().parse::<u64>());
        match Shard::from_slurm_array(get) {
            Ok(s) => {
                let v: Vec<u64> = (0..5).map(|i| num(i).unwrap_or(Ok(1)).unwrap()).collect();
                let (id, min, max, step, count) = (v[0], v[1], v[2], v[3], v[4]);
                ensure!(step > 0 && max == min + (count - 1) * step && id >= min && id <= max, "{vals:?}");
                ensure!(
                    (id - min) % step == 0 && s.index() == (id - min) / step + 1 && s.count() == count,
                    "{vals:?}: {s}"
                );
            }
            Err(e) => {
                let e = e.to_string();
                ensure!(e.starts_with("SLURM_ARRAY_TASK_") || e.starts_with("Slurm job array"), "{vals:?}: {e}");
            }
        }
        Ok(())
    });
}

/// The names `--columns` takes: groups, `all` and every column's name.
fn column_items() -> Vec<String> {
    let mut items: Vec<String> = ["default", "legs", "modes", "design", "load", "all"].map(String::from).into();
    items.extend(Column::all().into_iter().map(|c| c.name().to_owned()));
    items
}

#[test]
fn fuzz_columns_lists() {
    let items = column_items();
    let item = prop_oneof![
        8 => select(items.clone()),
        1 => Just(String::new()),
        1 => "[a-z_0-9]{1,12}",
    ];
    let list = (proptest::collection::vec((item, blank()), 0..8), select(&[",", ", "][..]));
    check("columns", CASES, list, |(parts, sep)| {
        let spec = parts.iter().map(|(i, b)| format!("{b}{i}{b}")).collect::<Vec<_>>().join(sep);
        let unknown = parts.iter().map(|(i, _)| i).find(|i| !i.is_empty() && !items.contains(i));
        match (parse_columns(&spec), unknown) {
            (Ok(got), None) => {
                // the default columns and every column the list names, in canonical order
                let group = |g| Column::group(g).collect::<Vec<Column>>();
                let mut chosen: Vec<Column> = DEFAULT_COLUMNS.to_vec();
                for (i, _) in &parts {
                    match i.as_str() {
                        "" => {}
                        "all" => chosen.extend(Column::all()),
                        "default" => chosen.extend(group(Group::Default)),
                        "legs" => chosen.extend(group(Group::Legs)),
                        "modes" => chosen.extend(group(Group::Modes)),
                        "design" => chosen.extend(group(Group::Design)),
                        "load" => chosen.extend(group(Group::Load)),
                        name => chosen.push(Column::named(name).unwrap()),
                    }
                }
                let want: Vec<Column> = Column::all().into_iter().filter(|c| chosen.contains(c)).collect();
                ensure!(got == want, "{spec:?}: {got:?}");
            }
            (Err(e), Some(bad)) => {
                let e = e.to_string();
                ensure!(e.starts_with("columns: unknown column") && e.contains(&format!("{bad:?}")), "{spec:?}: {e}");
            }
            (r, bad) => return Err(TestCaseError::fail(format!("{spec:?}: {r:?}, the unknown item {bad:?}"))),
        }
        Ok(())
    });
    check("columns (text)", CASES, text(), |spec| {
        if let Err(e) = parse_columns(&spec) {
            ensure!(e.to_string().starts_with("columns: "), "{spec:?}: {e}");
        }
        Ok(())
    });
}

#[test]
fn fuzz_frame_names() {
    let name = prop_oneof![
        select(&["base", "platform", "com", "Base", " com", "custom", ""][..]).prop_map(String::from),
        text()
    ];
    check("frame", CASES, name, |s| {
        match s.parse::<FrameChoice>() {
            Ok(f) => ensure!(f.name() == s, "{s:?}: {f:?}"),
            Err(e) => {
                ensure!(!["base", "platform", "com"].contains(&s.as_str()), "{s:?}: {e}");
                ensure!(e.to_string().starts_with("frame: must be one of base, platform, com"), "{s:?}: {e}");
            }
        }
        Ok(())
    });
}
