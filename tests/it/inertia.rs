//! N against the kinetic energy of a cloud of point masses with the payload's mass, centre
//! and inertia.

use rand::RngExt;
use stewart_vib::nalgebra::Vector3;
use stewart_vib::{Frame, FrameChoice, Payload, Pose, Screw};

use crate::common::{assert_close, random_payload, random_pose, random_rotation, rng};

/// Seven point masses (platform frame) whose mass, centre and inertia about the centre
/// equal the payload's: `m/8` at `c ± aₖ eₖ` along each principal axis, `m/4` at `c`, with
/// second moments `Jₖ = (I_sum/2 − Iₖ)`.
fn cloud(p: &Payload) -> Vec<(f64, Vector3<f64>)> {
    let i = p.principal_moments();
    let axes = p.principal_axes();
    let half = (i[0] + i[1] + i[2]) / 2.0;
    let mk = p.mass() / 8.0;
    let mut pts = vec![(p.mass() / 4.0, p.com())];
    for k in 0..3 {
        let jk = half - i[k];
        let a = (jk / (2.0 * mk)).max(0.0).sqrt();
        let e = axes * Vector3::ith(k, 1.0);
        pts.push((mk, p.com() + a * e));
        pts.push((mk, p.com() - a * e));
    }
    pts
}

fn kinetic_energy(pts: &[(f64, Vector3<f64>)], pose: &Pose, s: &Screw) -> f64 {
    let w = Vector3::new(s[0], s[1], s[2]);
    let v = Vector3::new(s[3], s[4], s[5]);
    pts.iter().map(|(m, r)| 0.5 * m * (w.cross(&pose.transform_point(r)) + v).norm_squared()).sum()
}

#[test]
fn the_cloud_has_the_payloads_inertia() {
    let mut r = rng(10);
    let p = random_payload(&mut r);
    let pts = cloud(&p);
    let m: f64 = pts.iter().map(|x| x.0).sum();
    let c = pts.iter().map(|(mi, x)| *mi * x).sum::<Vector3<f64>>() / m;
    let mut ic = stewart_vib::Mat3::zeros();
    for (mi, x) in &pts {
        let d = x - c;
        ic += *mi * (stewart_vib::Mat3::identity() * d.norm_squared() - d * d.transpose());
    }
    assert_close(m, p.mass(), 1e-14, 1.0, "mass");
    assert!((c - p.com()).norm() < 1e-14);
    assert!((ic - p.inertia()).abs().max() < 1e-12 * p.inertia().abs().max(), "{ic} vs {}", p.inertia());
}

#[test]
fn inertia_matrix_gives_the_kinetic_energy_in_every_frame() {
    let mut r = rng(11);
    for _ in 0..20 {
        let payload = random_payload(&mut r);
        let pts = cloud(&payload);
        let pose = random_pose(&mut r);
        let nb = payload.inertia_base(&pose);
        let user = Frame::new(random_rotation(&mut r), Vector3::new(0.3, -0.2, 0.9));
        for choice in [FrameChoice::Base, FrameChoice::Platform, FrameChoice::Com, FrameChoice::Custom(user)] {
            let f = choice.resolve(&pose, &payload);
            let nf = f.matrix_from_base_frame(&nb);
            for _ in 0..5 {
                let s_f = Screw::from_fn(|_, _| r.random_range(-1.0..1.0));
                let s_b = f.twist_to_base() * s_f;
                let t = kinetic_energy(&pts, &pose, &s_b);
                assert_close(0.5 * (s_f.transpose() * nf * s_f)[0], t, 1e-12, 1e-9, "kinetic energy");
                // and the round trip of twists between frames
                assert!((f.twist_from_base_frame(&s_b) - s_f).norm() < 1e-12);
            }
        }
    }
}

#[test]
fn inertia_is_diagonal_in_the_com_frame() {
    let mut r = rng(12);
    let payload = random_payload(&mut r);
    let pose = random_pose(&mut r);
    let n = FrameChoice::Com.resolve(&pose, &payload).matrix_from_base_frame(&payload.inertia_base(&pose));
    let i = payload.principal_moments();
    let expect = [i[0], i[1], i[2], payload.mass(), payload.mass(), payload.mass()];
    for a in 0..6 {
        for b in 0..6 {
            let e = if a == b { expect[a] } else { 0.0 };
            assert!((n[(a, b)] - e).abs() < 1e-12 * payload.mass(), "N[{a}][{b}] = {}", n[(a, b)]);
        }
    }
}
