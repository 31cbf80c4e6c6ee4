//! `stewart-sweep certify`: the workspace certificate over a box of poses, as a report a
//! designer can put in a specification, or as one JSON object. The core computes it
//! ([`Platform::certify`]); this parses and prints.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use anyhow::{Context as _, Result};
use arrow_schema::{DataType, Field, Schema};
use parquet::basic::{Compression, ZstdLevel};
use serde_json::Value as Json;
use stewart_vib::{Certificate, CertifyOptions, CertifyVerdict, Platform, PoseBox, fmt_pose};

use super::{load_platform, print};
use crate::cli::CertifyArgs;
use crate::format::parquet::{Values, write_table};
use crate::input_error;
use crate::output::TempOutput;

/// `certify`: the report, or the JSON object, on stdout.
pub(crate) fn run(args: &CertifyArgs) -> Result<()> {
    let platform = load_platform(args.platform.as_deref())?;
    let spec = &args.pose_box;
    let pose_box = PoseBox::parse(spec, platform.home()).map_err(|e| input_error(format!("--box {spec:?}: {e}")))?;
    let options = CertifyOptions::new(args.tol, args.max_evals)
        .map_err(|e| input_error(format!("--tol/--max-evals: {e}")))?
        .with_cells(args.out.is_some());
    let start = Instant::now();
    let cert = platform.certify(&pose_box, &options).map_err(|e| match e {
        stewart_vib::Error::Invalid { .. } => input_error(format!("--box {spec:?}: {e}")),
        e => anyhow::Error::from(e).context(format!("could not certify the box {spec:?}")),
    })?;
    let seconds = start.elapsed().as_secs_f64();
    if let Some(out) = &args.out {
        write_cells(out, &platform, &cert)?;
    }
    let text = if args.json {
        let mut t = serde_json::to_string_pretty(&to_json(&platform, &cert))?;
        t.push('\n');
        t
    } else {
        report(&platform, &cert, seconds)
    };
    print(&text)
}

/// The JSON object of `certify --json` ([`Certificate::to_json`]). Infinite values
/// (`xi_req` at a singular box) are `null`; `verdict` says why.
pub(crate) fn to_json(platform: &Platform, c: &Certificate) -> Json {
    c.to_json(platform)
}

fn fmt_damping(d: &[f64; 6]) -> String {
    if d.iter().all(|&x| x == d[0]) {
        format!("{:.5e} N s/m on every leg", d[0])
    } else {
        let v: Vec<String> = d.iter().map(|x| format!("{x:.5e}")).collect();
        format!("[{}] N s/m", v.join(", "))
    }
}

