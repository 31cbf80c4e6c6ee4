//! `stewart-sweep init`: an annotated platform file holding the embedded default platform's
//! values, with explicit joints or the symmetric generator.

use std::fmt::Write as _;

use std::io::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use stewart_vib::{PerLeg, Platform};

use super::print;
use crate::cli::InitArgs;
use crate::input_error;
use crate::output::TempOutput;

/// `init`: the platform file on stdout, or into `--out`, which must not exist unless
/// `--force` (an edited platform file is not overwritten by accident); `wrote FILE` on
/// stderr.
pub(crate) fn run(args: &InitArgs) -> Result<()> {
    let text = platform_file(args.symmetric, &args.name);
    match &args.out {
        None => print(&text),
        Some(path) if path == Path::new("-") => {
            std::io::stdout().write_all(text.as_bytes()).context("could not write to stdout")
        }
        Some(path) => {
            let exists =
                || input_error(format!("--out {:?}: the file exists; --force replaces it", path.display().to_string()));
            // before writing, to say so at once; the commit checks again (no file that appears
            // in the meantime is replaced)
            if !args.force && std::fs::symlink_metadata(path).is_ok() && !path.is_dir() {
                return Err(exists());
            }
            let (tmp, mut w) = TempOutput::create(path)?;
            w.write_all(text.as_bytes())
                .and_then(|()| w.flush())
                .with_context(|| format!("could not write {}", path.display()))?;
            drop(w);
            if args.force {
                tmp.commit()?;
            } else if !tmp.commit_new()? {
                return Err(exists());
            }
            eprintln!("wrote {}", path.display());
            Ok(())
        }
    }
}

/// A TOML float that parses back to the same `f64` (always with a `.` or an exponent, so
/// TOML never reads it as an integer).
fn num(x: f64) -> String {
    let a = x.abs();
    if x != 0.0 && !(1e-4..1e4).contains(&a) { format!("{x:e}") } else { format!("{x:?}") }
}

fn point(p: [f64; 3]) -> String {
    format!("[{}, {}, {}]", num(p[0]), num(p[1]), num(p[2]))
}

fn per_leg(v: &PerLeg) -> String {
    match v {
        PerLeg::One(x) => num(*x),
        PerLeg::Each(xs) => format!("[{}]", xs.iter().map(|x| num(*x)).collect::<Vec<_>>().join(", ")),
    }
}

