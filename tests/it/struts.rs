//! Real struts and joints against the same quantities computed another way: the legs'
//! inertia against the kinetic energy of their two bodies from positions and orientations
//! (finite differences along a twist), the joints' stiffness against the Hessian of the
//! joint and leg potential energy, their friction against the Rayleigh dissipation function,
//! the fluid `k(L)` against the force of the compressed chambers, the damping design against
//! Duffin's certificate, and the limits that must give the paper's model bit for bit.

use rand::RngExt;
use rand::rngs::StdRng;
use stewart_vib::nalgebra::{Rotation3, Vector3, Vector6};
use stewart_vib::{
    Actuator, Column, Evaluator, FrameChoice, Grid, Joint, Joints, LegBody, LegMass, Mat6, Platform, Pose,
    damped_general, duffin_certificate,
};

use crate::common::{assert_close, random_platform, random_pose, rng};

/// Six random values in `range`.
fn six(r: &mut StdRng, range: std::ops::Range<f64>) -> [f64; 6] {
    std::array::from_fn(|_| r.random_range(range.clone()))
}

/// Random leg bodies: kilograms, centres within the default stroke (0.55 m), inertias of a
/// few tens of g m².
pub(crate) fn random_leg_mass(r: &mut StdRng) -> LegMass {
    let lower = LegBody::new("lower", six(r, 0.5..5.0), six(r, 0.05..0.5), six(r, 0.005..0.08)).unwrap();
    let upper = LegBody::new("upper", six(r, 0.5..5.0), six(r, 0.05..0.5), six(r, 0.005..0.08)).unwrap();
    LegMass::new(lower, upper)
}

/// Random joints, large enough to matter next to legs of 2·10⁷ N/m and 8·10⁴ N s/m (a joint
/// term adds about `k_θ/L²` to a leg's transverse stiffness).
pub(crate) fn random_joints(r: &mut StdRng) -> Joints {
    Joints::new(
        Joint::new("joints.base", six(r, 1e5..3e6), six(r, 100.0..5e3)).unwrap(),
        Joint::new("joints.platform", six(r, 1e5..3e6), six(r, 100.0..5e3)).unwrap(),
    )
}

/// A random platform (default geometry, random payload and legs) with massive legs and
/// stiff, rubbing joints.
pub(crate) fn random_strut_platform(r: &mut StdRng) -> Platform {
    let p = random_platform(r, false);
    let legs = p.legs().with_mass(Some(random_leg_mass(r))).unwrap();
    let joints = random_joints(r);
    p.with_legs(legs).unwrap().with_joints(joints).unwrap()
}

/// The pose after the finite base-frame displacement `s = (ω; v)`: every platform point
/// `x → Rot(ω) x + v` (first-order equal to the screw exponential).
fn moved(pose: &Pose, s: &Vector6<f64>) -> Pose {
    let rot = Rotation3::new(Vector3::new(s[0], s[1], s[2]));
    Pose { position: rot * pose.position + Vector3::new(s[3], s[4], s[5]), rotation: rot * pose.rotation }
}

/// Leg `i` at a pose: its unit vector, its length, and the platform joint (base frame).
fn leg(p: &Platform, pose: &Pose, i: usize) -> (Vector3<f64>, f64, Vector3<f64>) {
    let b = pose.transform_point(&p.platform_joints()[i]);
    let d = b - p.base_joints()[i];
    (d / d.norm(), d.norm(), b)
}

/// The leg's orientation relative to `u0`: the rotation about the base joint that takes
/// `u0` to `u` without spin (what a universal joint allows, to first order), its angle
/// by `atan2` (an `acos` of the cosine loses half the digits of a small angle).
fn leg_rotation(u0: &Vector3<f64>, u: &Vector3<f64>) -> Rotation3<f64> {
    let axis = u0.cross(u);
    let s = axis.norm();
    if s == 0.0 { Rotation3::identity() } else { Rotation3::new(axis * (s.atan2(u0.dot(u)) / s)) }
}

/// The rotation vector of `r` (`log`), accurate for small angles: the axis from the
/// skew-symmetric part, the angle by `atan2`.
fn log(r: &Rotation3<f64>) -> Vector3<f64> {
    let m = r.matrix();
    let v = Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]) * 0.5;
    let s = v.norm();
    if s == 0.0 { v } else { v * (s.atan2((m.trace() - 1.0) / 2.0) / s) }
}

