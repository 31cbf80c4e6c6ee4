//! The loaded platform against a nonlinear model of it built here from the geometry alone:
//! the leg forces against a Newton solve of the static equilibrium (the springs given the
//! rest lengths those forces imply, the platform released from a displaced pose), and `K`,
//! `D`, `N` with their damped eigen-solutions against an RK4 simulation of the rigid body
//! (and the legs' bodies) under the load, started from a small perturbation of the
//! equilibrium.

use rand::RngExt;
use rand::rngs::StdRng;
use stewart_vib::nalgebra::{DMatrix, DVector, Matrix3, Rotation3, SMatrix, Vector3, Vector6};
use stewart_vib::{Complex, FrameChoice, LegMass, Legs, Load, Mat6, Platform, Pose, damped_general};

use crate::common::{random_platform, random_pose, rng};
use crate::struts::random_leg_mass;

type V3 = Vector3<f64>;
type V6 = Vector6<f64>;

/// The default geometry with every joint moved by up to 2 cm, a random payload, legs of
/// stiffness `k_range` with dampers `δ = ξk` (ξ = 2 ms), massive when `massive`.
fn random_loaded_platform(r: &mut StdRng, k_range: std::ops::Range<f64>, massive: bool) -> Platform {
    let p = random_platform(r, false);
    let mut jitter = |x: &V3| x + V3::from_fn(|_, _| r.random_range(-0.02..0.02));
    let base = p.base_joints().map(|a| jitter(&a));
    let top = p.platform_joints().map(|b| jitter(&b));
    let k: [f64; 6] = std::array::from_fn(|_| r.random_range(k_range.clone()));
    let legs = Legs::new(k, k.map(|k| k * 2e-3), p.legs().length_min(), p.legs().length_max()).unwrap();
    let legs = if massive { legs.with_mass(Some(random_leg_mass(r))).unwrap() } else { legs };
    let p = Platform::new("asymmetric", base, top, p.payload().clone(), legs, *p.home()).unwrap();
    let load = random_load(r, &p);
    p.with_load(Some(load))
}

fn unit(r: &mut StdRng) -> V3 {
    loop {
        let v = V3::from_fn(|_, _| r.random_range(-1.0..1.0));
        if (0.1..1.0).contains(&v.norm()) {
            return v.normalize();
        }
    }
}

/// Gravity of 9.81 m/s² in a random direction and a force of 0.3–1.5 times the payload's
/// weight in another, at a random point of the platform (or at the centre of mass).
fn random_load(r: &mut StdRng, p: &Platform) -> Load {
    let g = unit(r) * 9.81;
    let f = unit(r) * (p.payload().mass() * 9.81 * r.random_range(0.3..1.5));
    let point = r
        .random_bool(0.75)
        .then(|| V3::new(r.random_range(-0.3..0.3), r.random_range(-0.3..0.3), r.random_range(-0.1..0.4)));
    Load::new(g, f, point).unwrap()
}

/// The pose `x → Rot(θ) x + t` from `pose`, `q = (θ; t)`.
fn moved(pose: &Pose, q: &V6) -> Pose {
    let rot = Rotation3::new(V3::new(q[0], q[1], q[2]));
    Pose { position: rot * pose.position + V3::new(q[3], q[4], q[5]), rotation: rot * pose.rotation }
}

/// The rotation vector of `r`, accurate for small angles.
fn log(r: &Rotation3<f64>) -> V3 {
    let m = r.matrix();
    let v = V3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]) * 0.5;
    let s = v.norm();
    if s == 0.0 { v } else { v * (s.atan2((m.trace() - 1.0) / 2.0) / s) }
}

fn skew(v: &V3) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The loaded platform as a mechanical system of its own: springs of rest length
/// `L + T/k` along the legs (the forces `T` from the library at the commanded pose), dampers,
/// gravity on the payload and on the legs' bodies, the constant force at its point.
struct Model {
    base: [V3; 6],
    top: [V3; 6],
    k: [f64; 6],
    delta: [f64; 6],
    rest: [f64; 6],
    mass: f64,
    com: V3,
    inertia: Matrix3<f64>,
    gravity: V3,
    force: V3,
    point: V3,
    legs: Option<LegMass>,
    /// The commanded pose and, there, the bodies' positions (the potential is taken relative
    /// to them, which keeps its rounding small next to its changes).
    pose: Pose,
    reference: Vec<V3>,
}

