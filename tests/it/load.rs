//! The loaded platform against the same quantities computed another way: the stiffness
//! against the finite-difference Hessian of the total potential energy (leg springs with the
//! rest lengths the statics give them, gravity on every body, the force at its point), the
//! statics against the gradient of that energy, a closed form of the symmetric platform, the
//! damping threshold against a σ scan of Duffin's condition, and the limits (a zero load is
//! today's model bit for bit; a vanishing load tends to it).

use rand::RngExt;
use rand::rngs::StdRng;
use stewart_vib::nalgebra::{Rotation3, Vector3, Vector6};
use stewart_vib::{Column, Evaluator, FrameChoice, Grid, Legs, Load, Mat6, Platform, Pose, Summary, Value};

use crate::common::{random_payload, random_pose, rng};
use crate::struts::random_leg_mass;

/// The default geometry with every joint moved by up to 3 cm (no symmetry left), a random
/// payload and soft legs (`k` in `k_range`, N/m) with proportional damping.
pub(crate) fn random_loaded_platform(r: &mut StdRng, k_range: std::ops::Range<f64>, massive: bool) -> Platform {
    let d = Platform::default();
    let jiggle = |r: &mut StdRng, p: &Vector3<f64>| {
        p + Vector3::new(r.random_range(-0.03..0.03), r.random_range(-0.03..0.03), r.random_range(-0.01..0.01))
    };
    let a = d.base_joints().map(|p| jiggle(r, &p));
    let b = d.platform_joints().map(|p| jiggle(r, &p));
    let k: [f64; 6] = std::array::from_fn(|_| r.random_range(k_range.clone()));
    let xi = r.random_range(0.002..0.02);
    let legs = Legs::new(k, k.map(|k| k * xi), None, None).unwrap();
    let legs = if massive { legs.with_mass(Some(random_leg_mass(r))).unwrap() } else { legs };
    let p = Platform::new("loaded", a, b, random_payload(r), legs, *d.home()).unwrap();
    let dir = Vector3::new(r.random_range(-0.3..0.3), r.random_range(-0.3..0.3), -1.0).normalize();
    let mg = p.payload().mass() * 9.81;
    let force = Vector3::new(r.random_range(-1.0..1.0), r.random_range(-1.0..1.0), r.random_range(-1.0..1.0)) * mg;
    let point = Vector3::new(r.random_range(-0.2..0.2), r.random_range(-0.2..0.2), r.random_range(-0.3..0.1));
    p.with_load(Some(Load::new(dir * 9.81, force, Some(point)).unwrap()))
}

/// The pose after the displacement `s = (θ; t)`: every platform point `x → Rot(θ) x + t`.
fn moved(pose: &Pose, s: &Vector6<f64>) -> Pose {
    let rot = Rotation3::new(Vector3::new(s[0], s[1], s[2]));
    Pose { position: rot * pose.position + Vector3::new(s[3], s[4], s[5]), rotation: rot * pose.rotation }
}

/// The total potential energy at `pose` displaced by `s`, from the geometry alone: leg
/// springs of stiffness `k` and rest lengths `rest`, gravity on the payload at its centre of
/// mass and on the legs' two bodies (the lower centre at `a + r₁u`, the upper at `b − r₂u`),
/// and `−F·x` of the force at its point.
fn potential(p: &Platform, pose: &Pose, k: &[f64; 6], rest: &[f64; 6], s: &Vector6<f64>) -> f64 {
    let q = moved(pose, s);
    let load = p.load().unwrap();
    let g = load.gravity();
    let mut v = 0.0;
    for i in 0..6 {
        let a = p.base_joints()[i];
        let b = q.transform_point(&p.platform_joints()[i]);
        let l = (b - a).norm();
        v += 0.5 * k[i] * (l - rest[i]).powi(2);
        if let Some(m) = p.legs().mass() {
            let u = (b - a) / l;
            let (lo, up) = (m.lower(), m.upper());
            v -= lo.mass()[i] * g.dot(&(a + u * lo.com()[i]));
            v -= up.mass()[i] * g.dot(&(b - u * up.com()[i]));
        }
    }
    let com = p.payload().com();
    v -= p.payload().mass() * g.dot(&q.transform_point(&com));
    v -= load.force().dot(&q.transform_point(&load.point().unwrap_or(com)));
    v
}