/// The angular velocity of `rot(t)` at `t = 0` (`rot(0) = I`) by central differences.
fn angular_velocity(plus: &Rotation3<f64>, minus: &Rotation3<f64>, h: f64) -> Vector3<f64> {
    log(&(plus * minus.inverse())) / (2.0 * h)
}

/// The kinetic energy of the legs' bodies moving with the twist `s` (base frame), from their
/// positions and orientations at `pose ± h s` (central differences).
fn leg_kinetic_energy(p: &Platform, mass: &LegMass, pose: &Pose, s: &Vector6<f64>) -> f64 {
    let h = 1e-6;
    let (plus, minus) = (moved(pose, &(s * h)), moved(pose, &(-s * h)));
    let mut t = 0.0;
    for i in 0..6 {
        let a = p.base_joints()[i];
        let (u0, _, _) = leg(p, pose, i);
        let (up, _, bp) = leg(p, &plus, i);
        let (um, _, bm) = leg(p, &minus, i);
        let omega = angular_velocity(&leg_rotation(&u0, &up), &leg_rotation(&u0, &um), h);
        let (lo, hi) = (mass.lower(), mass.upper());
        let c1 = |u: &Vector3<f64>| a + u * lo.com()[i];
        let c2 = |b: &Vector3<f64>, u: &Vector3<f64>| b - u * hi.com()[i];
        let v1 = (c1(&up) - c1(&um)) / (2.0 * h);
        let v2 = (c2(&bp, &up) - c2(&bm, &um)) / (2.0 * h);
        // both bodies turn with the leg; their transverse inertia about their centres (the
        // axial one meets no spin)
        let transverse = omega.norm_squared() - omega.dot(&u0).powi(2);
        t += 0.5 * lo.mass()[i] * v1.norm_squared() + 0.5 * hi.mass()[i] * v2.norm_squared();
        t += 0.5 * (lo.inertia()[i] + hi.inertia()[i]) * transverse;
    }
    t
}

#[test]
fn massive_legs_add_the_kinetic_energy_of_their_bodies_to_n() {
    let mut r = rng(130);
    for _ in 0..12 {
        let p = random_strut_platform(&mut r);
        let mass = *p.legs().mass().unwrap();
        let pose = random_pose(&mut r);
        let payload_only = p.payload().inertia_base(&pose);
        let n_legs = p.inertia_base(&pose).unwrap() - payload_only;
        for _ in 0..6 {
            let s = Vector6::from_fn(|_, _| r.random_range(-1.0..1.0));
            let t = leg_kinetic_energy(&p, &mass, &pose, &s);
            assert_close(0.5 * (s.transpose() * n_legs * s)[0], t, 1e-7, 1e-6, "legs' kinetic energy");
        }
        // and N as a whole, in another frame
        let m = p.matrices(&pose, FrameChoice::Com).unwrap();
        let y = m.frame.twist_to_base();
        assert!((y.transpose() * p.inertia_base(&pose).unwrap() * y - m.inertia).norm() < 1e-9 * m.inertia.norm());
    }
}

/// The potential energy of legs and joints at the displaced pose `pose + s`, all unstressed
/// at `pose`: `½kᵢ(Lᵢ − Lᵢ⁰)²`, `½k_b θ_b²` with θ_b the leg's rotation from its direction at
/// `pose`, `½k_p |θ_p|²` with θ_p the rotation of the platform relative to the leg.
fn potential_energy(p: &Platform, pose: &Pose, k_leg: &[f64; 6], s: &Vector6<f64>) -> f64 {
    let at = moved(pose, s);
    let platform_rotation = Rotation3::new(Vector3::new(s[0], s[1], s[2]));
    let j = p.joints();
    (0..6)
        .map(|i| {
            let (u0, l0, _) = leg(p, pose, i);
            let (u, l, _) = leg(p, &at, i);
            let q = leg_rotation(&u0, &u);
            let theta_b = log(&q).norm_squared();
            let theta_p = log(&(q.inverse() * platform_rotation)).norm_squared();
            0.5 * k_leg[i] * (l - l0).powi(2)
                + 0.5 * j.base().stiffness()[i] * theta_b
                + 0.5 * j.platform().stiffness()[i] * theta_p
        })
        .sum()
}

/// `∂²f/∂sᵢ∂sⱼ` at 0 by central differences.
fn hessian(f: impl Fn(&Vector6<f64>) -> f64, h: f64) -> Mat6 {
    Mat6::from_fn(|i, j| {
        let e = |k: usize, x: f64| Vector6::from_fn(|r, _| if r == k { x } else { 0.0 });
        let (ei, ej) = (e(i, h), e(j, h));
        (f(&(ei + ej)) - f(&(ei - ej)) - f(&(ej - ei)) + f(&(-ei - ej))) / (4.0 * h * h)
    })
}