/// The annotated file. `name` goes into the `name` field.
pub(crate) fn platform_file(symmetric: bool, name: &str) -> String {
    let file = Platform::default_file();
    let platform = Platform::default();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# A Stewart platform for stewart-vib / stewart-sweep (README: \"The platform file\"), written by
# `stewart-sweep init{}`. Units are SI (m, kg, s, N); angles in degrees.
# Every field is read by stewart_vib::Platform::from_toml_str; unknown fields are errors.
#
# Frames: the base frame is fixed to the ground; the platform frame moves with the
# platform. At a pose (x, y, z, roll, pitch, yaw) the platform frame's origin sits at
# (x, y, z) in the base frame and its axes are R = Rz(yaw)·Ry(pitch)·Rx(roll).

# A name for reports and for the metadata of sweep files.
name = {:?}
",
        if symmetric { " --symmetric" } else { "" },
        name
    );
    s.push_str("[geometry]\n");
    if symmetric {
        let g = file.geometry.symmetric.expect("the default platform uses the symmetric generator");
        let _ = writeln!(
            s,
            "# The symmetric 6-6 generator (instead of explicit base_joints / platform_joints).
# Base joints lie on a circle in the base frame's z = 0 plane, platform joints on a circle
# in the platform frame's z = 0 plane. Base pair k (k = 0, 1, 2) sits at 120k° ± base_gap/2;
# leg 2k goes to the platform joint at 120k° − (60° − platform_gap/2), leg 2k+1 to
# 120k° + (60° − platform_gap/2). Angles from the x axis, counter-clockwise about z.
[geometry.symmetric]
base_radius = {}        # m, radius of the base joint circle
platform_radius = {}    # m, radius of the platform joint circle
base_gap_deg = {}      # degrees between the two joints of a base pair, in [0, 120)
platform_gap_deg = {}  # degrees between the two joints of a platform pair, in [0, 120)
",
            num(g.base_radius),
            num(g.platform_radius),
            num(g.base_gap_deg),
            num(g.platform_gap_deg)
        );
    } else {
        s.push_str(
            "# Explicit joints: leg i runs from base joint a_i to platform joint b_i (same order).
# Use either these two lists or a [geometry.symmetric] table, not both.
# base_joints: 6 points [x, y, z] in the base frame, m.
base_joints = [\n",
        );
        for a in platform.base_joints() {
            let _ = writeln!(s, "    {},", point([a.x, a.y, a.z]));
        }
        s.push_str("]\n# platform_joints: 6 points [x, y, z] in the platform frame, m.\nplatform_joints = [\n");
        for b in platform.platform_joints() {
            let _ = writeln!(s, "    {},", point([b.x, b.y, b.z]));
        }
        s.push_str("]\n\n");
    }
    let p = &file.payload;
    let _ = writeln!(
        s,
        "# The moving platform together with everything it carries (rigid body).
[payload]
mass = {}             # kg, > 0
com = {}  # centre of mass in the platform frame, m
# Inertia tensor about the centre of mass, in platform-frame axes, kg m²: symmetric,
# positive definite, principal moments obeying the triangle inequality I1 + I2 >= I3.
inertia = [{}, {}, {}]
",
        num(p.mass),
        point(p.com),
        point(p.inertia[0]),
        point(p.inertia[1]),
        point(p.inertia[2])
    );
    let l = &file.legs;
    let opt = |v: Option<f64>, what: &str| match v {
        Some(v) => format!("{what} = {}", num(v)),
        None => format!("# {what} = 0.0"),
    };
    let _ = writeln!(
        s,
        "# The legs: each an axial spring k and viscous dashpot delta between its joints, a
# universal joint at the base and a spherical joint at the platform. One number for all
# six legs, or a list of six (leg order as the joints). Damping proportional to stiffness
# (the same xi = delta/k on every leg, and free joints) is the paper's case, with a
# closed-form solution, min_eig and margin; otherwise the general 12x12 solver and
# Duffin's condition are used.
[legs]
stiffness = {}     # k, N/m, > 0 (leave out with [legs.actuator] below)
damping = {}       # delta, N s/m, >= 0 (here xi = delta/k = {} s)
# xi = 4.0e-3          # instead of damping: delta_i = xi * k_i at every pose, s
{}  # m, optional: shortest allowed leg (poses outside the stroke are unreachable)
{}  # m, optional: longest allowed leg
# force_max = 5.0e4    # N, optional, one number or six: the largest axial force an actuator holds
                       # (either sign); with [load], a pose whose leg forces exceed it is not reachable

# Optional: massive legs, two rigid bodies on each leg's axis (massless without this).
# `lower` turns with the leg about the base joint (a cylinder's housing), `upper` moves
# with the platform joint (rod and piston). Each field one number or a list of six.
# [legs.mass]
# lower = {{ mass = 0.1, com = 0.025, inertia = 2.146e-5 }}   # kg; m from the base joint; kg m² transverse, about its centre
# upper = {{ mass = 0.1, com = 0.025, inertia = 2.146e-5 }}   # kg; m from the platform joint; kg m²

# Optional: the stiffness from a double-acting cylinder's oil columns (instead of
# legs.stiffness; needs length_min and length_max): k(L) = beta (A1²/V1 + A2²/V2),
# V1 = V1_0 + A1 (L − length_min), V2 = V2_0 + A2 (length_max − L), in series with
# series_stiffness if given. Chamber 1 lengthens the leg.
# [legs.actuator]
# bulk_modulus = 1.5e9              # beta, Pa: the oil's bulk modulus (a gas spring: n·p)
# areas = [2.0e-3, 1.2e-3]          # A1, A2, m²
# dead_volumes = [2.0e-5, 2.0e-5]   # V1_0 at length_min, V2_0 at length_max, m³
# series_stiffness = 1.0e9          # k_s, N/m, optional (rod, mounts)

# Optional: joint stiffness and viscous friction, isotropic: a torque
# −stiffness·θ − damping·ω on the relative rotation of leg and base (universal joints: two
# bending axes) and of platform and leg (spherical joints: three axes). Each field one
# number or a list of six. Joint friction makes the damping non-proportional.
# [joints]
# base = {{ stiffness = 0.0, damping = 0.0 }}       # N m/rad, N m s/rad
# platform = {{ stiffness = 0.0, damping = 0.0 }}   # N m/rad, N m s/rad
",
        per_leg(l.stiffness.as_ref().expect("the default legs have a constant stiffness")),
        per_leg(l.damping.as_ref().expect("the default legs have a constant damping")),
        num(platform.legs().proportional_xi().unwrap_or(f64::NAN)),
        opt(l.length_min, "length_min"),
        opt(l.length_max, "length_max")
    );
    let h = file.home.unwrap_or(stewart_vib::HomeFile { position: [0.0; 3], rpy_deg: [0.0; 3] });
    let _ = write!(
        s,
        "# The home pose: axes not named in a sweep's --grid (or inspect's --pose) stay here.
[home]
position = {}   # x, y, z of the platform frame origin in the base frame, m
rpy_deg = {}    # roll, pitch, yaw, degrees: R = Rz(yaw)·Ry(pitch)·Rx(roll)

# Optional: a constant load (unloaded without this). The actuators hold the commanded leg
# lengths, so every pose is the equilibrium; each leg carries the axial force that holds the
# load (the load columns), and the load adds a geometric stiffness to K, which may make a
# pose unstable (the platform buckles). Joints stay at their rest angles; D is unchanged.
# [load]
# gravity = [0.0, 0.0, -9.81]   # m/s², base frame: on the payload and on the legs' bodies
# force = [0.0, 0.0, 0.0]       # N, base frame, constant in size and direction (a cutting force)
# point = [0.0, 0.0, 0.0]       # m, platform frame: where `force` acts (default: the payload's centre of mass)
# torque = [0.0, 0.0, 0.0]      # N m: must be zero. A constant torque in the base frame is not a
#                               # conservative load (its stiffness is skew, K would not be symmetric):
#                               # give a moment as `force` at a `point` off the centre of mass
",
        point(h.position),
        point(h.rpy_deg)
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_numbers_are_float_literals_that_round_trip() {
        for x in [0.0, 2.0, 0.05, 2.0e7, 8.0e4, 0.4924038765061041, -0.08682408883346517, 1e-9] {
            let t = num(x);
            // a TOML float literal needs a '.' or an exponent, else it is an integer
            assert!(t.contains('.') || t.contains('e'), "{t}");
            assert_eq!(t.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{t}");
        }
    }

    #[test]
    fn both_forms_parse_back_to_the_default_platform() {
        let d = Platform::default();
        for symmetric in [false, true] {
            let text = platform_file(symmetric, "default-6-6");
            let p = Platform::from_toml_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
            assert_eq!(p, d, "symmetric = {symmetric}");
            assert_eq!(text.lines().any(|l| l == "[geometry.symmetric]"), symmetric);
        }
        let p = Platform::from_toml_str(&platform_file(false, "hydraulic-6-6")).unwrap();
        assert_eq!(p.name(), "hydraulic-6-6");
    }

    /// Every optional table the file documents parses when uncommented as written: the leg
    /// bodies, the cylinder (its `legs.stiffness` then removed), the joints, and `xi` (with
    /// `legs.damping` removed), each carried into the platform.
    #[test]
    fn the_commented_options_parse_when_uncommented() {
        let text = platform_file(false, "options");
        // the lines from `from` to the first that starts with `last`, uncommented
        let uncomment = |text: &str, from: &str, last: &str| {
            let mut state = 0; // 0 before, 1 inside, 2 after
            let lines: Vec<String> = text
                .lines()
                .map(|line| {
                    if state == 0 && line == from {
                        state = 1;
                    }
                    if state != 1 {
                        return line.to_owned();
                    }
                    let l = line.strip_prefix("# ").unwrap_or(line).to_owned();
                    if l.starts_with(last) {
                        state = 2;
                    }
                    l
                })
                .collect();
            lines.join("\n")
        };
        let mass = uncomment(&text, "# [legs.mass]", "upper");
        let p = Platform::from_toml_str(&mass).unwrap_or_else(|e| panic!("{e}\n{mass}"));
        assert_eq!(p.legs().mass().unwrap().upper().inertia()[5], 2.146e-5);
        let joints = uncomment(&text, "# [joints]", "platform");
        let p = Platform::from_toml_str(&joints).unwrap_or_else(|e| panic!("{e}\n{joints}"));
        assert!(p.joints().is_free(), "the documented values are zeros");
        let actuator = uncomment(&text, "# [legs.actuator]", "series_stiffness")
            .lines()
            .filter(|l| !l.starts_with("stiffness = "))
            .collect::<Vec<_>>()
            .join("\n");
        let p = Platform::from_toml_str(&actuator).unwrap_or_else(|e| panic!("{e}\n{actuator}"));
        let a = p.legs().actuator().unwrap();
        assert_eq!((a.bulk_modulus(), a.areas(), a.series_stiffness()), (1.5e9, [2.0e-3, 1.2e-3], Some(1.0e9)));
        let xi: String = text
            .lines()
            .filter(|l| !l.starts_with("damping = "))
            .map(|l| if l.starts_with("# xi = ") { &l[2..] } else { l })
            .collect::<Vec<_>>()
            .join("\n");
        let p = Platform::from_toml_str(&xi).unwrap_or_else(|e| panic!("{e}\n{xi}"));
        assert_eq!(p.legs().xi(), Some(4.0e-3));
        let force_max: String = text
            .lines()
            .map(|l| if l.starts_with("# force_max = ") { &l[2..] } else { l })
            .collect::<Vec<_>>()
            .join("\n");
        let p = Platform::from_toml_str(&force_max).unwrap_or_else(|e| panic!("{e}\n{force_max}"));
        assert_eq!(p.legs().force_max(), Some(&[5.0e4; 6]));
        let load = uncomment(&text, "# [load]", "torque");
        let p = Platform::from_toml_str(&load).unwrap_or_else(|e| panic!("{e}\n{load}"));
        let l = p.load().expect("the [load] table");
        assert_eq!(
            (l.gravity(), l.force(), l.point()),
            (stewart_vib::Vec3::new(0.0, 0.0, -9.81), stewart_vib::Vec3::zeros(), Some(stewart_vib::Vec3::zeros()))
        );
        // the torque's explanation is comment lines of its own, not part of the table
        assert!(load.contains("\ntorque = [0.0, 0.0, 0.0]"), "{load}");
    }
}
