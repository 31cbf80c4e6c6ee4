//! `stewart-sweep plot`: the PNG and SVG it writes (decoded, of the size asked for; a
//! boolean's two colours cover the picture in the proportion of the map's rows), a missing
//! shard, and bad input.

use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::{Float64Array, RecordBatch};
use parquet::arrow::ArrowWriter;

use crate::common::{Cell, bin, files, read_parquet};

/// Sweep `grid` into `dir/name` (extra `args` too).
fn sweep(dir: &Path, name: &str, grid: &str, args: &[&str]) -> PathBuf {
    let out = dir.join(name);
    bin().args(["--grid", grid, "--quiet"]).args(args).arg("--out").arg(&out).assert().success();
    out
}

/// Run `plot` with `args`; its stderr, after checking the exit status.
fn plot(args: &[&str], code: i32) -> String {
    let a = bin().arg("plot").args(args).assert().code(code);
    assert!(a.get_output().stdout.is_empty());
    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    err
}

/// A PNG decoded: width, height, RGB bytes.
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// The `width` and `height` attributes of an SVG's root element.
fn svg_size(text: &str) -> (u32, u32) {
    let root = &text[text.find("<svg").expect("an svg element")..];
    let root = &root[..root.find('>').unwrap()];
    let attr = |name: &str| -> u32 {
        let at = root.find(&format!(" {name}=\"")).unwrap_or_else(|| panic!("no {name} in {root}")) + name.len() + 3;
        root[at..at + root[at..].find('"').unwrap()].parse().unwrap()
    };
    (attr("width"), attr("height"))
}

/// The contents of an SVG's text elements, trimmed.
fn svg_texts(text: &str) -> Vec<&str> {
    text.split("<text").skip(1).map(|t| t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()].trim()).collect()
}

#[test]
fn png_and_svg_of_the_requested_size() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let map = sweep(d, "map.parquet", "x=-0.1:0.1:21,y=-0.1:0.1:21", &[]);
    let m = map.to_str().unwrap();
    let png_path = d.join("map.png");
    let err = plot(&[m, "--x", "x", "--y", "y", "-o", png_path.to_str().unwrap()], 0);
    assert!(err.starts_with("wrote ") && err.contains("21 × 21 cells from 441 rows"), "{err}");
    let (w, h, rgb) = decode(&png_path);
    assert_eq!((w, h), (800, 600), "the default --size");
    assert_eq!(rgb.len(), 800 * 600 * 3);
    // a picture, not a blank: the map's colour scale shows many colours
    let mut colours: Vec<[u8; 3]> = rgb.chunks(3).map(|p| [p[0], p[1], p[2]]).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(colours.len() > 100, "{} colours", colours.len());

    let small = d.join("small.png");
    plot(&[m, "--x", "y", "--y", "x", "--size", "640x480", "-o", small.to_str().unwrap(), "--quiet"], 0);
    let (w, h, _) = decode(&small);
    assert_eq!((w, h), (640, 480));

    let svg = d.join("map.svg");
    plot(&[m, "--x", "x", "--y", "y", "--size", "1000x700", "--value", "f_min_hz", "-o", svg.to_str().unwrap()], 0);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert_eq!(svg_size(&text), (1000, 700));
    assert!(text.trim_end().ends_with("</svg>"));
    // the title names the platform and the column, the colour bar and the axes the units
    let texts = svg_texts(&text);
    for want in ["default-6-6: f_min_hz over x and y", "f_min_hz (Hz)", "x (m)", "y (m)"] {
        assert!(texts.contains(&want), "no {want:?} in {texts:?}");
    }
}

#[test]
fn a_booleans_colours_cover_the_picture_as_its_rows_do() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // at z = 0.62 m: over-damped in the middle, oscillating around, unreachable at the corners
    let map = sweep(d, "map.parquet", "x=-0.25:0.25:25,y=-0.25:0.25:25,z=0.62", &[]);
    let t = read_parquet(&map).table;
    let (mut yes, mut no, mut unreachable) = (0.0, 0.0, 0.0);
    for r in 0..t.rows.len() {
        match (t.get(r, "reachable"), t.get(r, "overdamped").b()) {
            (Cell::B(Some(false)), _) => unreachable += 1.0,
            (_, Some(true)) => yes += 1.0,
            (_, Some(false)) => no += 1.0,
            other => panic!("{other:?}"),
        }
    }
    let n = yes + no + unreachable;
    assert!(yes / n > 0.05 && no / n > 0.05 && unreachable / n > 0.05, "{yes} {no} {unreachable}");
    let png_path = d.join("od.png");
    plot(
        &[map.to_str().unwrap(), "--x", "x", "--y", "y", "--value", "overdamped", "-o", png_path.to_str().unwrap()],
        0,
    );
    let (_, _, rgb) = decode(&png_path);
    // the legend's colours: over-damped blue, oscillating red, unreachable grey
    let count = |c: [u8; 3]| rgb.chunks(3).filter(|p| *p == c).count() as f64;
    let (py, pn, pu) = (count([33, 102, 172]), count([214, 96, 77]), count([128, 128, 128]));
    let pixels = py + pn + pu;
    assert!(pixels > 0.5 * 800.0 * 600.0 * 0.5, "the map covers much of the picture: {pixels} pixels");
    // the same shares (to the boundary line's and the legend swatches' few pixels)
    for (name, px, rows) in [("over-damped", py, yes), ("oscillating", pn, no), ("unreachable", pu, unreachable)] {
        assert!(
            (px / pixels - rows / n).abs() < 0.02,
            "{name}: {:.3} of the pixels, {:.3} of the rows",
            px / pixels,
            rows / n
        );
    }
}

