//! Generated platform files, as TOML and as JSON. The documents mutated are the default
//! platform's file and every example platform file: a key deleted, an unknown key added, a
//! value of another type, a number replaced (NaN, ±inf, zero, negative, huge, tiny, any), an
//! array grown or shrunk. Every mutated file is refused with an error naming the key that
//! was changed, or accepted as a valid platform; valid files generated with random values
//! are accepted with exactly those values; and text that is not a platform file at all
//! never panics.

use std::fmt::Write as _;

use proptest::prelude::*;
use proptest::sample::select;
use stewart_vib::{Platform, PlatformFile};
use toml::{Table, Value};

use super::harness::{check, ensure};

/// Cases of each test in the test command.
const CASES: u32 = 3000;

/// The platform files mutated: the default platform's and the examples'.
fn documents() -> Vec<(&'static str, Table)> {
    let default = toml::to_string(&Platform::default_file()).unwrap();
    let mut docs = vec![("default", default)];
    for (name, text) in [
        ("hydraulic-6-6", include_str!("../../../examples/hydraulic-6-6.toml")),
        ("hydraulic-struts", include_str!("../../../examples/hydraulic-struts.toml")),
        ("machine-tool", include_str!("../../../examples/machine-tool.toml")),
        ("nano-hexapod", include_str!("../../../examples/nano-hexapod.toml")),
        ("pneumatic-isolator", include_str!("../../../examples/pneumatic-isolator.toml")),
        ("symmetric-6-6", include_str!("../../../examples/symmetric-6-6.toml")),
    ] {
        docs.push((name, text.to_owned()));
    }
    docs.into_iter().map(|(n, t)| (n, t.parse::<Table>().unwrap())).collect()
}

/// One step of a path into a document.
#[derive(Clone, Debug, PartialEq)]
enum Seg {
    Key(String),
    Index(usize),
}

/// Every path into `v` (its own included), depth first.
fn paths(v: &Value, at: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    out.push(at.clone());
    match v {
        Value::Table(t) => {
            for (k, x) in t {
                at.push(Seg::Key(k.clone()));
                paths(x, at, out);
                at.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                at.push(Seg::Index(i));
                paths(x, at, out);
                at.pop();
            }
        }
        _ => {}
    }
}

fn get_mut<'a>(v: &'a mut Value, path: &[Seg]) -> &'a mut Value {
    path.iter().fold(v, |v, s| match (s, v) {
        (Seg::Key(k), Value::Table(t)) => t.get_mut(k).unwrap(),
        (Seg::Index(i), Value::Array(a)) => &mut a[*i],
        _ => unreachable!("a path of the document"),
    })
}

/// The key a path ends in (an array element: the array's key).
fn key_of(path: &[Seg]) -> Option<&str> {
    path.iter().rev().find_map(|s| match s {
        Seg::Key(k) => Some(k.as_str()),
        Seg::Index(_) => None,
    })
}

/// Every field name of the platform file's schema: an unknown key is none of them.
const FIELDS: [&str; 39] = [
    "name",
    "geometry",
    "payload",
    "legs",
    "home",
    "joints",
    "load",
    "gravity",
    "force",
    "point",
    "torque",
    "base_joints",
    "platform_joints",
    "symmetric",
    "base_radius",
    "platform_radius",
    "base_gap_deg",
    "platform_gap_deg",
    "mass",
    "com",
    "inertia",
    "stiffness",
    "damping",
    "xi",
    "length_min",
    "length_max",
    "actuator",
    "force_max",
    "lower",
    "upper",
    "bulk_modulus",
    "areas",
    "dead_volumes",
    "series_stiffness",
    "base",
    "platform",
    "position",
    "rpy_deg",
    "one",
];

/// A number for a numeric field: what breaks rules (non-finite, zero, negative, huge, tiny)
/// and anything.
fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        select(
            &[
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                0.0,
                -0.0,
                -1.0,
                1e300,
                -1e300,
                1e-300,
                f64::MAX,
                f64::MIN_POSITIVE
            ][..]
        ),
        any::<f64>(),
        -10.0..10.0f64,
    ]
}

/// A value of any type (for a key added or a value retyped).
fn any_value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        any::<bool>().prop_map(Value::Boolean),
        any::<i64>().prop_map(Value::Integer),
        number().prop_map(Value::Float),
        "[a-z0-9 .]{0,8}".prop_map(Value::String),
    ];
    leaf.prop_recursive(2, 8, 4, |inner| {
        prop_oneof![
            proptest::collection::vec(inner.clone(), 0..7).prop_map(Value::Array),
            proptest::collection::btree_map("[a-z_]{1,6}", inner, 0..3)
                .prop_map(|m| Value::Table(m.into_iter().collect())),
        ]
    })
}

