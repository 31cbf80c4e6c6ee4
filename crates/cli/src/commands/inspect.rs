//! `stewart-sweep inspect`: one pose in full, as a readable report or one JSON object.

use std::fmt::Write as _;

use anyhow::{Context, Result};
use serde_json::{Value as Json, json};
use stewart_vib::{
    AXES, Analysis, Complex, FrameChoice, Grid, Mat6, Platform, Pose, eigenstiffnesses, overdamping_matrix, screw_axis,
};

use super::{load_platform, print};
use crate::cli::InspectArgs;
use crate::input_error;

/// `inspect`: the report, or the JSON object, of `--pose` on stdout.
pub(crate) fn run(args: &InspectArgs) -> Result<()> {
    let platform = load_platform(args.model.platform.as_deref())?;
    let c = parse_pose(args.pose.as_deref().unwrap_or_default(), &platform)?;
    let a = analyze(&platform, &c, args.model.frame)?;
    let text = if args.json {
        let mut t = serde_json::to_string_pretty(&to_json(&platform, &c, args.model.frame, &a)?)?;
        t.push('\n');
        t
    } else {
        report(&platform, &c, args.model.frame, &a)?
    };
    print(&text)
}

/// Parse `--pose`: the grid syntax, every named axis a single value (unnamed axes at home).
/// Returns the coordinates (m, deg).
pub(crate) fn parse_pose(spec: &str, platform: &Platform) -> Result<[f64; 6]> {
    let grid = Grid::parse(spec, platform.home()).map_err(|e| input_error(format!("--pose {spec:?}: {e}")))?;
    if let Some((name, a)) = AXES.iter().zip(grid.axes()).find(|(_, a)| a.count != 1) {
        return Err(input_error(format!(
            "--pose {spec:?}: axis {name} has {} values; inspect takes one value per axis (e.g. {name}=0.01)",
            a.count
        )));
    }
    Ok(grid.coordinates_deg(0))
}

/// Analyse the pose at grid coordinates `c` (m, deg).
pub(crate) fn analyze(platform: &Platform, c: &[f64; 6], frame: FrameChoice) -> Result<Analysis> {
    platform
        .analyze(&Pose::from_array_deg(c), frame)
        .with_context(|| format!("could not analyse the pose {}", stewart_vib::fmt_pose(c)))
}

fn matrix_json(m: &Mat6) -> Json {
    Json::from((0..6).map(|r| (0..6).map(|c| m[(r, c)]).collect::<Vec<f64>>()).collect::<Vec<_>>())
}

fn complex_json(z: &Complex) -> Json {
    json!([z.re, z.im])
}

/// The eigenstiffness data of a symmetric matrix as JSON.
fn eigenstiffness_json(m: &Mat6) -> Result<Json> {
    let e = eigenstiffnesses(m)?;
    Ok(json!({
        "values": e.values.iter().map(complex_json).collect::<Vec<_>>(),
        "pitches_m": e.pitches.map(|p| p.to_vec()),
        "positive_definite": e.positive_definite,
    }))
}