/// Central finite differences: gradient and Hessian of `f` at 0 with steps `h`.
fn gradient_and_hessian(f: impl Fn(&Vector6<f64>) -> f64, h: f64) -> (Vector6<f64>, Mat6) {
    let e = |i: usize| Vector6::from_fn(|r, _| if r == i { h } else { 0.0 });
    let grad = Vector6::from_fn(|i, _| (f(&e(i)) - f(&-e(i))) / (2.0 * h));
    let hess = Mat6::from_fn(|i, j| {
        let (a, b) = (e(i), e(j));
        (f(&(a + b)) - f(&(a - b)) - f(&(b - a)) + f(&(-a - b))) / (4.0 * h * h)
    });
    (grad, hess)
}

/// Rest lengths for the statics' leg forces: a spring carrying `T` (compression positive)
/// is `T/k` shorter than at rest.
fn rest_lengths(p: &Platform, pose: &Pose, forces: &[f64; 6]) -> ([f64; 6], [f64; 6]) {
    let k = *p.legs().stiffness().unwrap();
    let l = p.legs_at(pose).lengths;
    (k, std::array::from_fn(|i| l[i] + forces[i] / k[i]))
}

#[test]
fn the_loaded_stiffness_is_the_hessian_of_the_total_potential() {
    let mut r = rng(25);
    let mut resolved = 0;
    for case in 0..24 {
        let massive = case % 2 == 1;
        let p = random_loaded_platform(&mut r, 3e3..3e4, massive);
        let pose = random_pose(&mut r);
        let a = p.analyze(&pose, FrameChoice::Base).unwrap();
        let forces = a.leg_forces.expect("the legs hold the load");
        let (k, rest) = rest_lengths(&p, &pose, &forces);
        let (grad, hess) = gradient_and_hessian(|s| potential(&p, &pose, &k, &rest, s), 1e-5);
        // the statics: the pose is an equilibrium (each force term is of the size m g, m g L)
        let scale = p.payload().mass() * 9.81 + forces.iter().map(|f| f.abs()).sum::<f64>();
        assert!(grad.norm() < 1e-6 * scale, "case {case}: gradient {grad:?} (scale {scale})");
        let kg = a.geometric_stiffness.unwrap();
        let err = (hess - a.stiffness).norm();
        assert!(err < 1e-5 * a.stiffness.norm(), "case {case}: |H − K| = {err:e}, |K| = {:e}", a.stiffness.norm());
        // resolved: the load's part is far above the difference
        assert!(err < 1e-3 * kg.norm(), "case {case}: |H − K| = {err:e}, |K_g| = {:e}", kg.norm());
        if kg.norm() > 1e-2 * a.stiffness.norm() {
            resolved += 1;
        }
        // symmetric, and a frame change is the congruence of the base frame's matrix
        assert!((a.stiffness - a.stiffness.transpose()).norm() <= 1e-12 * a.stiffness.norm());
        let com = p.analyze(&pose, FrameChoice::Com).unwrap();
        let x = com.frame.twist_to_base();
        assert!((x.transpose() * a.stiffness * x - com.stiffness).norm() <= 1e-9 * a.stiffness.norm());
    }
    assert!(resolved >= 12, "only {resolved} cases where the load's stiffness is above 1 % of K");
}

/// Leg forces balance the load's wrench, and the loaded stiffness is `K_elastic + K_g`.
#[test]
fn the_leg_forces_balance_the_load() {
    let mut r = rng(7);
    for case in 0..20 {
        let p = random_loaded_platform(&mut r, 1e6..3e7, case % 3 == 0);
        let pose = random_pose(&mut r);
        let forces = p.leg_forces(&pose).unwrap().unwrap();
        let legs = p.legs_at(&pose);
        let load = p.load().unwrap();
        let g = load.gravity();
        let mut wrench = Vector6::zeros();
        let mut add = |x: Vector3<f64>, f: Vector3<f64>| {
            let m = x.cross(&f);
            wrench += Vector6::new(m.x, m.y, m.z, f.x, f.y, f.z);
        };
        let com = p.payload().com();
        add(pose.transform_point(&com), g * p.payload().mass());
        add(pose.transform_point(&load.point().unwrap_or(com)), load.force());
        // a leg's weight on its platform joint, by moments about its base joint: the body's
        // weight W at distance r along u from a needs the transverse force (r/L) P⊥ W at b
        if let Some(m) = p.legs().mass() {
            for i in 0..6 {
                let (a, b, l) = (legs.base_joints[i], legs.platform_joints[i], legs.lengths[i]);
                let u = (b - a) / l;
                let perp = |w: Vector3<f64>| w - u * u.dot(&w);
                let (lo, up) = (m.lower(), m.upper());
                // the lower body hangs on both joints; the upper one's weight all reaches b,
                // less what its offset r₂ towards a puts on the base joint
                let on_b = perp(g * lo.mass()[i]) * (lo.com()[i] / l) + g * up.mass()[i]
                    - perp(g * up.mass()[i]) * (up.com()[i] / l);
                add(b, on_b);
            }
        }
        let held = legs.wrenches * Vector6::from_fn(|i, _| forces[i]);
        let err = (held + wrench).norm();
        assert!(err <= 1e-9 * wrench.norm(), "case {case}: Σ Tᵢwᵢ + G = {err:e}");
        let a = p.analyze(&pose, FrameChoice::Base).unwrap();
        let k = p.legs().stiffness().unwrap();
        let elastic = legs.weighted_gram(k);
        assert!((a.stiffness - elastic - a.geometric_stiffness.unwrap()).norm() <= 1e-9 * a.stiffness.norm());
    }
}