impl Model {
    fn new(p: &Platform, pose: &Pose, forces: &[f64; 6]) -> Model {
        let m = p.matrices(pose, FrameChoice::Base).unwrap();
        let load = p.load().unwrap();
        let mut model = Model {
            base: *p.base_joints(),
            top: *p.platform_joints(),
            k: m.leg_stiffness,
            delta: m.leg_damping,
            rest: std::array::from_fn(|i| m.legs.lengths[i] + forces[i] / m.leg_stiffness[i]),
            mass: p.payload().mass(),
            com: p.payload().com(),
            inertia: p.payload().inertia(),
            gravity: load.gravity(),
            force: load.force(),
            point: load.point().unwrap_or(p.payload().com()),
            legs: p.legs().mass().copied(),
            pose: *pose,
            reference: Vec::new(),
        };
        model.reference = model.bodies(pose);
        model
    }

    /// Leg `i` at a platform joint `b`: length, unit vector.
    fn leg(&self, i: usize, b: &V3) -> (f64, V3) {
        let d = b - self.base[i];
        (d.norm(), d / d.norm())
    }

    /// The points gravity and the force act at: the payload's centre of mass, the force's
    /// point, then per leg the lower body's centre `a + r₁u` and the upper's `b − r₂u`.
    fn bodies(&self, pose: &Pose) -> Vec<V3> {
        let mut out = vec![pose.transform_point(&self.com), pose.transform_point(&self.point)];
        if let Some(m) = &self.legs {
            for i in 0..6 {
                let b = pose.transform_point(&self.top[i]);
                let (_, u) = self.leg(i, &b);
                out.push(self.base[i] + u * m.lower().com()[i]);
                out.push(b - u * m.upper().com()[i]);
            }
        }
        out
    }

    /// The total potential energy at `pose` (up to a constant): `½k(L − L₀)²` per spring,
    /// `−m g·c` per body, `−F·x` for the force.
    fn potential(&self, pose: &Pose) -> f64 {
        let mut v = 0.0;
        for i in 0..6 {
            let (l, _) = self.leg(i, &pose.transform_point(&self.top[i]));
            v += 0.5 * self.k[i] * (l - self.rest[i]).powi(2);
        }
        let x = self.bodies(pose);
        let d = |j: usize| x[j] - self.reference[j];
        v -= self.mass * self.gravity.dot(&d(0)) + self.force.dot(&d(1));
        if let Some(m) = &self.legs {
            for i in 0..6 {
                v -= self.gravity.dot(&(d(2 + 2 * i) * m.lower().mass()[i] + d(3 + 2 * i) * m.upper().mass()[i]));
            }
        }
        v
    }

    /// `∇V` in the chart `q` about the commanded pose (fourth-order central differences).
    fn gradient(&self, q: &V6) -> V6 {
        let h = 1e-5;
        let v = |s: f64, j: usize| {
            let mut x = *q;
            x[j] += s * h;
            self.potential(&moved(&self.pose, &x))
        };
        V6::from_fn(|j, _| (-v(2.0, j) + 8.0 * v(1.0, j) - 8.0 * v(-1.0, j) + v(-2.0, j)) / (12.0 * h))
    }

    /// `∇²V` by central differences of the gradient.
    fn hessian(&self, q: &V6) -> Mat6 {
        let h = 1e-5;
        let mut out = Mat6::zeros();
        for j in 0..6 {
            let e = V6::from_fn(|r, _| if r == j { h } else { 0.0 });
            out.set_column(j, &((self.gradient(&(q + e)) - self.gradient(&(q - e))) / (2.0 * h)));
        }
        (out + out.transpose()) * 0.5
    }

    /// Newton's method on `∇V = 0` from `q`: the stationary point and the iterations taken.
    fn settle(&self, mut q: V6) -> (V6, usize) {
        for it in 1..=40 {
            let step = self.hessian(&q).lu().solve(&self.gradient(&q)).unwrap();
            q -= step;
            if step.norm() < 1e-11 {
                return (q, it);
            }
        }
        panic!("Newton's method did not converge: q = {q}");
    }
}