/// Whether `a` and `b` are of one kind for a platform file (numbers of either TOML type
/// are numbers).
fn same_kind(a: &Value, b: &Value) -> bool {
    use Value as V;
    matches!(
        (a, b),
        (V::Integer(_) | V::Float(_), V::Integer(_) | V::Float(_))
            | (V::String(_), V::String(_))
            | (V::Boolean(_), V::Boolean(_))
            | (V::Array(_), V::Array(_))
            | (V::Table(_), V::Table(_))
            | (V::Datetime(_), V::Datetime(_))
    )
}

/// One change to a document.
#[derive(Clone, Debug)]
enum Edit {
    /// The key or array element deleted.
    Delete(Vec<Seg>),
    /// A key none of the schema's added to the table.
    Unknown(Vec<Seg>, String, Value),
    /// The value replaced by one of another kind.
    Retype(Vec<Seg>, Value),
    /// A number replaced by another.
    Number(Vec<Seg>, f64),
    /// An array's last element repeated.
    Grow(Vec<Seg>),
}

/// A document and an edit of it.
fn edited() -> impl Strategy<Value = (&'static str, Table, Edit)> {
    let docs = documents();
    let mut all = Vec::new();
    for (name, doc) in &docs {
        let mut ps = Vec::new();
        paths(&Value::Table(doc.clone()), &mut Vec::new(), &mut ps);
        for p in ps {
            all.push((*name, doc.clone(), p));
        }
    }
    (select(all), 0usize..5, "[a-z_]{1,10}", any_value(), number()).prop_filter_map(
        "an edit that applies to the path",
        |((name, doc, path), how, key, value, x)| {
            let root = Value::Table(doc.clone());
            let mut v = root;
            let at = get_mut(&mut v, &path).clone();
            let edit = match how {
                0 if !path.is_empty() => Edit::Delete(path),
                1 if at.is_table() && !FIELDS.contains(&key.as_str()) => Edit::Unknown(path, key, value),
                2 if !path.is_empty() && !same_kind(&at, &value) => Edit::Retype(path, value),
                3 if at.is_float() || at.is_integer() => Edit::Number(path, x),
                4 if at.as_array().is_some_and(|a| !a.is_empty()) => Edit::Grow(path),
                _ => return None,
            };
            Some((name, doc, edit))
        },
    )
}

fn apply(doc: &Table, edit: &Edit) -> Table {
    let mut v = Value::Table(doc.clone());
    match edit {
        Edit::Delete(p) => {
            let (last, parent) = p.split_last().unwrap();
            match (get_mut(&mut v, parent), last) {
                (Value::Table(t), Seg::Key(k)) => {
                    t.remove(k);
                }
                (Value::Array(a), Seg::Index(i)) => {
                    a.remove(*i);
                }
                _ => unreachable!(),
            }
        }
        Edit::Unknown(p, k, x) => {
            get_mut(&mut v, p).as_table_mut().unwrap().insert(k.clone(), x.clone());
        }
        Edit::Retype(p, x) => *get_mut(&mut v, p) = x.clone(),
        Edit::Number(p, x) => *get_mut(&mut v, p) = Value::Float(*x),
        Edit::Grow(p) => {
            let a = get_mut(&mut v, p).as_array_mut().unwrap();
            a.push(a.last().unwrap().clone());
        }
    }
    match v {
        Value::Table(t) => t,
        _ => unreachable!(),
    }
}

/// `v` as JSON text. JSON has no NaN or infinity: they are written as numbers out of
/// range (`1e999`), which a JSON reader refuses as it would a NaN.
fn json(v: &Value, out: &mut String) {
    match v {
        Value::String(s) => out.push_str(&serde_json::to_string(s).unwrap()),
        Value::Integer(i) => out.push_str(&i.to_string()),
        Value::Float(f) if f.is_finite() => {
            let _ = write!(out, "{f:?}");
        }
        Value::Float(f) => out.push_str(if f.is_sign_negative() { "-1e999" } else { "1e999" }),
        Value::Boolean(b) => out.push_str(&b.to_string()),
        Value::Datetime(d) => out.push_str(&serde_json::to_string(&d.to_string()).unwrap()),
        Value::Array(a) => {
            out.push('[');
            for (i, x) in a.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                json(x, out);
            }
            out.push(']');
        }
        Value::Table(t) => {
            out.push('{');
            for (i, (k, x)) in t.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&serde_json::to_string(k).unwrap());
                out.push(':');
                json(x, out);
            }
            out.push('}');
        }
    }
}

