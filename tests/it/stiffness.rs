//! K and the leg wrenches against finite differences of the leg lengths and of the spring
//! energy.

use stewart_vib::nalgebra::{Rotation3, Vector3, Vector6};
use stewart_vib::{FrameChoice, Mat3, Mat6, Platform, Pose, skew};

use crate::common::{assert_close, random_platform, random_pose, rng};

/// Leg lengths after the base-frame displacement `s = (ω; v)` applied to the pose:
/// `b' = Rot(ω) b + v` (first-order equal to the screw exponential, which is all a Hessian
/// at zero preload depends on).
fn displaced_lengths(p: &Platform, pose: &Pose, s: &Vector6<f64>) -> [f64; 6] {
    let rot = Rotation3::new(Vector3::new(s[0], s[1], s[2]));
    let v = Vector3::new(s[3], s[4], s[5]);
    std::array::from_fn(|i| {
        let b = rot * pose.transform_point(&p.platform_joints()[i]) + v;
        (b - p.base_joints()[i]).norm()
    })
}

#[test]
fn leg_rates_are_w_transpose_s() {
    let mut r = rng(1);
    let p = Platform::default();
    for _ in 0..20 {
        let pose = random_pose(&mut r);
        let legs = p.legs_at(&pose);
        let h = 1e-6;
        for j in 0..6 {
            let mut e = Vector6::zeros();
            e[j] = h;
            let lp = displaced_lengths(&p, &pose, &e);
            let lm = displaced_lengths(&p, &pose, &(-e));
            for i in 0..6 {
                let fd = (lp[i] - lm[i]) / (2.0 * h);
                assert_close(legs.wrenches[(j, i)], fd, 1e-7, 1e-3, "∂L/∂s");
            }
        }
    }
}

#[test]
fn stiffness_is_the_hessian_of_the_spring_energy() {
    let mut r = rng(2);
    for _ in 0..6 {
        let p = random_platform(&mut r, false);
        let pose = random_pose(&mut r);
        let l0 = p.legs_at(&pose).lengths;
        let energy = |s: &Vector6<f64>| {
            let l = displaced_lengths(&p, &pose, s);
            (0..6).map(|i| 0.5 * p.legs().stiffness().unwrap()[i] * (l[i] - l0[i]).powi(2)).sum::<f64>()
        };
        let k = p.analyze(&pose, FrameChoice::Base).unwrap().stiffness;
        let h = 1e-5;
        let kmax = k.abs().max();
        for a in 0..6 {
            for b in 0..6 {
                let (mut ea, mut eb) = (Vector6::zeros(), Vector6::zeros());
                ea[a] = h;
                eb[b] = h;
                let fd = (energy(&(ea + eb)) - energy(&(ea - eb)) - energy(&(eb - ea)) + energy(&(-ea - eb)))
                    / (4.0 * h * h);
                assert!((k[(a, b)] - fd).abs() <= 1e-5 * kmax, "K[{a}][{b}] = {} vs finite difference {fd}", k[(a, b)]);
            }
        }
    }
}

#[test]
fn stiffness_blocks_match_the_papers_partitioned_form() {
    // Ξ = k Σ Aᵢ Xᵢ Bᵢᵀ, Γ = k Σ Aᵢ Xᵢ, Υ = k Σ Xᵢ (paper §3), A, B = [a]×, [b]×
    let p = Platform::default();
    let pose = Pose::from_xyz_rpy(0.03, -0.02, 0.62, 0.05, -0.03, 0.1);
    let k = p.analyze(&pose, FrameChoice::Base).unwrap().stiffness;
    let legs = p.legs_at(&pose);
    let (mut xi, mut ga, mut gb, mut up) = (Mat3::zeros(), Mat3::zeros(), Mat3::zeros(), Mat3::zeros());
    for i in 0..6 {
        let a = legs.base_joints[i];
        let b = legs.platform_joints[i];
        let d = b - a;
        let x = d * d.transpose() / d.norm_squared();
        let (am, bm) = (skew(&a), skew(&b));
        let ki = p.legs().stiffness().unwrap()[i];
        xi += ki * am * x * bm.transpose();
        ga += ki * am * x;
        gb += ki * x * bm.transpose();
        up += ki * x;
    }
    let mut full = Mat6::zeros();
    full.fixed_view_mut::<3, 3>(0, 0).copy_from(&xi);
    full.fixed_view_mut::<3, 3>(0, 3).copy_from(&ga);
    full.fixed_view_mut::<3, 3>(3, 0).copy_from(&gb);
    full.fixed_view_mut::<3, 3>(3, 3).copy_from(&up);
    assert!((k - full).abs().max() <= 1e-9 * k.abs().max(), "K vs paper §3 form");
}