/// A stable loaded pose, or `None` (counted by the caller) where the load makes this
/// platform buckle or a leg leaves its stroke.
fn stable_pose(r: &mut StdRng, p: &Platform) -> Option<(Pose, [f64; 6])> {
    let pose = random_pose(r);
    let a = p.analyze(&pose, FrameChoice::Base).ok()?;
    if !a.reachable || a.stable != Some(true) {
        return None;
    }
    Some((pose, p.leg_forces(&pose).unwrap().unwrap()))
}

#[test]
fn the_leg_forces_hold_the_load_in_a_nonlinear_equilibrium() {
    let mut r = rng(250);
    let (mut checked, mut skipped) = (0, 0);
    for case in 0..24 {
        let massive = case % 2 == 1;
        let soft = case % 4 < 2;
        let k_range = if soft { 1e4..1e5 } else { 1e7..3e7 };
        let p = random_loaded_platform(&mut r, k_range, massive);
        let Some((pose, forces)) = stable_pose(&mut r, &p) else {
            skipped += 1;
            continue;
        };
        let model = Model::new(&p, &pose, &forces);
        // released a few mm and mrad away, it settles back on the commanded pose
        let start = V6::from_fn(|_, _| r.random_range(-3e-3..3e-3));
        let (q, iterations) = model.settle(start);
        let at = moved(&pose, &q);
        let angle = log(&(at.rotation * pose.rotation.inverse())).norm();
        let offset = (at.position - pose.position).norm();
        assert!(
            angle < 1e-9 && offset < 1e-9,
            "case {case} (soft {soft}, massive {massive}): settled {offset:e} m, {angle:e} rad from the pose \
             after {iterations} Newton steps; leg forces {forces:?}"
        );
        // the check resolves the legs' weight: the forces of the payload alone put the
        // equilibrium far off
        if massive {
            let light = p.clone().with_legs(p.legs().with_mass(None).unwrap()).unwrap();
            let without = Model::new(&p, &pose, &light.leg_forces(&pose).unwrap().unwrap());
            let (q, _) = without.settle(start);
            assert!(q.norm() > 1e3 * 1e-9, "case {case}: the legs' weight is not tested ({:e})", q.norm());
        }
        checked += 1;
    }
    assert!(checked >= 16, "only {checked} stable draws ({skipped} skipped)");
}

/// The dynamic state: the rotation vector `θ` of `R = exp([θ]×) R₀` (`R₀` the commanded
/// orientation), the centre of mass `c`, the angular velocity `ω` and `ċ` (base frame).
type State = SMatrix<f64, 12, 1>;

/// `θ̇ = J(θ)⁻¹ ω` for `R = exp([θ]×) R₀`: the inverse of the left Jacobian of `exp`.
fn dexp_inv(theta: &V3) -> Matrix3<f64> {
    let t = theta.norm();
    let c = if t < 1e-3 {
        1.0 / 12.0 + t * t / 720.0 + t.powi(4) / 30240.0
    } else {
        (1.0 - (t / 2.0) / (t / 2.0).tan()) / (t * t)
    };
    let s = skew(theta);
    Matrix3::identity() - s * 0.5 + s * s * c
}

fn part(y: &State, i: usize) -> V3 {
    V3::new(y[3 * i], y[3 * i + 1], y[3 * i + 2])
}

impl Model {
    fn rotation(&self, theta: &V3) -> Matrix3<f64> {
        Rotation3::new(*theta).matrix() * self.pose.rotation.matrix()
    }

    fn pose_of(&self, y: &State) -> Pose {
        let rotation = Rotation3::new(part(y, 0)) * self.pose.rotation;
        Pose { position: part(y, 1) - rotation * self.com, rotation }
    }

    /// The state at rest at the chart's `z = (θ; t)` (`x → Rot(θ) x + t` from the pose).
    fn at_rest(&self, z: &V6) -> State {
        let pose = moved(&self.pose, z);
        let c = pose.transform_point(&self.com);
        State::from_fn(|i, _| match i {
            0..3 => z[i],
            3..6 => c[i - 3],
            _ => 0.0,
        })
    }

    /// The chart's coordinates of a state: `θ`, and `t = p − Rot(θ) p₀` (`p` the platform
    /// frame's origin).
    fn chart(&self, y: &State) -> V6 {
        let theta = part(y, 0);
        let t = self.pose_of(y).position - Rotation3::new(theta) * self.pose.position;
        V6::new(theta.x, theta.y, theta.z, t.x, t.y, t.z)
    }