#[test]
fn a_missing_shard_is_a_warning_and_blank_cells() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let map = sweep(d, "m-1.parquet", "x=-0.1:0.1:11,y=-0.1:0.1:11", &["--shard", "1/2"]);
    let out = d.join("half.png");
    let err = plot(&[map.to_str().unwrap(), "--x", "x", "--y", "y", "-o", out.to_str().unwrap()], 0);
    assert!(err.starts_with("warning: ") && err.contains("--shard 2/2"), "{err}");
    assert!(err.contains("from 60 rows"), "{err}");
    assert_eq!(decode(&out).0, 800);
}

/// A Parquet file without the map's footer keys.
fn plain_parquet(path: &Path) {
    let batch = RecordBatch::try_from_iter([("margin", Arc::new(Float64Array::from(vec![1.0, -1.0])) as _)]).unwrap();
    let mut w = ArrowWriter::try_new(std::fs::File::create(path).unwrap(), batch.schema(), None).unwrap();
    w.write(&batch).unwrap();
    w.close().unwrap();
}

#[test]
fn bad_input_exits_2_naming_the_argument() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let map = sweep(d, "map.parquet", "x=-0.1:0.1:5,y=-0.1:0.1:5,yaw=-10:10:5", &[]);
    let csv = sweep(d, "map.csv", "x=-0.1:0.1:5,y=-0.1:0.1:5", &[]);
    std::fs::copy(&csv, d.join("csv.parquet")).unwrap();
    plain_parquet(&d.join("plain.parquet"));
    let m = map.to_str().unwrap();
    let out = d.join("out.png");
    let o = out.to_str().unwrap();
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec![m, "--x", "x", "--y", "y", "--reduce", "min", "--where", "q=1"],
            vec!["--where", "\"q\"", "not a grid axis"],
        ),
        (vec![m, "--x", "x", "--y", "y", "--where", "yaw=3"], vec!["--where yaw=3", "-10:10:5", "nearest are 0 and 5"]),
        (vec![m, "--x", "x", "--y", "y", "--where", "yaw=0,z=0.7"], vec!["--where z=0.7", "single value 0.6"]),
        (vec![m, "--x", "x", "--y", "y", "--where", "x=0"], vec!["--where x=0", "--x axis"]),
        (vec![m, "--x", "x", "--y", "y"], vec!["yaw (5 values)", "--where", "--reduce min|max"]),
        (vec![m, "--x", "x", "--y", "z", "--reduce", "min"], vec!["--y z", "single z value 0.6"]),
        (vec![m, "--x", "q", "--y", "y"], vec!["--x", "\"q\"", "not a grid axis"]),
        (
            vec![m, "--x", "x", "--y", "y", "--reduce", "min", "--value", "nope"],
            vec!["--value", "\"nope\"", "not a column"],
        ),
        (
            vec![m, "--x", "x", "--y", "y", "--reduce", "min", "--value", "f1_hz"],
            vec!["--value f1_hz", "--columns f1_hz"],
        ),
        (vec!["csv.parquet", "--x", "x", "--y", "y"], vec!["csv.parquet", "not a Parquet file"]),
        (vec!["plain.parquet", "--x", "x", "--y", "y"], vec!["plain.parquet", "not a map"]),
        (vec!["none.parquet", "--x", "x", "--y", "y"], vec!["none.parquet", "no such file"]),
        (vec![m, "--x", "x", "--y", "y", "--reduce", "min", "--size", "10x10"], vec!["--size", "outside"]),
    ];
    for (args, expect) in &cases {
        let a = bin().arg("plot").args(args).args(["-o", o]).current_dir(d).assert().code(2);
        let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: not one line: {err}");
        assert!(err.starts_with("Error: "), "{args:?}: {err}");
        for e in expect {
            assert!(err.contains(e), "{args:?}: expected {e:?} in {err}");
        }
        assert!(!out.exists(), "{args:?} wrote the picture");
    }
    let err = plot(&[m, "--x", "x", "--y", "y", "--reduce", "min", "-o", "map.jpg"], 2);
    assert!(err.contains("--out \"map.jpg\"") && err.contains(".png or .svg"), "{err}");
    // nothing but the inputs left behind
    assert_eq!(files(d), ["csv.parquet", "map.csv", "map.parquet", "plain.parquet"]);
}