#[test]
fn joint_and_leg_stiffness_is_the_hessian_of_their_potential_energy() {
    let mut r = rng(131);
    for _ in 0..6 {
        let p = random_strut_platform(&mut r);
        let pose = random_pose(&mut r);
        let k = p.stiffness_base(&pose).unwrap();
        let k_leg = p.matrices(&pose, FrameChoice::Base).unwrap().leg_stiffness;
        let fd = hessian(|s| potential_energy(&p, &pose, &k_leg, s), 1e-5);
        // each entry to 1e-5 of the matrix's scale (the finite difference's truncation)
        assert!((fd - k).abs().max() < 1e-5 * k.abs().max(), "FD Hessian\n{fd}\nK\n{k}");
        // the joints' part alone is resolved too: without it the difference is far larger
        let legs_only = p.clone().with_joints(Joints::default()).unwrap().stiffness_base(&pose).unwrap();
        assert!((fd - legs_only).abs().max() > 1e2 * (fd - k).abs().max(), "the joint terms are not tested");
    }
}

/// The Rayleigh dissipation function of legs and joints moving with the twist `s`:
/// `½δᵢL̇ᵢ²`, `½c_b|Ω|²` (the leg's angular velocity), `½c_p|ω − Ω|²` (the platform's
/// relative to the leg's), each rate from positions and orientations at `pose ± h s`.
fn dissipation(p: &Platform, pose: &Pose, delta: &[f64; 6], s: &Vector6<f64>) -> f64 {
    let h = 1e-6;
    let (plus, minus) = (moved(pose, &(s * h)), moved(pose, &(-s * h)));
    let rp = Rotation3::new(Vector3::new(s[0], s[1], s[2]) * h);
    let j = p.joints();
    (0..6)
        .map(|i| {
            let (u0, _, _) = leg(p, pose, i);
            let (up, lp, _) = leg(p, &plus, i);
            let (um, lm, _) = leg(p, &minus, i);
            let rate = (lp - lm) / (2.0 * h);
            let (qp, qm) = (leg_rotation(&u0, &up), leg_rotation(&u0, &um));
            let omega_leg = angular_velocity(&qp, &qm, h);
            let omega_rel = log(&((qp.inverse() * rp) * (qm.inverse() * rp.inverse()).inverse())) / (2.0 * h);
            0.5 * delta[i] * rate * rate
                + 0.5 * j.base().damping()[i] * omega_leg.norm_squared()
                + 0.5 * j.platform().damping()[i] * omega_rel.norm_squared()
        })
        .sum()
}

#[test]
fn joint_friction_and_leg_damping_give_the_rayleigh_dissipation_function() {
    let mut r = rng(132);
    for _ in 0..6 {
        let p = random_strut_platform(&mut r);
        let pose = random_pose(&mut r);
        let d = p.damping_base(&pose).unwrap();
        let delta = p.matrices(&pose, FrameChoice::Base).unwrap().leg_damping;
        let legs_only = p.clone().with_joints(Joints::default()).unwrap().damping_base(&pose).unwrap();
        for _ in 0..6 {
            let s = Vector6::from_fn(|_, _| r.random_range(-1.0..1.0));
            let q = 0.5 * (s.transpose() * d * s)[0];
            assert_close(q, dissipation(&p, &pose, &delta, &s), 1e-7, 1e-6, "Rayleigh dissipation");
            let without = 0.5 * (s.transpose() * legs_only * s)[0];
            assert!((q - without).abs() > 1e-4 * q, "the joints' friction is not tested: {q} vs {without}");
        }
    }
}

/// A cylinder with random areas and volumes, on the default stroke.
fn random_actuator(r: &mut StdRng, series: bool) -> Actuator {
    Actuator::new(
        r.random_range(0.8e9..1.8e9),
        [r.random_range(1e-3..4e-3), r.random_range(0.5e-3..3e-3)],
        [r.random_range(5e-6..5e-5), r.random_range(5e-6..5e-5)],
        series.then(|| r.random_range(2e8..2e9)),
    )
    .unwrap()
}

