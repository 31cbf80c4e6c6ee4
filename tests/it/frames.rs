//! Frame invariance of everything but the size of `min_eig`.

use stewart_vib::nalgebra::Vector3;
use stewart_vib::{Frame, FrameChoice, Screw, Wrench};

use crate::common::{assert_close, random_platform, random_pose, random_rotation, rng};

#[test]
fn frequencies_eigenvalues_margin_and_sign_of_min_eig_do_not_depend_on_the_frame() {
    let mut r = rng(50);
    let mut differs = 0;
    for case in 0..20 {
        let p = random_platform(&mut r, true);
        let pose = random_pose(&mut r);
        let user = Frame::new(random_rotation(&mut r), Vector3::new(0.2, 0.1, 1.0));
        let frames = [FrameChoice::Base, FrameChoice::Platform, FrameChoice::Com, FrameChoice::Custom(user)];
        let all: Vec<_> = frames.iter().map(|f| p.analyze(&pose, *f).unwrap()).collect();
        let c = &all[2];
        for (f, a) in frames.iter().zip(&all) {
            for i in 0..6 {
                assert_close(a.modes.frequencies_rad_s[i], c.modes.frequencies_rad_s[i], 1e-9, 1.0, "frequency");
                assert_close(a.damped.damping_ratios[i], c.damped.damping_ratios[i], 1e-9, 1e-9, "damping ratio");
            }
            for (l, m) in a.damped.eigenvalues.iter().zip(&c.damped.eigenvalues) {
                assert!((l - m).norm() <= 1e-9 * m.norm().max(1.0), "{}: eigenvalue {l} vs {m}", f.name());
            }
            assert_close(a.overdamping.margin.unwrap(), c.overdamping.margin.unwrap(), 1e-8, 1e-6, "margin");
            let (me, mc) = (a.overdamping.min_eig.unwrap(), c.overdamping.min_eig.unwrap());
            assert_eq!(me > 0.0, mc > 0.0, "case {case}: sign of min_eig in {}", f.name());
            assert_eq!(a.overdamping.overdamped, c.overdamping.overdamped);
        }
        let (mb, mc) = (all[0].overdamping.min_eig.unwrap(), c.overdamping.min_eig.unwrap());
        if (mb - mc).abs() > 1e-3 * mb.abs().max(mc.abs()) {
            differs += 1;
        }
    }
    assert!(differs >= 18, "min_eig should differ between base and com ({differs}/20 did)");
}

#[test]
fn work_and_energy_are_frame_invariant() {
    let mut r = rng(51);
    let p = random_platform(&mut r, false);
    let pose = random_pose(&mut r);
    let f = Frame::new(random_rotation(&mut r), Vector3::new(-0.3, 0.4, 0.2));
    let s_b = Screw::new(0.1, -0.2, 0.3, 0.01, 0.02, -0.03);
    let w_b = Wrench::new(5.0, -1.0, 2.0, 100.0, 30.0, -40.0);
    let s_f = f.twist_from_base_frame(&s_b);
    let w_f = f.wrench_from_base_frame(&w_b);
    assert_close(w_f.dot(&s_f), w_b.dot(&s_b), 1e-13, 1.0, "work Wᵀs");
    let kb = p.analyze(&pose, FrameChoice::Base).unwrap().stiffness;
    let kf = p.analyze(&pose, FrameChoice::Custom(f)).unwrap().stiffness;
    assert_close((s_f.transpose() * kf * s_f)[0], (s_b.transpose() * kb * s_b)[0], 1e-12, 1.0, "energy sᵀKs");
    // and the stiffness wrench transforms as a wrench: K_F s_F = Xᵀ (K_B s_B)
    assert!((kf * s_f - f.wrench_from_base_frame(&(kb * s_b))).norm() <= 1e-9 * (kb * s_b).norm());
}