/// The symmetric platform, level and centred, under its own weight through the axis: every
/// leg carries `T = m g / (6 u_z)`, and the translational block of `K_g` is
/// `−(T/L) Σ (I − uᵢuᵢᵀ) = −(T/L) diag(3(1 + u_z²), 3(1 + u_z²), 6(1 − u_z²))` (by the
/// three-fold symmetry `Σ uₓ² = Σ u_y² = 3(1 − u_z²)` and the cross terms vanish).
#[test]
fn the_symmetric_platform_under_its_weight_has_a_closed_form() {
    let d = Platform::default();
    let p = d.clone().with_load(Some(Load::new(Vector3::new(0.0, 0.0, -9.81), Vector3::zeros(), None).unwrap()));
    let home = *p.home();
    let legs = p.legs_at(&home);
    let uz = legs.wrenches[(5, 0)];
    let l = legs.lengths[0];
    let m = p.payload().mass();
    let t = m * 9.81 / (6.0 * uz);
    let a = p.analyze(&home, FrameChoice::Base).unwrap();
    for f in a.leg_forces.unwrap() {
        assert!((f - t).abs() <= 1e-12 * t, "{f} vs {t}");
    }
    let kg = a.geometric_stiffness.unwrap();
    let want = [3.0 * (1.0 + uz * uz), 3.0 * (1.0 + uz * uz), 6.0 * (1.0 - uz * uz)].map(|x| -t / l * x);
    for i in 0..3 {
        for j in 0..3 {
            let w = if i == j { want[i] } else { 0.0 };
            assert!((kg[(3 + i, 3 + j)] - w).abs() <= 1e-9 * t / l, "K_g[{i}][{j}] = {} vs {w}", kg[(3 + i, 3 + j)]);
        }
    }
    // the weight lowers the lateral frequencies: the stiff legs of 2·10⁷ N/m barely notice
    let unloaded = d.analyze(&home, FrameChoice::Base).unwrap();
    assert!(a.modes.mu_min() < unloaded.modes.mu_min());
    assert!(a.stable == Some(true) && unloaded.stable.is_none());
}