    /// The kinetic energy of leg `i`'s bodies when its platform joint is at `b` and moves at
    /// `w`: the leg turns about its base joint without spin, `Ω = u × u̇`, `u̇ = P⊥w/L`; the
    /// lower centre `a + r₁u` moves at `r₁u̇`, the upper `b − r₂u` at `w − r₂u̇`.
    fn leg_kinetic(&self, m: &LegMass, i: usize, b: &V3, w: &V3) -> f64 {
        let (l, u) = self.leg(i, b);
        let du = (w - u * u.dot(w)) / l;
        let (lo, up) = (m.lower(), m.upper());
        let v1 = du * lo.com()[i];
        let v2 = w - du * up.com()[i];
        let spin = u.cross(&du);
        0.5 * (lo.mass()[i] * v1.norm_squared()
            + up.mass()[i] * v2.norm_squared()
            + (lo.inertia()[i] + up.inertia()[i]) * spin.norm_squared())
    }

    /// The leg's mass matrix in `ḃ` (`T = ½ ḃᵀ M ḃ`), by polarisation (exact for a quadratic).
    fn leg_mass_matrix(&self, m: &LegMass, i: usize, b: &V3) -> Matrix3<f64> {
        let t = |w: V3| self.leg_kinetic(m, i, b, &w);
        let e = |j: usize| V3::from_fn(|r, _| if r == j { 1.0 } else { 0.0 });
        Matrix3::from_fn(|j, k| if j == k { 2.0 * t(e(j)) } else { t(e(j) + e(k)) - t(e(j)) - t(e(k)) })
    }

    /// `ẏ`: Newton–Euler for the payload; each leg, a Lagrangian system in its platform joint
    /// `b` (`M b̈ + Ṁḃ − ∂T/∂b = Q_gravity + spring + damper − F`), pushes the platform with
    /// `F`, and `b̈ = c̈ + ω̇ × r + ω × (ω × r)`. `velocity_terms` false drops `Ṁḃ − ∂T/∂b`
    /// (to show that the energy test sees them).
    fn rate(&self, y: &State, damped: bool, velocity_terms: bool) -> State {
        let (theta, c, omega, vc) = (part(y, 0), part(y, 1), part(y, 2), part(y, 3));
        let rot = self.rotation(&theta);
        let ic = rot * self.inertia * rot.transpose();
        // unknowns (ω̇; c̈)
        let mut a = Mat6::zeros();
        a.fixed_view_mut::<3, 3>(0, 0).copy_from(&ic);
        for i in 3..6 {
            a[(i, i)] = self.mass;
        }
        let xf = rot * (self.point - self.com);
        let top = xf.cross(&self.force) - omega.cross(&(ic * omega));
        let bottom = self.gravity * self.mass + self.force;
        let mut rhs = V6::new(top.x, top.y, top.z, bottom.x, bottom.y, bottom.z);
        for i in 0..6 {
            let r = rot * (self.top[i] - self.com);
            let b = c + r;
            let w = vc + omega.cross(&r);
            let (l, u) = self.leg(i, &b);
            let damper = if damped { self.delta[i] * u.dot(&w) } else { 0.0 };
            let mut f = u * (self.k[i] * (self.rest[i] - l) - damper);
            let mut jb = SMatrix::<f64, 3, 6>::zeros();
            jb.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-skew(&r)));
            jb.fixed_view_mut::<3, 3>(0, 3).copy_from(&Matrix3::identity());
            if let Some(m) = &self.legs {
                let (lo, up) = (m.lower(), m.upper());
                // gravity through the Jacobians of the bodies' centres in b
                let p = (Matrix3::identity() - u * u.transpose()) / l;
                f += (p * lo.com()[i]).transpose() * self.gravity * lo.mass()[i]
                    + (Matrix3::identity() - p * up.com()[i]).transpose() * self.gravity * up.mass()[i];
                let mm = self.leg_mass_matrix(m, i, &b);
                let speed = w.norm();
                if velocity_terms && speed > 0.0 {
                    let h = 1e-6;
                    let eta = h / speed;
                    let m_dot_w =
                        (self.leg_mass_matrix(m, i, &(b + w * eta)) - self.leg_mass_matrix(m, i, &(b - w * eta))) * w
                            / (2.0 * eta);
                    let dt_db = V3::from_fn(|j, _| {
                        let e = V3::from_fn(|r, _| if r == j { h } else { 0.0 });
                        (self.leg_kinetic(m, i, &(b + e), &w) - self.leg_kinetic(m, i, &(b - e), &w)) / (2.0 * h)
                    });
                    f -= m_dot_w - dt_db;
                }
                f -= mm * omega.cross(&omega.cross(&r));
                a += jb.transpose() * mm * jb;
            }
            rhs += jb.transpose() * f;
        }
        let acc = a.lu().solve(&rhs).unwrap();
        let dtheta = dexp_inv(&theta) * omega;
        State::from_fn(|i, _| match i {
            0..3 => dtheta[i],
            3..6 => vc[i - 3],
            _ => acc[i - 6],
        })
    }

    fn rk4(&self, y: &State, dt: f64, damped: bool, velocity_terms: bool) -> State {
        let f = |y: &State| self.rate(y, damped, velocity_terms);
        let k1 = f(y);
        let k2 = f(&(y + k1 * (dt / 2.0)));
        let k3 = f(&(y + k2 * (dt / 2.0)));
        let k4 = f(&(y + k3 * dt));
        y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0)
    }

    /// The total energy: the bodies' kinetic energy and the potential.
    fn energy(&self, y: &State) -> f64 {
        let (theta, c, omega, vc) = (part(y, 0), part(y, 1), part(y, 2), part(y, 3));
        let rot = self.rotation(&theta);
        let mut t = 0.5 * (omega.dot(&(rot * self.inertia * rot.transpose() * omega)) + self.mass * vc.norm_squared());
        if let Some(m) = &self.legs {
            for i in 0..6 {
                let r = rot * (self.top[i] - self.com);
                t += self.leg_kinetic(m, i, &(c + r), &(vc + omega.cross(&r)));
            }
        }
        t + self.potential(&self.pose_of(y))
    }
}