/// The leg force of the cylinder with both chambers closed at length `l0`, at length `l`:
/// `F = p₁A₁ − p₂A₂`, each pressure from the compression of its oil (`dp = −β dV/V`, so
/// `p = p₀ − β ln(V/V₀)`).
fn fluid_force(a: &Actuator, l0: f64, l: f64, lo: f64, hi: f64) -> f64 {
    let [a1, a2] = a.areas();
    let [v10, v20] = a.volumes(l0, lo, hi);
    let [v1, v2] = a.volumes(l, lo, hi);
    let beta = a.bulk_modulus();
    let p1 = 1e7 - beta * (v1 / v10).ln();
    let p2 = 1e7 - beta * (v2 / v20).ln();
    p1 * a1 - p2 * a2
}

#[test]
fn fluid_stiffness_is_the_derivative_of_the_chambers_force() {
    let mut r = rng(133);
    let (lo, hi) = (0.55, 0.85);
    for _ in 0..20 {
        let fluid = random_actuator(&mut r, false);
        let l0 = r.random_range(lo..hi);
        let h = 1e-7;
        let fd = -(fluid_force(&fluid, l0, l0 + h, lo, hi) - fluid_force(&fluid, l0, l0 - h, lo, hi)) / (2.0 * h);
        assert_close(fluid.stiffness(l0, lo, hi), fd, 1e-6, 1.0, "k(L) of the fluid columns");
        // in series with a structure: the extension `x` splits into the fluid's and the
        // structure's, with the same force in both (solved by Newton); k = dF/dx
        let ks = r.random_range(2e8..2e9);
        let series = Actuator::new(fluid.bulk_modulus(), fluid.areas(), fluid.dead_volumes(), Some(ks)).unwrap();
        let f0 = fluid_force(&fluid, l0, l0, lo, hi);
        let force_at = |x: f64| {
            // the fluid's extension y: the force change of the fluid, −(F(y) − F(0)), equals
            // the structure's, ks (x − y)
            let mut y = 0.0;
            for _ in 0..50 {
                let g = -(fluid_force(&fluid, l0, l0 + y, lo, hi) - f0) - ks * (x - y);
                let dg = fluid.stiffness(l0 + y, lo, hi) + ks;
                y -= g / dg;
            }
            ks * (x - y)
        };
        let fd_series = (force_at(1e-7) - force_at(-1e-7)) / 2e-7;
        assert_close(series.stiffness(l0, lo, hi), fd_series, 1e-6, 1.0, "series stiffness");
        assert!(series.stiffness(l0, lo, hi) < fluid.stiffness(l0, lo, hi).min(ks));
    }
}

#[test]
fn k_of_l_is_carried_into_k_and_the_legs_columns() {
    let mut r = rng(134);
    let d = Platform::default();
    let actuator = random_actuator(&mut r, true);
    let legs = d.legs().with_actuator(actuator).unwrap().with_xi(0.004).unwrap();
    let p = d.clone().with_legs(legs).unwrap();
    assert!(p.legs().stiffness().is_none() && p.proportional_xi() == Some(0.004));
    for _ in 0..10 {
        let pose = random_pose(&mut r);
        let m = p.matrices(&pose, FrameChoice::Base).unwrap();
        let k: [f64; 6] = std::array::from_fn(|i| actuator.stiffness(m.legs.lengths[i], 0.55, 0.85));
        assert_eq!(m.leg_stiffness, k);
        // K is the constant-stiffness K of these k's at this pose; D = ξK
        let fixed = d.clone().with_legs(d.legs().with_stiffness(k).unwrap().with_xi(0.004).unwrap()).unwrap();
        let kf = fixed.stiffness_base(&pose).unwrap();
        assert!((m.stiffness - kf).abs().max() <= 1e-12 * kf.abs().max());
        assert!((m.damping - m.stiffness * 0.004).abs().max() <= 1e-12 * m.damping.abs().max());
    }
    // the k columns of a sweep hold k(L) at each reachable pose, and null where unreachable
    let grid = Grid::parse("x=-0.2:0.2:5,z=0.5:0.8:4", p.home()).unwrap();
    let columns: Vec<Column> = Column::all();
    let e = Evaluator::new(p.clone(), FrameChoice::Com, &columns);
    let mut rows = Vec::new();
    e.evaluate_ids(&grid, 0..grid.pose_count(), &mut rows).unwrap();
    let k1 = Column::named("k1_n_per_m").unwrap();
    assert!(rows.iter().any(|r| !r.reachable), "the grid must leave the stroke somewhere");
    for row in &rows {
        let want = row.reachable.then(|| actuator.stiffness(row.leg_lengths[0], 0.55, 0.85));
        assert_eq!(row.value(k1), stewart_vib::Value::Float64(want), "pose {}", row.pose_id);
    }
}