/// A platform stable without its load buckles under it: `stable` false, a positive real
/// eigenvalue (the divergence), the analysis columns null (never NaN), `decay_min_per_s`
/// negative, and the summary counts it.
#[test]
fn soft_legs_buckle_under_a_heavy_payload() {
    let d = Platform::default();
    let legs = d.legs().with_stiffness([2e4; 6]).unwrap().with_damping([400.0; 6]).unwrap();
    let inertia = stewart_vib::Mat3::from_diagonal(&Vector3::new(40.0, 40.0, 60.0));
    let heavy = stewart_vib::Payload::new(500.0, Vector3::new(0.0, 0.0, 0.25), inertia).unwrap();
    let free = d.with_legs(legs).unwrap().with_payload(heavy).unwrap();
    let gravity = Load::new(Vector3::new(0.0, 0.0, -9.81), Vector3::zeros(), None).unwrap();
    let loaded = free.clone().with_load(Some(gravity));
    let home = *free.home();
    assert_eq!(loaded.analyze(&home, FrameChoice::Com).unwrap().stable, Some(true), "stands at home");
    let tilted = Pose::from_xyz_rpy_deg(0.0, 0.0, 0.6, 20.0, 0.0, 0.0);
    let a0 = free.analyze(&tilted, FrameChoice::Com).unwrap();
    assert!(a0.modes.mu_squared[0] > 0.0 && !a0.singular, "stable without the load");
    let a = loaded.analyze(&tilted, FrameChoice::Com).unwrap();
    assert_eq!(a.stable, Some(false));
    let max_re = a.damped.eigenvalues.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    let divergent = a.damped.eigenvalues.iter().find(|l| l.re == max_re).unwrap();
    assert!(max_re > 0.0 && divergent.im == 0.0, "a positive real eigenvalue: {:?}", a.damped.eigenvalues);
    // K indefinite: its least eigenvalue in any frame is negative (Sylvester)
    let kmin = a.stiffness.symmetric_eigenvalues().min();
    assert!(kmin < 0.0, "{kmin}");
    // the divergence rate solves det(λ²N + λD + K) = 0 for a real λ > 0
    let q = a.inertia * (max_re * max_re) + a.damping * max_re + a.stiffness;
    let s = q.symmetric_eigenvalues().abs().min();
    assert!(s <= 1e-8 * q.norm(), "λ = {max_re} is not a root: smallest |eig| {s:e}");
    // the rows: nulls, never NaN, over a grid that has stable and unstable poses
    let grid = Grid::parse("z=0.55:0.7:7,roll=-20:20:9", &home).unwrap();
    let cols = stewart_vib::default_columns(&loaded);
    let ev = Evaluator::new(loaded.clone(), FrameChoice::Com, &cols);
    let mut rows = Vec::new();
    ev.evaluate_ids(&grid, grid.ids(), &mut rows).unwrap();
    let mut summary = Summary::default();
    summary.add_all(&rows);
    let (mut stable, mut unstable) = (0, 0);
    for row in rows.iter().filter(|r| r.reachable) {
        for &c in &cols {
            if let Value::Float64(Some(v)) = row.value(c) {
                assert!(!v.is_nan(), "{} is NaN at pose {}", c.name(), row.pose_id);
            }
        }
        match row.value(Column::STABLE) {
            Value::Boolean(Some(true)) => stable += 1,
            Value::Boolean(Some(false)) => {
                unstable += 1;
                assert_eq!(row.value(Column::F_MIN), Value::Float64(None));
                assert_eq!(row.value(Column::XI_REQ), Value::Float64(None));
                assert_eq!(row.value(Column::OVERDAMPED), Value::Boolean(Some(false)));
                assert!(matches!(row.value(Column::DECAY_MIN), Value::Float64(Some(x)) if x < 0.0));
            }
            other => panic!("stable is {other:?}"),
        }
    }
    assert!(stable > 0 && unstable > 0, "{stable} stable, {unstable} unstable");
    assert_eq!(summary.unstable, unstable);
    let report = summary.report(&stewart_vib::DampingBasis::of(&loaded), None);
    assert!(report.contains(&format!("{unstable} reachable poses are unstable under the load")), "{report}");
}