/// The linear prediction `z(t) = Re Σ cₖ e^{λₖt} vₖ` from `z(0) = z₀`, `ż(0) = 0`, with the
/// 12 damped eigen-solutions of `(λ²N + λD + K) v = 0`.
fn modal_prediction(k: &Mat6, d: &Mat6, n: &Mat6, z0: &V6) -> impl Fn(f64) -> V6 {
    let pairs = damped_general(k, d, n).unwrap().pairs;
    let basis = DMatrix::from_fn(12, 12, |i, j| {
        let (l, v) = &pairs[j];
        if i < 6 { v[i] } else { l * v[i - 6] }
    });
    let start = DVector::from_fn(12, |i, _| Complex::new(if i < 6 { z0[i] } else { 0.0 }, 0.0));
    let coefficients = basis.lu().solve(&start).unwrap();
    move |t| {
        V6::from_fn(|i, _| pairs.iter().zip(coefficients.iter()).map(|((l, v), c)| (c * (l * t).exp() * v[i]).re).sum())
    }
}

/// `√(zᵀNz)`.
fn n_norm(n: &Mat6, z: &V6) -> f64 {
    (z.transpose() * n * z)[0].sqrt()
}

/// The slowest and the fastest `|λ|` of the loaded pose.
fn rates(k: &Mat6, d: &Mat6, n: &Mat6) -> (f64, f64) {
    let ev = damped_general(k, d, n).unwrap().modes.eigenvalues;
    let norms = ev.map(Complex::norm);
    (norms.iter().copied().fold(f64::INFINITY, f64::min), norms.iter().copied().fold(0.0, f64::max))
}