fn to_json(t: &Table) -> String {
    let mut s = String::new();
    json(&Value::Table(t.clone()), &mut s);
    s
}

/// An accepted platform is a valid one: every number of its normalised file finite, and
/// the file parses back to the same platform.
fn valid(p: &Platform) -> Result<(), TestCaseError> {
    let file = p.to_file();
    let text = serde_json::to_string(&file).map_err(|e| TestCaseError::fail(format!("{e}")))?;
    ensure!(!text.contains("null"), "a non-finite number in an accepted platform: {text}");
    let back = Platform::from_json_str(&p.to_json()).map_err(|e| TestCaseError::fail(format!("{e}")))?;
    // the same file, but for the home orientation: its angles come back from the rotation
    // matrix, which drifts by an ulp or so on every round trip (a known limitation)
    let (mut a, mut b) = (file, back.to_file());
    let (ha, hb) = (a.home.take(), b.home.take());
    ensure!(a == b, "the platform does not read back: {text}");
    let (ha, hb) = (ha.unwrap(), hb.unwrap());
    ensure!(ha.position == hb.position, "{text}");
    for (x, y) in ha.rpy_deg.iter().zip(hb.rpy_deg) {
        ensure!(
            (x - y).abs() <= 1e-12 * x.abs().max(1.0),
            "home.rpy_deg {:?} read back as {:?}",
            ha.rpy_deg,
            hb.rpy_deg
        );
    }
    Ok(())
}

/// The errors about the platform as a whole that a number in range may cause (rather than
/// a rule of its own field): the legs outside their stroke or of zero length at the home
/// pose, legs that cannot hold the platform (singular), or the load there.
fn whole_platform(e: &str) -> bool {
    (e.starts_with("home: ")
        && (e.contains("outside its stroke")
            || e.contains("long at the home pose")
            || e.contains("the model cannot be evaluated at the home pose")))
        || (e.starts_with("geometry: ") && e.contains("cannot hold the platform"))
        || e.starts_with("load")
}

#[test]
fn fuzz_platform_mutated_files() {
    check("platform (mutated, TOML and JSON)", CASES, edited(), |(name, doc, edit)| {
        let changed = apply(&doc, &edit);
        let toml_text = toml::to_string(&changed).map_err(|e| TestCaseError::fail(format!("{e}")))?;
        let json_text = to_json(&changed);
        let key = match &edit {
            Edit::Unknown(_, k, _) => Some(k.as_str()),
            Edit::Delete(p) | Edit::Retype(p, _) | Edit::Number(p, _) | Edit::Grow(p) => key_of(p),
        };
        let mut results = Vec::new();
        for (format, r) in
            [("TOML", Platform::from_toml_str(&toml_text)), ("JSON", Platform::from_json_str(&json_text))]
        {
            match r {
                Ok(p) => {
                    // only what leaves a valid file may be accepted
                    ensure!(
                        matches!(edit, Edit::Delete(_) | Edit::Number(..)),
                        "{name}: {edit:?} accepted in {format}"
                    );
                    if let Edit::Number(_, x) = edit {
                        ensure!(x.is_finite(), "{name}: {edit:?} accepted in {format}");
                    }
                    valid(&p)?;
                    results.push(Some(p));
                }
                Err(e) => {
                    let e = e.to_string();
                    let named = key.is_some_and(|k| e.contains(k));
                    let whole = matches!(edit, Edit::Number(_, x) if x.is_finite()) || matches!(edit, Edit::Delete(_));
                    ensure!(
                        named || (whole && whole_platform(&e)),
                        "{name}: {edit:?} in {format}: the error names no {key:?}: {e}"
                    );
                    results.push(None);
                }
            }
        }
        // TOML and JSON agree: the same platform, or both refused
        ensure!(results[0] == results[1], "{name}: {edit:?}: TOML and JSON differ: {results:?}");
        Ok(())
    });
}

/// A valid platform file with random values: `(file, values)`.
#[derive(Clone, Debug)]
struct Generated {
    name: String,
    stiffness: Vec<f64>,
    damping: Vec<f64>,
    mass: f64,
    com: [f64; 3],
    moments: [f64; 3],
    stroke: (f64, f64),
}