/// The JSON object of `inspect --json`. Non-finite numbers (an infinite pitch or condition
/// number) are `null`, as JSON has no infinity; `translation` flags the infinite pitches.
pub(crate) fn to_json(platform: &Platform, c: &[f64; 6], frame: FrameChoice, a: &Analysis) -> Result<Json> {
    let xi = platform.proportional_xi();
    let unstable = a.stable == Some(false);
    // at an unstable pose no mode has a frequency or a damping ratio: null, as in the sweep
    let freqs: Vec<Option<f64>> = a.modes.frequencies_hz().iter().map(|&f| (!unstable).then_some(f)).collect();
    let zetas: Vec<Option<f64>> = a.damped.damping_ratios.iter().map(|&z| (!unstable).then_some(z)).collect();
    let screws: Vec<Json> = (0..6)
        .map(|i| {
            let s = a.modes.screws.column(i).into_owned();
            let ax = screw_axis(&s);
            json!({
                "frequency_hz": freqs[i],
                "damping_ratio": zetas[i],
                "screw": s.iter().copied().collect::<Vec<f64>>(),
                "direction": ax.map(|x| x.direction.iter().copied().collect::<Vec<f64>>()),
                "point_m": ax.map(|x| x.point.iter().copied().collect::<Vec<f64>>()),
                "pitch_m": ax.map(|x| x.pitch),
                "translation": ax.is_some_and(|x| x.pitch.is_infinite()),
            })
        })
        .collect();
    let od = match xi {
        Some(xi) => Some(eigenstiffness_json(&overdamping_matrix(&a.stiffness, &a.inertia, xi))?),
        None => None,
    };
    Ok(json!({
        "platform": platform.name(),
        "frame": frame.name(),
        "frame_origin_m": a.frame.origin.iter().copied().collect::<Vec<f64>>(),
        "pose": {
            "x_m": c[0], "y_m": c[1], "z_m": c[2], "roll_deg": c[3], "pitch_deg": c[4], "yaw_deg": c[5],
        },
        "leg_lengths_m": a.legs.lengths.to_vec(),
        "legs_in_stroke": a.legs.in_stroke.to_vec(),
        "reachable": a.reachable,
        "condition_number": a.condition_number,
        "singular": a.singular,
        "stiffness": matrix_json(&a.stiffness),
        "damping": matrix_json(&a.damping),
        "inertia": matrix_json(&a.inertia),
        "frequencies_hz": freqs,
        "harmonic_screws": screws,
        "eigenvalues": a.damped.eigenvalues.iter().map(complex_json).collect::<Vec<_>>(),
        "damping_ratios": zetas,
        "decay_min_per_s": a.damped.decay_min_per_s,
        "xi_s": xi,
        "min_eig": a.overdamping.min_eig,
        "margin": a.overdamping.margin,
        "overdamped": a.overdamping.overdamped,
        "xi_req_s": a.overdamping.xi_req_s,
        "damping_scale_req": a.damping_scale_req()?,
        "leg_stiffness_n_per_m": a.leg_stiffness.to_vec(),
        "leg_damping_n_s_per_m": a.leg_damping.to_vec(),
        "eigenstiffnesses_stiffness": eigenstiffness_json(&a.stiffness)?,
        "eigenstiffnesses_overdamping": od,
        "stable": a.stable,
        "leg_forces_n": a.leg_forces.map(|f| f.to_vec()),
        "leg_force_max_n": platform.legs().force_max().map(|f| f.to_vec()),
        "overloaded": a.overloaded,
        "geometric_stiffness": a.geometric_stiffness.as_ref().map(matrix_json),
        "divergence_rates_per_s": unstable.then(|| divergence_rates(a)),
    }))
}

/// The positive real eigenvalues `λ` of an unstable pose, descending, 1/s: the rates at
/// which it diverges (with `N ≻ 0` and `D ⪰ 0` an eigenvalue off the real axis has
/// `Re λ ≤ 0`, so the ones on the right are real).
fn divergence_rates(a: &Analysis) -> Vec<f64> {
    let mut r: Vec<f64> = a.damped.eigenvalues.iter().filter(|l| l.im == 0.0 && l.re > 0.0).map(|l| l.re).collect();
    r.sort_by(|x, y| y.total_cmp(x));
    r
}

/// Where the frame of an analysis is.
fn frame_origin(a: &Analysis) -> String {
    let o = a.frame.origin;
    format!("origin ({}, {}, {}) m in the base frame", o.x, o.y, o.z)
}

fn write_matrix(s: &mut String, title: &str, m: &Mat6, units: [&str; 3]) {
    let _ = writeln!(
        s,
        "{title}  (rows/columns wx wy wz vx vy vz; blocks: angular-angular {}, angular-linear {}, linear-linear {})",
        units[0], units[1], units[2]
    );
    for r in 0..6 {
        s.push_str("   ");
        for c in 0..6 {
            let _ = write!(s, " {:>12.5e}", m[(r, c)]);
            if c == 2 {
                s.push_str("  |");
            }
        }
        s.push('\n');
        if r == 2 {
            let _ = writeln!(s, "    {}", "-".repeat(81));
        }
    }
}

fn fmt_eig(z: &Complex) -> String {
    if z.im == 0.0 { format!("{:.6e}", z.re) } else { format!("{:.6e} {:+.6e} i", z.re, z.im) }
}

