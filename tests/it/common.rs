//! Shared generators: seeded poses, payloads and platforms.

use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use stewart_vib::nalgebra::{Matrix3, Rotation3, Vector3};
use stewart_vib::{Legs, Payload, Platform, Pose};

pub(crate) fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// A pose near the default platform's home (inside its stroke for small offsets).
pub(crate) fn random_pose(r: &mut StdRng) -> Pose {
    Pose::from_xyz_rpy(
        r.random_range(-0.05..0.05),
        r.random_range(-0.05..0.05),
        r.random_range(0.57..0.66),
        r.random_range(-8f64..8.0).to_radians(),
        r.random_range(-8f64..8.0).to_radians(),
        r.random_range(-15f64..15.0).to_radians(),
    )
}

pub(crate) fn random_rotation(r: &mut StdRng) -> Rotation3<f64> {
    let axis = Vector3::new(r.random_range(-1.0..1.0), r.random_range(-1.0..1.0), r.random_range(-1.0..1.0));
    Rotation3::new(axis * r.random_range(0.1..3.0))
}

/// A random physically realisable payload (principal moments obeying the triangle
/// inequality, principal axes rotated, centre of mass off the origin).
pub(crate) fn random_payload(r: &mut StdRng) -> Payload {
    let i1: f64 = r.random_range(0.5..3.0);
    let i2: f64 = r.random_range(0.5..3.0);
    let i3: f64 = r.random_range((i1 - i2).abs() + 0.1..i1 + i2 - 0.05);
    let q = random_rotation(r);
    let ic = q.matrix() * Matrix3::from_diagonal(&Vector3::new(i1, i2, i3)) * q.matrix().transpose();
    let com = Vector3::new(r.random_range(-0.05..0.05), r.random_range(-0.05..0.05), r.random_range(-0.05..0.15));
    Payload::new(r.random_range(20.0..80.0), com, ic).unwrap()
}

/// The default geometry with a random payload and per-leg stiffness/damping.
pub(crate) fn random_platform(r: &mut StdRng, proportional: bool) -> Platform {
    let d = Platform::default();
    let k: [f64; 6] = std::array::from_fn(|_| r.random_range(1.0e7..3.0e7));
    let xi = r.random_range(0.001..0.006);
    let delta: [f64; 6] =
        std::array::from_fn(|i| if proportional { k[i] * xi } else { k[i] * xi * r.random_range(0.3..2.0) });
    let legs = Legs::new(k, delta, d.legs().length_min(), d.legs().length_max()).unwrap();
    Platform::new("random", *d.base_joints(), *d.platform_joints(), random_payload(r), legs, *d.home()).unwrap()
}

/// The default platform with its damping scaled (ξ = 0.004 s × `scale`).
pub(crate) fn default_with_xi_scale(scale: f64) -> Platform {
    let p = Platform::default();
    let legs = p.legs().with_damping(p.legs().damping().unwrap().map(|d| d * scale)).unwrap();
    p.with_legs(legs).unwrap()
}

/// `|a − b| ≤ tol · max(|a|, |b|, floor)`.
#[track_caller]
pub(crate) fn assert_close(a: f64, b: f64, tol: f64, floor: f64, what: &str) {
    let scale = a.abs().max(b.abs()).max(floor);
    assert!((a - b).abs() <= tol * scale, "{what}: {a} vs {b} (rel err {:e})", (a - b).abs() / scale);
}