#[test]
fn the_damping_design_is_the_threshold_of_duffins_certificate() {
    let mut r = rng(135);
    for case in 0..8 {
        let p = if case % 2 == 0 { random_strut_platform(&mut r) } else { random_platform(&mut r, false) };
        let pose = random_pose(&mut r);
        let a = p.analyze(&pose, FrameChoice::Com).unwrap();
        let s = a.damping_scale_req().unwrap().unwrap();
        assert!(s > 0.0, "{s}");
        let joints = a.damping - a.damping_legs;
        let certified = |scale: f64| {
            let d = a.damping_legs * scale + joints;
            let sol = damped_general(&a.stiffness, &d, &a.inertia).unwrap();
            duffin_certificate(&a.stiffness, &d, &a.inertia, &sol.modes)
        };
        assert!(certified(s * (1.0 + 1e-6)), "case {case}: not over-damped just above s = {s}");
        assert!(!certified(s * (1.0 - 1e-6)), "case {case}: over-damped just below s = {s}");
    }
}

#[test]
fn the_damping_design_at_proportional_damping_is_xi_req_over_xi() {
    let mut r = rng(136);
    for _ in 0..10 {
        let p = random_platform(&mut r, true);
        let xi = p.proportional_xi().unwrap();
        let pose = random_pose(&mut r);
        let a = p.analyze(&pose, FrameChoice::Com).unwrap();
        let s = a.damping_scale_req().unwrap().unwrap();
        assert_close(s, a.overdamping.xi_req_s.unwrap() / xi, 1e-9, 1.0, "damping_scale_req vs xi_req/xi");
    }
}

/// Zero leg masses and zero joint terms are the paper's model: the same bits in the
/// analysis and in a sweep's rows (the fast kernel serves both).
#[test]
fn zero_leg_mass_and_free_joints_are_the_papers_model_bit_for_bit() {
    let d = Platform::default();
    let zero = LegBody::new("lower", [0.0; 6], [0.1; 6], [0.0; 6]).unwrap();
    let legs = d.legs().with_mass(Some(LegMass::new(zero, zero))).unwrap();
    let z = Joint::new("joints.base", [0.0; 6], [0.0; 6]).unwrap();
    let p = d.clone().with_legs(legs).unwrap().with_joints(Joints::new(z, z)).unwrap();
    assert!(p.is_ideal());
    let mut r = rng(137);
    for _ in 0..10 {
        let pose = random_pose(&mut r);
        let (a, b) = (d.analyze(&pose, FrameChoice::Com).unwrap(), p.analyze(&pose, FrameChoice::Com).unwrap());
        assert_eq!((a.stiffness, a.damping, a.inertia), (b.stiffness, b.damping, b.inertia));
        assert_eq!(a.modes.mu_squared, b.modes.mu_squared);
        assert_eq!(a.damped.eigenvalues, b.damped.eigenvalues);
    }
    let grid = Grid::parse("x=-0.1:0.1:9,y=-0.1:0.1:9,yaw=-10:10:5", d.home()).unwrap();
    let rows = |p: &Platform| {
        let mut out = Vec::new();
        Evaluator::new(p.clone(), FrameChoice::Com, &Column::all()[..17])
            .evaluate_ids(&grid, 0..405, &mut out)
            .unwrap();
        out
    };
    assert_eq!(rows(&d), rows(&p));
}

/// The published modal table of Dehaeze's stewart-simscape nano-hexapod (massive struts,
/// 1 kg top platform), reproduced from the README's example file.
#[test]
fn the_nano_hexapod_has_its_published_modes() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/nano-hexapod.toml");
    let p = Platform::from_path(path).unwrap();
    let a = p.analyze(p.home(), FrameChoice::Com).unwrap();
    let published = [780.6, 780.6, 903.9, 1061.4, 1061.4, 1269.6];
    for (f, want) in a.modes.frequencies_hz().iter().zip(published) {
        assert!((f - want).abs() <= 1e-3 * want, "{f} Hz vs published {want} Hz");
    }
    // without the struts' mass, the paper's model is up to 35 % high
    let massless = p.clone().with_legs(p.legs().with_mass(None).unwrap()).unwrap();
    let f = massless.analyze(p.home(), FrameChoice::Com).unwrap().modes.frequencies_hz();
    assert!(f[5] > 1.3 * published[5], "{f:?}");
}