/// A `[load]` of zero gives the unloaded model's numbers bit for bit; a vanishing load tends
/// to them continuously (the differences shrink with the load).
#[test]
fn a_zero_load_is_the_unloaded_model_and_a_small_one_is_close() {
    let mut r = rng(3);
    for case in 0..8 {
        let p = random_loaded_platform(&mut r, 1e5..1e6, case % 2 == 0);
        let full = p.load().copied().unwrap();
        let unloaded = p.clone().with_load(None);
        let zero = p.clone().with_load(Some(Load::new(Vector3::zeros(), Vector3::zeros(), full.point()).unwrap()));
        let pose = random_pose(&mut r);
        let (a0, az) =
            (unloaded.analyze(&pose, FrameChoice::Com).unwrap(), zero.analyze(&pose, FrameChoice::Com).unwrap());
        assert_eq!(a0.stiffness, az.stiffness);
        assert_eq!(a0.damped, az.damped);
        assert_eq!(a0.overdamping, az.overdamping);
        assert_eq!(az.leg_forces, Some([0.0; 6]));
        let grid = Grid::parse("x=-0.02:0.02:3,yaw=-5:5:3", &pose).unwrap();
        let rows = |p: &Platform| {
            let mut out = Vec::new();
            Evaluator::new(p.clone(), FrameChoice::Com, &stewart_vib::DEFAULT_COLUMNS)
                .evaluate_ids(&grid, grid.ids(), &mut out)
                .unwrap();
            out
        };
        let (r0, rz) = (rows(&unloaded), rows(&zero));
        for (x, y) in r0.iter().zip(&rz) {
            for c in stewart_vib::DEFAULT_COLUMNS {
                assert_eq!(x.value(c), y.value(c), "case {case} {} at pose {}", c.name(), x.pose_id);
            }
        }
        // the load scaled by ε: differences of order ε
        let mut last = f64::INFINITY;
        for eps in [1e-2, 1e-3, 1e-4] {
            let small = Load::new(full.gravity() * eps, full.force() * eps, full.point()).unwrap();
            let a = p.clone().with_load(Some(small)).analyze(&pose, FrameChoice::Com).unwrap();
            let d_xi = (a.overdamping.xi_req_s.unwrap() / a0.overdamping.xi_req_s.unwrap() - 1.0).abs();
            let d_f = (a.modes.mu_min() / a0.modes.mu_min() - 1.0).abs();
            let d_margin = (a.overdamping.margin.unwrap() - a0.overdamping.margin.unwrap()).abs();
            let d = d_xi.max(d_f).max(d_margin / (1.0 + a0.overdamping.margin.unwrap().abs()));
            assert!(d < 50.0 * eps && d < last, "case {case} ε {eps}: relative change {d:e}");
            last = d;
        }
    }
}

/// The loaded `xi_req_s` is the threshold of Duffin's condition for dampers `ξk` on the legs
/// (an independent σ scan), and the loaded `margin` is positive exactly where over-damped.
#[test]
fn the_loaded_xi_req_is_the_threshold_of_duffins_condition() {
    let mut r = rng(11);
    let scan = |k: &Mat6, d: &Mat6, n: &Mat6, lo: f64, hi: f64| {
        (0..8000).any(|i| {
            let sigma = -(lo * (hi / lo).powf(f64::from(i) / 7999.0));
            (-(n * (sigma * sigma) + d * sigma + k)).cholesky().is_some()
        })
    };
    let mut checked = 0;
    for case in 0..16 {
        let p = random_loaded_platform(&mut r, 1e4..1e5, case % 2 == 1);
        let pose = random_pose(&mut r);
        let a = p.analyze(&pose, FrameChoice::Base).unwrap();
        if a.stable != Some(true) {
            continue;
        }
        let req = a.overdamping.xi_req_s.unwrap();
        let k_legs = p.legs_at(&pose).weighted_gram(p.legs().stiffness().unwrap());
        let (lo, hi) = (a.modes.mu_min() * 1e-2, a.modes.mu_max() * 1e2);
        assert!(scan(&a.stiffness, &(k_legs * (req * 1.001)), &a.inertia, lo, hi), "case {case}: over-damped above");
        assert!(!scan(&a.stiffness, &(k_legs * (req * 0.999)), &a.inertia, lo, hi), "case {case}: oscillates below");
        let xi = p.elastic_xi().unwrap();
        let margin = a.overdamping.margin.unwrap();
        if (xi / req - 1.0).abs() > 1e-6 {
            assert_eq!(margin > 0.0, a.overdamping.overdamped, "case {case}: margin {margin}, ξ/ξ_req {}", xi / req);
        }
        checked += 1;
    }
    assert!(checked >= 10, "{checked} stable cases");
}