/// The largest deviation of the simulation from the loaded model's prediction and from the
/// unloaded model's, each relative to the largest motion (N-norm), over three periods of the
/// slowest mode, from `z₀ = amplitude · direction` at rest.
fn deviation(p: &Platform, pose: &Pose, model: &Model, direction: &V6, amplitude: f64) -> (f64, f64) {
    let m = p.matrices(pose, FrameChoice::Base).unwrap();
    let (k, d, n) = (m.stiffness, m.damping, m.inertia);
    let z0 = direction * amplitude;
    let loaded = modal_prediction(&k, &d, &n, &z0);
    let unloaded = modal_prediction(&m.stiffness_elastic, &d, &n, &z0);
    let (slow, fast) = rates(&k, &d, &n);
    let dt = 0.02 / fast;
    let steps = (3.0 * std::f64::consts::TAU / slow / dt).ceil() as usize;
    let mut y = model.at_rest(&z0);
    let (mut size, mut err, mut err_unloaded) = (0.0f64, 0.0f64, 0.0f64);
    for step in 1..=steps {
        y = model.rk4(&y, dt, true, true);
        let t = step as f64 * dt;
        let z = model.chart(&y);
        size = size.max(n_norm(&n, &z));
        err = err.max(n_norm(&n, &(z - loaded(t))));
        err_unloaded = err_unloaded.max(n_norm(&n, &(z - unloaded(t))));
    }
    (err / size, err_unloaded / size)
}

#[test]
fn the_damped_modes_predict_the_nonlinear_motion_under_the_load() {
    let mut r = rng(251);
    for massive in [false, true] {
        let mut checked = 0;
        for _ in 0..20 {
            if checked == 2 {
                break;
            }
            let p = random_loaded_platform(&mut r, 1e4..3e4, massive);
            let Some((pose, forces)) = stable_pose(&mut r, &p) else { continue };
            let model = Model::new(&p, &pose, &forces);
            let direction = V6::from_fn(|i, _| r.random_range(-1.0..1.0) * if i < 3 { 1.0 } else { 0.5 });
            // amplitudes of 1e-4 rad and 50 µm: small enough that the nonlinear terms are
            // tiny, large enough that they dwarf RK4's error (≈1e-7 of the motion here)
            let (e1, unloaded) = deviation(&p, &pose, &model, &direction, 1e-4);
            let (e2, _) = deviation(&p, &pose, &model, &direction, 5e-5);
            let what = format!("massive {massive}: relative errors {e1:e}, {e2:e} (unloaded model {unloaded:e})");
            // the linear model is right to first order: the error is of the perturbation's
            // second order, halved with it
            assert!(e1 < 1e-3, "{what}");
            assert!((1.8..2.2).contains(&(e1 / e2)), "{what}: not second order");
            // and the load's geometric stiffness is what makes it right
            assert!(unloaded > 50.0 * e1 && unloaded > 0.03, "{what}: the load's part is not tested");
            checked += 1;
        }
        assert_eq!(checked, 2, "massive {massive}: too few stable draws");
    }
}

#[test]
fn the_nonlinear_model_conserves_energy_without_damping() {
    let mut r = rng(252);
    for massive in [false, true] {
        let p = random_loaded_platform(&mut r, 1e4..3e4, massive);
        let (pose, forces) = (0..20).find_map(|_| stable_pose(&mut r, &p)).unwrap();
        let model = Model::new(&p, &pose, &forces);
        let m = p.matrices(&pose, FrameChoice::Base).unwrap();
        let (slow, fast) = rates(&m.stiffness, &m.damping, &m.inertia);
        let dt = 0.01 / fast;
        let z0 = V6::from_fn(|i, _| r.random_range(-1.0..1.0) * if i < 3 { 1e-2 } else { 5e-3 });
        let rest = model.energy(&model.at_rest(&V6::zeros()));
        let drift = |velocity_terms: bool| {
            let mut y = model.at_rest(&z0);
            let e0 = model.energy(&y);
            let mut drift = 0.0f64;
            for _ in 0..(std::f64::consts::TAU / slow / dt) as usize {
                y = model.rk4(&y, dt, false, velocity_terms);
                drift = drift.max((model.energy(&y) - e0).abs());
            }
            drift / (e0 - rest)
        };
        // over one period of the slowest mode, 1e-2 rad and 5 mm: the energy of the motion
        // is kept to 1e-9 (measured 2e-11 and 8e-12)
        let kept = drift(true);
        assert!(kept < 1e-9, "massive {massive}: energy drifts by {kept:e} of the motion's");
        if massive {
            // without the legs' velocity terms (Ṁḃ − ∂T/∂b) it is not (measured 2.4e-4)
            let lost = drift(false);
            assert!(lost > 1e3 * kept, "the legs' velocity terms are not tested: {lost:e} vs {kept:e}");
        }
    }
}