/// The readable report.
pub(crate) fn report(platform: &Platform, c: &[f64; 6], frame: FrameChoice, a: &Analysis) -> Result<String> {
    let mut s = String::new();
    let xi = platform.proportional_xi();
    let _ = writeln!(s, "platform {:?}", platform.name());
    let _ = writeln!(
        s,
        "pose     x={} m, y={} m, z={} m, roll={} deg, pitch={} deg, yaw={} deg",
        c[0], c[1], c[2], c[3], c[4], c[5]
    );
    let _ = writeln!(s, "frame    {} ({})\n", frame.name(), frame_origin(a));

    let stroke = |v: Option<f64>| v.map_or_else(|| "-".to_owned(), |v| format!("{v}"));
    let _ = writeln!(
        s,
        "legs     stroke [{}, {}] m, stiffness k (N/m), damping delta (N s/m)",
        stroke(platform.legs().length_min()),
        stroke(platform.legs().length_max())
    );
    for i in 0..6 {
        let _ = writeln!(
            s,
            "  leg {}  length {:.6} m  {:<12}  k {:.4e}  delta {:.4e}",
            i + 1,
            a.legs.lengths[i],
            if a.legs.in_stroke[i] { "in stroke" } else { "OUT OF STROKE" },
            a.leg_stiffness[i],
            a.leg_damping[i]
        );
    }
    let _ = writeln!(
        s,
        "reachable {}; condition number of W {:.4e}; singular {}\n",
        if a.reachable { "yes" } else { "NO (analysis below is of the unreachable pose)" },
        a.condition_number,
        if a.singular { "YES" } else { "no" }
    );
    let unstable = a.stable == Some(false);
    if let Some(load) = platform.load() {
        write_load(&mut s, platform, load, a);
    }

    write_matrix(&mut s, "stiffness K", &a.stiffness, ["N m/rad", "N/rad", "N/m"]);
    s.push('\n');
    if let Some(kg) = &a.geometric_stiffness {
        write_matrix(
            &mut s,
            "geometric stiffness K_g (the load's part of K, included above)",
            kg,
            ["N m/rad", "N/rad", "N/m"],
        );
        s.push('\n');
    }
    write_matrix(&mut s, "damping D", &a.damping, ["N m s/rad", "N s/rad", "N s/m"]);
    s.push('\n');
    write_matrix(&mut s, "inertia N", &a.inertia, ["kg m^2", "kg m", "kg"]);
    s.push('\n');

    let freqs = a.modes.frequencies_hz();
    if unstable {
        let _ = writeln!(
            s,
            "harmonic screws (K s = mu^2 N s), ascending; axis in the frame above; the pose is UNSTABLE: \
             mu^2 < 0 on a screw along which it buckles, no frequency or damping ratio"
        );
    } else {
        let _ = writeln!(s, "harmonic screws (K s = mu^2 N s), ascending; axis in the frame above");
    }
    for i in 0..6 {
        let sc = a.modes.screws.column(i).into_owned();
        let axis = match screw_axis(&sc) {
            Some(ax) if ax.pitch.is_infinite() => format!(
                "pure translation along ({:+.4}, {:+.4}, {:+.4})",
                ax.direction.x, ax.direction.y, ax.direction.z
            ),
            Some(ax) => format!(
                "axis ({:+.4}, {:+.4}, {:+.4}) through ({:+.4}, {:+.4}, {:+.4}) m, pitch {:+.5} m/rad",
                ax.direction.x, ax.direction.y, ax.direction.z, ax.point.x, ax.point.y, ax.point.z, ax.pitch
            ),
            None => "zero screw".to_owned(),
        };
        if unstable {
            // s^T N s = 1, so s^T K s is the screw's mu^2, not clamped at 0
            let mu2 = (sc.transpose() * a.stiffness * sc)[(0, 0)];
            let _ = writeln!(s, "  {}  mu^2 {mu2:>+12.5e} (rad/s)^2  {axis}", i + 1);
        } else {
            let _ =
                writeln!(s, "  {}  f {:>10.4} Hz  zeta {:>8.4}  {axis}", i + 1, freqs[i], a.damped.damping_ratios[i]);
        }
    }
    s.push('\n');

    let _ = writeln!(s, "damped eigenvalues lambda ((lambda^2 N + lambda D + K) z = 0), 1/s");
    for (i, l) in a.damped.eigenvalues.iter().enumerate() {
        let _ = writeln!(s, "  {:>2}  {}", i + 1, fmt_eig(l));
    }
    if unstable {
        let rates = divergence_rates(a).iter().map(|r| format!("{r:.6e}")).collect::<Vec<_>>().join(", ");
        let _ = writeln!(
            s,
            "  UNSTABLE: positive real eigenvalue {rates} 1/s (the divergence rate; slowest decay rate {:.6e} 1/s)\n",
            a.damped.decay_min_per_s
        );
    } else {
        let _ = writeln!(s, "  slowest decay rate {:.6e} 1/s\n", a.damped.decay_min_per_s);
    }

    let od = &a.overdamping;
    let loaded = platform.load().is_some_and(|l| !l.is_zero());
    let _ = writeln!(s, "over-damping");
    match (xi, platform.elastic_xi()) {
        (Some(xi), _) => {
            let _ = writeln!(s, "  damping proportional to stiffness: xi = delta/k = {xi:.6e} s");
        }
        (None, Some(xi)) if loaded => {
            let _ = writeln!(
                s,
                "  loaded: K = K_elastic + K_g and D = xi K_elastic (xi = delta/k = {xi:.6e} s on every spring), \
                 so D is not xi K: Duffin's condition (min_eig: n/a)"
            );
        }
        (None, _) if loaded => {
            let _ = writeln!(
                s,
                "  loaded, damping not proportional to the springs: Duffin's condition (min_eig, margin: n/a)"
            );
        }
        (None, _) => {
            let _ = writeln!(s, "  damping not proportional to stiffness: Duffin's condition (min_eig, margin: n/a)");
        }
    }
    if unstable {
        let _ = writeln!(
            s,
            "  the pose is unstable: no damping over-damps it (margin, xi_req, damping_scale_req: n/a)\n  verdict \
             UNSTABLE (diverges under the load)\n"
        );
        write_eigenstiffnesses(&mut s, "stiffness K", &a.stiffness)?;
        return Ok(s);
    }
    if let Some(m) = od.min_eig {
        let _ = writeln!(
            s,
            "  min_eig {m:.6e}  (least eigenvalue of xi^2 K - 4N in this frame; mixed units, only its sign is frame-invariant)"
        );
    }
    if let Some(m) = od.margin {
        if loaded {
            let _ = writeln!(s, "  margin  {m:.6}  (4 (xi^2/xi_req^2 - 1): dimensionless, > 0 iff over-damped)");
        } else {
            let _ = writeln!(s, "  margin  {m:.6}  (xi^2 mu_min^2 - 4: dimensionless, > 0 iff over-damped)");
        }
    }
    match od.xi_req_s {
        Some(x) if loaded => {
            let _ = writeln!(
                s,
                "  xi_req  {x:.6e} s  (the least xi such that dampers xi*k on every spring, legs and joints, \
                 over-damp this loaded pose)"
            );
        }
        Some(x) => {
            let _ = writeln!(s, "  xi_req  {x:.6e} s  (2/mu_min: the least xi = delta/k that over-damps this pose)");
        }
        None => {
            let _ = writeln!(s, "  xi_req  none: the pose is singular, no finite damping over-damps it");
        }
    }
    match a.damping_scale_req()? {
        Some(x) => {
            let _ = writeln!(
                s,
                "  damping_scale_req {x:.6}  (the least factor on every leg's damping, joints unchanged, that over-damps this pose)"
            );
        }
        None => {
            let _ = writeln!(s, "  damping_scale_req none: no factor on the legs' damping over-damps this pose");
        }
    }
    let _ =
        writeln!(s, "  verdict {}\n", if od.overdamped { "OVER-DAMPED (no mode oscillates)" } else { "oscillates" });

    write_eigenstiffnesses(&mut s, "stiffness K", &a.stiffness)?;
    if let Some(xi) = xi {
        write_eigenstiffnesses(&mut s, "xi^2 K - 4N", &overdamping_matrix(&a.stiffness, &a.inertia, xi))?;
    }
    Ok(s)
}