fn generated() -> impl Strategy<Value = Generated> {
    let per_leg = |lo: f64, hi: f64| prop_oneof![(lo..hi).prop_map(|v| vec![v]), proptest::collection::vec(lo..hi, 6)];
    let name = prop_oneof![any::<String>(), "[a-z0-9\\-]{1,12}", Just("\"quoted\"\n'line'\\".to_owned())];
    let moments = (0.1..10.0f64, 0.1..10.0f64, 0.0..1.0f64).prop_map(|(a, b, t)| {
        // the third within the triangle inequality, |a − b| ≤ c ≤ a + b
        let (lo, hi) = ((a - b).abs(), a + b);
        [a, b, lo + (hi - lo) * (0.05 + 0.9 * t)]
    });
    (
        name,
        per_leg(1e3, 1e10),
        per_leg(0.0, 1e6),
        0.01..1e4f64,
        proptest::array::uniform3(-0.1..0.1f64),
        moments,
        (0.05..0.6f64, 0.85..5.0f64),
    )
        .prop_map(|(name, stiffness, damping, mass, com, moments, stroke)| Generated {
            name,
            stiffness,
            damping,
            mass,
            com,
            moments,
            stroke,
        })
}

#[test]
fn fuzz_platform_valid_files_keep_their_values() {
    check("platform (valid, TOML and JSON)", CASES, generated(), |g| {
        let mut f: PlatformFile = Platform::default_file();
        let per_leg = |v: &[f64]| {
            if v.len() == 1 { stewart_vib::PerLeg::One(v[0]) } else { stewart_vib::PerLeg::Each(v.to_vec()) }
        };
        f.name = Some(g.name.clone());
        f.legs.stiffness = Some(per_leg(&g.stiffness));
        f.legs.damping = Some(per_leg(&g.damping));
        (f.legs.length_min, f.legs.length_max) = (Some(g.stroke.0), Some(g.stroke.1));
        f.payload.mass = g.mass;
        f.payload.com = g.com;
        f.payload.inertia = [[g.moments[0], 0.0, 0.0], [0.0, g.moments[1], 0.0], [0.0, 0.0, g.moments[2]]];
        let texts = [
            ("TOML", toml::to_string(&f).unwrap()),
            ("JSON", serde_json::to_string(&f).unwrap()),
            ("JSON, pretty", serde_json::to_string_pretty(&f).unwrap()),
        ];
        let six = |v: &[f64]| -> [f64; 6] { std::array::from_fn(|i| v[i.min(v.len() - 1)]) };
        for (format, text) in texts {
            let p = if format == "TOML" { Platform::from_toml_str(&text) } else { Platform::from_json_str(&text) };
            let p = p.map_err(|e| TestCaseError::fail(format!("{format}: {e}\n{text}")))?;
            ensure!(p.name() == g.name, "{format}: name {:?}", p.name());
            let legs = p.legs();
            ensure!(legs.stiffness() == Some(&six(&g.stiffness)), "{format}: {:?}", legs.stiffness());
            ensure!(legs.damping() == Some(&six(&g.damping)), "{format}: {:?}", legs.damping());
            ensure!((legs.length_min(), legs.length_max()) == (Some(g.stroke.0), Some(g.stroke.1)), "{format}");
            let pay = p.payload();
            ensure!(pay.mass() == g.mass && <[f64; 3]>::from(pay.com()) == g.com, "{format}: {pay:?}");
            let i = pay.inertia();
            ensure!((0..3).all(|k| i[(k, k)] == g.moments[k]), "{format}: {i}");
            valid(&p)?;
        }
        Ok(())
    });
}

/// Text edits of a platform file's TOML or JSON text: a piece deleted, characters inserted,
/// a line repeated; and any text at all.
fn edited_text() -> impl Strategy<Value = (bool, String)> {
    let docs: Vec<(bool, String)> = documents()
        .into_iter()
        .flat_map(|(_, d)| [(true, toml::to_string(&d).unwrap()), (false, to_json(&d))])
        .collect();
    let edit = (select(docs), any::<prop::sample::Index>(), 0usize..8, "[\\[\\]{}=,:\".0-9a-z\n ]{0,4}", 0usize..3)
        .prop_map(|((is_toml, text), at, len, insert, how)| {
            let mut chars: Vec<char> = text.chars().collect();
            let i = at.index(chars.len());
            match how {
                0 => {
                    chars.drain(i..(i + len).min(chars.len()));
                }
                1 => {
                    chars.splice(i..i, insert.chars());
                }
                _ => {
                    let lines: Vec<&str> = text.lines().collect();
                    let l = at.index(lines.len());
                    let mut out = lines.clone();
                    out.insert(l, lines[l]);
                    return (is_toml, out.join("\n"));
                }
            }
            (is_toml, chars.into_iter().collect())
        });
    prop_oneof![4 => edit, 1 => (any::<bool>(), any::<String>())]
}