/// `legs.force_max` below what the load needs makes the pose unreachable and `overloaded`,
/// and the summary counts it apart from the poses out of stroke.
#[test]
fn a_load_beyond_the_force_limit_is_not_reachable() {
    let d = Platform::default();
    let g = Load::new(Vector3::new(0.0, 0.0, -9.81), Vector3::new(2e3, 0.0, -2e4), Some(Vector3::new(0.0, 0.0, -0.25)))
        .unwrap();
    let p = d.with_load(Some(g));
    let home = *p.home();
    let need = p.leg_forces(&home).unwrap().unwrap();
    let most = need.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
    let limited = p.clone().with_legs(p.legs().with_force_max(Some([most * 0.999; 6])).unwrap()).unwrap();
    let a = limited.analyze(&home, FrameChoice::Com).unwrap();
    assert!(a.overloaded && !a.reachable);
    let enough = p.clone().with_legs(p.legs().with_force_max(Some([most * 1.001; 6])).unwrap()).unwrap();
    assert!(!enough.analyze(&home, FrameChoice::Com).unwrap().overloaded);
    // a grid reaching out of the stroke (z = 0.9) and into the overload (the home's neighbours)
    let grid = Grid::parse("x=-0.05:0.05:5,z=0.6:0.9:4", &home).unwrap();
    let cols = stewart_vib::default_columns(&limited);
    let mut rows = Vec::new();
    Evaluator::new(limited.clone(), FrameChoice::Com, &cols).evaluate_ids(&grid, grid.ids(), &mut rows).unwrap();
    let mut s = Summary::default();
    s.add_all(&rows);
    let over = rows.iter().filter(|r| r.overloaded).count() as u64;
    let out = rows.iter().filter(|r| !r.reachable && !r.overloaded).count() as u64;
    assert!(over > 0 && out > 0, "{over} overloaded, {out} out of stroke");
    for row in rows.iter().filter(|r| r.overloaded) {
        let lengths_ok = row.leg_lengths.iter().all(|&l| limited.legs().in_stroke(l));
        assert!(lengths_ok && row.values.is_none() && row.value(Column::OVERLOADED) == Value::Boolean(Some(true)));
    }
    assert_eq!((s.overloaded, s.poses - s.reachable - s.overloaded), (over, out));
    let report = s.report(&stewart_vib::DampingBasis::of(&limited), None);
    assert!(report.contains(&format!("not reachable: {out} out of stroke, {over} overloaded")), "{report}");
}

/// The platform file's `[load]` and `legs.force_max`: parsed, normalised (parsing back to an
/// equal platform), and bad values named.
#[test]
fn the_load_in_the_platform_file() {
    let base = stewart_vib::Platform::default_file();
    let mut f = base.clone();
    f.load = Some(stewart_vib::LoadFile {
        gravity: Some([0.0, 0.0, -9.81]),
        force: Some([0.0, 100.0, -2.0e4]),
        point: Some([0.0, 0.0, -0.25]),
        torque: Some([0.0; 3]),
    });
    f.legs.force_max = Some(stewart_vib::PerLeg::One(5e4));
    let p = Platform::from_file(f.clone()).unwrap();
    assert_eq!(p.load().unwrap().force(), Vector3::new(0.0, 100.0, -2.0e4));
    assert_eq!(p.legs().force_max(), Some(&[5e4; 6]));
    assert_eq!(Platform::from_json_str(&p.to_json()).unwrap(), p);
    let bad = |edit: fn(&mut stewart_vib::PlatformFile), field: &str| {
        let mut g = f.clone();
        edit(&mut g);
        let e = Platform::from_file(g).unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
    };
    bad(|g| g.load.as_mut().unwrap().torque = Some([0.0, 0.0, 5.0]), "load.torque");
    bad(|g| g.load.as_mut().unwrap().gravity = Some([0.0, f64::NAN, 0.0]), "load.gravity[1]");
    bad(|g| g.load.as_mut().unwrap().point = Some([f64::INFINITY, 0.0, 0.0]), "load.point[0]");
    bad(|g| g.legs.force_max = Some(stewart_vib::PerLeg::One(-1.0)), "legs.force_max[0]");
    bad(|g| g.legs.force_max = Some(stewart_vib::PerLeg::Each(vec![1.0; 5])), "legs.force_max");
    let toml = "name = \"t\"\n[geometry.symmetric]\nbase_radius = 0.5\nplatform_radius = 0.3\nbase_gap_deg = 20\nplatform_gap_deg = 20\n[payload]\nmass = 50.0\ncom = [0.0, 0.0, 0.05]\ninertia = [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.5]]\n[legs]\nstiffness = 2e7\ndamping = 8e4\n[home]\nposition = [0.0, 0.0, 0.6]\nrpy_deg = [0.0, 0.0, 0.0]\n[load]\ngravity = [0.0, 0.0, -9.81]\nmass = 3.0\n";
    let line = toml.lines().position(|l| l.starts_with("mass = 3.0")).unwrap() + 1;
    let e = Platform::from_toml_str(toml).unwrap_err().to_string();
    assert!(e.contains("unknown field `mass`") && e.contains(&format!("line {line},")), "{e}");
    // certify refuses the loaded platform, naming the table
    let e = p
        .certify(
            &stewart_vib::PoseBox::parse("x=-0.01:0.01", p.home()).unwrap(),
            &stewart_vib::CertifyOptions::default(),
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("[load]"), "{e}");
}