/// The load and what it asks of the legs: each leg's force, its use of `legs.force_max`,
/// `stable`.
fn write_load(s: &mut String, platform: &Platform, load: &stewart_vib::Load, a: &Analysis) {
    let (g, f) = (load.gravity(), load.force());
    let at = load.point().map_or_else(
        || "the payload's centre of mass".to_owned(),
        |p| format!("({}, {}, {}) m in the platform frame", p.x, p.y, p.z),
    );
    let _ = writeln!(
        s,
        "load     gravity ({}, {}, {}) m/s^2 and force ({}, {}, {}) N (base frame), the force at {at}",
        g.x, g.y, g.z, f.x, f.y, f.z
    );
    let limits = platform.legs().force_max();
    match &a.leg_forces {
        Some(t) => {
            let _ = writeln!(s, "leg forces (N, compression positive: the leg pushes the platform)");
            for i in 0..6 {
                let usage = limits.map_or_else(String::new, |m| {
                    format!(
                        "  {:>6.1} % of force_max {:.4e} N{}",
                        100.0 * t[i].abs() / m[i],
                        m[i],
                        if t[i].abs() > m[i] { "  OVERLOADED" } else { "" }
                    )
                });
                let _ = writeln!(s, "  leg {}  {:>+12.5e} N{usage}", i + 1, t[i]);
            }
        }
        None => {
            let _ = writeln!(
                s,
                "leg forces none: the legs cannot hold the load at this pose (their wrenches do not span six dimensions)"
            );
        }
    }
    if a.overloaded {
        let _ = writeln!(s, "overloaded YES: a leg needs more than its force_max (the pose is not reachable)");
    }
    let _ = writeln!(
        s,
        "stable   {}\n",
        match a.stable {
            Some(true) => "yes (the loaded K is positive definite)",
            _ => "NO: the loaded K is not positive definite, the platform buckles under the load at this pose",
        }
    );
}