/// The readable report.
pub(crate) fn report(platform: &Platform, c: &Certificate, seconds: f64) -> String {
    let mut t = String::new();
    let tau = std::f64::consts::TAU;
    let worst = fmt_pose(&c.worst_pose_deg);
    let _ = writeln!(t, "platform {}, box {}", platform.name(), c.pose_box);
    if c.verdict == CertifyVerdict::Singular {
        let _ = writeln!(
            t,
            "singular pose in the box: {worst} (mu_min = {:.6e} rad/s, mu_max/mu_min above {:e})",
            c.mu_upper_rad_s,
            stewart_vib::SINGULAR_CONDITION
        );
        let _ = writeln!(t, "xi_req = inf: no leg damping over-damps every pose of this box");
        let _ = writeln!(t, "verdict: singular");
    } else {
        let _ = writeln!(
            t,
            "least mu_min over the reachable poses: {:.6} <= mu_min <= {:.6} rad/s ({:.4} <= f_min <= {:.4} Hz)",
            c.mu_lower_rad_s,
            c.mu_upper_rad_s,
            c.mu_lower_rad_s / tau,
            c.mu_upper_rad_s / tau
        );
        let _ = writeln!(t, "  the upper value is attained at {worst}");
        let _ = writeln!(
            t,
            "required xi = delta/k: {:.6e} s <= xi_req <= {} s",
            c.xi_req_lower_s,
            if c.xi_req_upper_s.is_finite() { format!("{:.6e}", c.xi_req_upper_s) } else { "inf".to_owned() }
        );
        let verdict = match c.verdict {
            CertifyVerdict::Overdamped => format!(
                "over-damped on the whole box, certified: the platform's xi = {:.6e} s > {:.6e} s",
                c.xi_s, c.xi_req_upper_s
            ),
            CertifyVerdict::NotOverdamped => format!(
                "not over-damped, certified: the platform's xi = {:.6e} s <= 2/mu_min = {:.6e} s at {worst}",
                c.xi_s, c.xi_req_lower_s
            ),
            _ => format!("undecided at this tolerance: the platform's xi = {:.6e} s lies inside the bracket", c.xi_s),
        };
        let _ = writeln!(t, "verdict: {verdict}");
        if let Some(d) = c.damping_sufficient(platform) {
            let _ = writeln!(
                t,
                "delta >= {} (xi >= {:.6e} s) over-damps every reachable pose of this box, certified",
                fmt_damping(&d),
                c.xi_req_upper_s
            );
        }
        if !c.converged {
            let _ = writeln!(
                t,
                "stopped at --max-evals: relative gap {:.3e} > tol {:e} (the bracket is sound; raise --max-evals to narrow it)",
                c.gap(),
                c.tol
            );
        }
    }
    let _ = writeln!(
        t,
        "{} box evaluations, {} cells ({} certified, {} unreachable, {} open), {} pose evaluations, {:.2} s",
        c.evaluations, c.cells, c.cells_certified, c.cells_unreachable, c.cells_open, c.pose_evaluations, seconds
    );
    t
}

/// `--out`: the final cells as Parquet, one row a cell: `cell_id`, the corners
/// (`x_lo_m`, `x_hi_m`, … `yaw_hi_deg`), `status` (`certified`, `unreachable`, `open`) and
/// `mu_lower_rad_s` (null for unreachable cells); the footer holds the platform
/// (`stewart_vib.platform`, JSON) and the certificate (`stewart_vib.certificate`, the object
/// of `--json`). The file appears only when complete.
pub(crate) fn write_cells(path: &Path, platform: &Platform, c: &Certificate) -> Result<()> {
    let mut fields = vec![Field::new("cell_id", DataType::UInt64, false)];
    let mut columns = vec![Values::uint64(0..c.cell_records.len() as u64)];
    for (j, axis) in stewart_vib::AXES.iter().enumerate() {
        let unit = if j < 3 { "m" } else { "deg" };
        for (end, pick) in [("lo", true), ("hi", false)] {
            fields.push(Field::new(format!("{axis}_{end}_{unit}"), DataType::Float64, false));
            let v = c.cell_records.iter().map(|r| if pick { r.lo_deg[j] } else { r.hi_deg[j] });
            columns.push(Values::Float(v.collect(), None));
        }
    }
    fields.push(Field::new("status", DataType::Utf8, false));
    columns.push(Values::text(c.cell_records.iter().map(|r| r.status.name())));
    fields.push(Field::new("mu_lower_rad_s", DataType::Float64, true));
    columns.push(Values::optional_f64(&c.cell_records.iter().map(|r| r.mu_lower_rad_s).collect::<Vec<_>>()));
    let metadata = [
        ("stewart_vib.version".to_owned(), crate::VERSION.to_owned()),
        ("stewart_vib.platform".to_owned(), platform.to_json()),
        ("stewart_vib.certificate".to_owned(), c.to_json(platform).to_string()),
    ];
    let (tmp, w) = TempOutput::create(path)?;
    let compression = Compression::ZSTD(ZstdLevel::try_new(3)?);
    write_table(w, Schema::new(fields), &metadata, compression, &columns)
        .with_context(|| format!("could not write {}", path.display()))?;
    tmp.commit()
}