#[test]
fn fuzz_platform_text() {
    check("platform (text)", CASES, edited_text(), |(is_toml, text)| {
        let r = if is_toml { Platform::from_toml_str(&text) } else { Platform::from_json_str(&text) };
        match r {
            Ok(p) => valid(&p)?,
            Err(stewart_vib::Error::Syntax { format, message }) => {
                ensure!(format == if is_toml { "TOML" } else { "JSON" }, "{format}: {message}");
                // a document that does not parse: where (line and column); one that does,
                // but not as a platform file: the key
                ensure!(message.contains("line"), "{format}: {message}");
            }
            Err(stewart_vib::Error::Invalid { field, .. }) => ensure!(!field.is_empty(), "{text}"),
            Err(e) => return Err(TestCaseError::fail(format!("{e:?}"))),
        }
        Ok(())
    });
}

/// What the tests above found, each pinned: errors that named a line and column but not the
/// key (JSON: a column of one long line), an array with a value too many read as its first
/// values (TOML), and a home pose the model overflows at refused as a bare numerical failure.
#[test]
fn regressions_found_by_the_generated_files() {
    let default = toml::to_string(&Platform::default_file()).unwrap();
    let json = serde_json::to_string(&Platform::default_file()).unwrap();
    let toml_err = |from: &str, to: &str| {
        assert!(default.contains(from), "{from}");
        Platform::from_toml_str(&default.replacen(from, to, 1)).unwrap_err().to_string()
    };
    let json_err = |from: &str, to: &str| {
        assert!(json.contains(from), "{from}");
        Platform::from_json_str(&json.replacen(from, to, 1)).unwrap_err().to_string()
    };
    for (e, want) in [
        (toml_err("mass = 50.0", "mass = \"heavy\""), "payload.mass: invalid type: string \"heavy\", expected f64"),
        (json_err("\"mass\":50.0", "\"mass\":\"heavy\""), "payload.mass: invalid type: string \"heavy\", expected f64"),
        (json_err("\"mass\":50.0", "\"mass\":1e999"), "payload.mass: number out of range"),
        (toml_err("com = [", "com = [1.0, "), "payload.com: invalid length 4, expected an array of 3 numbers"),
        (json_err("\"com\":[", "\"com\":[1.0,"), "payload.com: invalid length 4, expected an array of 3 numbers"),
        (toml_err("com = [", "com = [true, "), "payload.com[0]: invalid type: boolean `true`, expected f64"),
        (toml_err("damping = 80000.0", "damping = []"), "legs.damping: must be one number or exactly 6 (got 0 values)"),
        (
            toml_err("damping = 80000.0", "damping = \"x\""),
            "legs.damping: one number for every leg, or a list of 6 numbers",
        ),
        (toml_err("[payload]", "[payload]\ncolour = 1"), "payload.colour: unknown field `colour`"),
    ] {
        assert!(e.contains(want), "{want:?} not in {e}");
    }
    // a home pose 1e300 m away: the legs' bodies' inertia overflows there
    let mut f: PlatformFile = toml::from_str(include_str!("../../../examples/nano-hexapod.toml")).unwrap();
    f.home.as_mut().unwrap().position[0] = 1e300;
    let e = Platform::from_file(f).unwrap_err().to_string();
    assert!(
        e.starts_with("home: the model cannot be evaluated at the home pose (") && e.contains("payload.com"),
        "{e}"
    );
}

/// Found by scripts/fuzz.sh (seed 1): a table written as an array (`load = []`) was read as
/// a table of its fields in order (here: a load of nothing); it is an error naming the key.
#[test]
fn a_table_written_as_an_array_is_an_error() {
    let default = toml::to_string(&Platform::default_file()).unwrap();
    let json = serde_json::to_string(&Platform::default_file()).unwrap();
    for (text, is_toml, want) in [
        (format!("load = []\n{default}"), true, "load: must be a table"),
        (json.replacen('{', "{\"load\":[],", 1), false, "load: must be a table"),
        (
            json.replacen(
                "\"home\":{\"position\":[0.0,0.0,0.6],\"rpy_deg\":[0.0,0.0,0.0]}",
                "\"home\":[[0.0,0.0,0.6]]",
                1,
            ),
            false,
            "home: must be a table",
        ),
    ] {
        let r = if is_toml { Platform::from_toml_str(&text) } else { Platform::from_json_str(&text) };
        let e = r.unwrap_err().to_string();
        assert!(e.starts_with(want), "{e}");
    }
}