fn write_eigenstiffnesses(s: &mut String, what: &str, m: &Mat6) -> Result<()> {
    let e = eigenstiffnesses(m)?;
    let _ = writeln!(s, "eigenstiffnesses of {what} (M s = gamma Q0 s), principal screw pitches");
    for i in 0..6 {
        let pitch = e.pitches.map_or_else(|| "-".to_owned(), |p| format!("{:+.5} m/rad", p[i]));
        let _ = writeln!(s, "  {}  gamma {}  pitch {pitch}", i + 1, fmt_eig(&e.values[i]));
    }
    let _ = writeln!(s, "  positive definite: {}\n", if e.positive_definite { "yes" } else { "no" });
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_spec_takes_single_values_and_home_for_the_rest() {
        let p = Platform::default();
        let c = parse_pose("x=0.05,yaw=10", &p).unwrap();
        assert_eq!(c, [0.05, 0.0, 0.6, 0.0, 0.0, 10.0]);
        assert_eq!(parse_pose("", &p).unwrap(), [0.0, 0.0, 0.6, 0.0, 0.0, 0.0]);
        let e = parse_pose("x=0:1:3", &p).unwrap_err().to_string();
        assert!(e.contains("--pose") && e.contains("axis x has 3 values"), "{e}");
        assert!(parse_pose("q=1", &p).is_err());
    }

    #[test]
    fn report_and_json_of_home() {
        let p = Platform::default();
        let c = parse_pose("", &p).unwrap();
        let a = analyze(&p, &c, FrameChoice::Com).unwrap();
        let text = report(&p, &c, FrameChoice::Com, &a).unwrap();
        assert!(text.contains("OVER-DAMPED"), "{text}");
        // the first mode's line shows the analysis's f_min and zeta (the values themselves
        // are checked against an independent computation in tests/it/modes.rs)
        let first = text.lines().find(|l| l.trim_start().starts_with("1  f ")).unwrap_or_else(|| panic!("{text}"));
        let words: Vec<&str> = first.split_whitespace().collect();
        assert_eq!(words[2].parse::<f64>().unwrap(), (a.modes.frequencies_hz()[0] * 1e4).round() / 1e4, "{first}");
        assert_eq!(words[5].parse::<f64>().unwrap(), (a.damped.damping_ratios[0] * 1e4).round() / 1e4, "{first}");
        let margin = a.overdamping.margin.unwrap();
        assert!(text.contains(&format!("margin  {margin:.6}  (xi^2 mu_min^2 - 4")), "{text}");
        let j = to_json(&p, &c, FrameChoice::Com, &a).unwrap();
        assert_eq!(j["eigenvalues"].as_array().unwrap().len(), 12);
        assert_eq!(j["stiffness"].as_array().unwrap().len(), 6);
        assert_eq!(j["margin"].as_f64(), Some(margin));
        assert_eq!(j["frequencies_hz"][0].as_f64(), Some(a.modes.frequencies_hz()[0]));
    }
}
