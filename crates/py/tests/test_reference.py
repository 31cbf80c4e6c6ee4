"""The wheel against the independent numpy/scipy model of `reference.py`: K, D, N in every
kind of frame, frequencies vs `scipy.linalg.eigh(K, N)`, the 12 damped eigenvalues vs
`scipy.linalg.eig` of the first-order form, over-damping and eigenstiffnesses."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from generators import random_frame, random_platform_dict, random_pose
from numpy.testing import assert_allclose

import reference as ref
import stewart_vib as sv

DAMPINGS = ["proportional", "general", "light"]


def close(actual, expected, rtol=1e-9):
    """Entry-wise, relative to the largest entry (matrices mix units and have tiny entries)."""
    expected = np.asarray(expected)
    assert_allclose(actual, expected, rtol=rtol, atol=rtol * np.abs(expected).max())


def frames(rng):
    return ["base", "platform", "com", random_frame(rng), random_frame(rng)]


@pytest.mark.parametrize("damping", DAMPINGS)
def test_matrices_match_reference_at_random_poses_and_frames(rng, damping):
    for _ in range(4):
        d = random_platform_dict(rng, damping)
        p, m = sv.Platform.from_dict(d), ref.Model.from_dict(d)
        for _ in range(5):
            pose = random_pose(rng)
            for frame in frames(rng):
                k, dd, n = ref.matrices(m, pose, frame)
                close(p.stiffness(pose, frame=frame), k)
                close(p.damping(pose, frame=frame), dd)
                close(p.inertia(pose, frame=frame), n)
                t = ref.frame_at(m, pose, frame)
                close(p.frame_matrix(pose, frame=frame), t, rtol=1e-12)
                close(p.leg_wrenches(pose, frame=frame), ref.twist_to_base(t).T @ ref.leg_wrenches(m, pose))
            close(p.leg_lengths(pose), ref.leg_lengths(m, pose), rtol=1e-12)


def test_a_pose_object_equals_its_six_numbers(rng):
    p = sv.Platform.from_dict(random_platform_dict(rng))
    a = random_pose(rng)
    pose = sv.Pose(*a)
    assert_allclose(p.stiffness(pose, frame="com"), p.stiffness(a, frame="com"), rtol=0, atol=0)
    assert_allclose(p.inertia(tuple(a)), p.inertia(list(a)), rtol=0, atol=0)
    assert_allclose(pose.rotation, ref.rotation(a), rtol=0, atol=1e-15)
    assert_allclose(pose.matrix, ref.homogeneous(ref.rotation(a), a[:3]), rtol=0, atol=1e-15)


@pytest.mark.parametrize("damping", DAMPINGS)
def test_frequencies_match_generalised_eigh(rng, damping):
    for _ in range(4):
        d = random_platform_dict(rng, damping)
        p, m = sv.Platform.from_dict(d), ref.Model.from_dict(d)
        for _ in range(5):
            pose = random_pose(rng)
            k, _, n = ref.matrices(m, pose, "base")
            mu = ref.frequencies_rad_s(k, n)
            for frame in ["base", "com", random_frame(rng)]:
                modes = p.modes(pose, frame=frame)
                assert_allclose(modes.frequencies_rad_s, mu, rtol=1e-9)
                assert_allclose(modes.frequencies_hz, mu / (2 * np.pi), rtol=1e-9)
                # the harmonic screws solve K s = μ² N s in the frame asked for, sᵀNs = 1
                kf, _, nf = ref.matrices(m, pose, frame)
                s = modes.harmonic_screws
                scale = np.abs(kf).max()
                assert_allclose(kf @ s, nf @ s * mu**2, rtol=0, atol=1e-7 * scale)
                assert_allclose(s.T @ nf @ s, np.eye(6), rtol=0, atol=1e-8)
                # deterministic sign: the largest-|·| entry of each screw is positive
                assert np.all(s[np.argmax(np.abs(s), axis=0), range(6)] > 0)


def assert_eigenvalues(actual, expected, rtol=1e-8):
    expected = np.asarray(expected)
    scale = np.abs(expected).max()
    assert actual.shape == (12,) and actual.dtype == np.complex128
    assert_allclose(ref.match(actual, expected), expected, rtol=0, atol=rtol * scale)
    # sorted by real part, then imaginary part
    key = [(round(z.real / scale, 9), z.imag) for z in actual]
    assert key == sorted(key)


@pytest.mark.parametrize("damping", DAMPINGS)
def test_twelve_eigenvalues_match_first_order_form(rng, damping):
    for _ in range(4):
        d = random_platform_dict(rng, damping)
        p, m = sv.Platform.from_dict(d), ref.Model.from_dict(d)
        for _ in range(5):
            pose = random_pose(rng)
            k, dd, n = ref.matrices(m, pose, "base")
            lam = ref.eigenvalues12(k, dd, n)
            modes = p.modes(pose)
            assert_eigenvalues(modes.eigenvalues, lam)
            assert modes.decay_min_per_s == pytest.approx(-lam.real.max(), rel=1e-8)
            mu = ref.frequencies_rad_s(k, n)
            if damping == "proportional":
                xi = 4e-3
                assert modes.proportional_xi == pytest.approx(xi, rel=1e-12)
                assert_allclose(modes.damping_ratios, xi * mu / 2, rtol=1e-9)
            else:
                assert modes.proportional_xi is None
            if damping == "light":
                # every mode oscillates: ζ = −Re λ / |λ| per conjugate pair, by |λ|
                upper = lam[lam.imag > 0]
                assert len(upper) == 6
                upper = upper[np.argsort(np.abs(upper))]
                assert_allclose(modes.damping_ratios, -upper.real / np.abs(upper), rtol=1e-7)
                assert modes.zeta_min == pytest.approx((-upper.real / np.abs(upper)).min(), rel=1e-7)


def test_default_platform_at_home_matches_reference_and_the_readme():
    """The default platform at its home pose against the reference model of its file's
    values: legs, f_min (generalised eigh), ζ_min (ξμ₁/2, proportional damping), margin
    (ξ²μ₁² − 4); and the README's numbers (*The platform file*) are the reference's, to the
    digits it gives."""
    p = sv.Platform.default()
    d = p.to_dict()
    m = ref.Model.from_dict(d)
    pose = [*d["home"]["position"], *np.radians(d["home"]["rpy_deg"])]  # the file's home
    home = p.home
    legs = ref.leg_lengths(m, pose)
    k, _, n = ref.matrices(m, pose, "base")
    mu = ref.frequencies_rad_s(k, n)[0]
    xi = float(m.delta[0] / m.k[0])
    assert np.all(m.delta == xi * m.k)  # proportional
    f_min, zeta_min, margin = mu / (2 * np.pi), xi * mu / 2, xi**2 * mu**2 - 4
    assert_allclose(p.leg_lengths(home), legs, rtol=1e-12)
    modes = p.modes(home)
    assert modes.frequencies_hz[0] == pytest.approx(f_min, rel=1e-9)
    assert modes.zeta_min == pytest.approx(zeta_min, rel=1e-9)
    o = p.overdamping(home)
    assert o.margin == pytest.approx(margin, rel=1e-8)
    assert o.overdamped and margin > 0
    readme = (Path(__file__).resolve().parents[3] / "README.md").read_text().replace("\n", " ")
    said = (
        f"legs are {legs[0]:.4f} m long, `f_min = {f_min:.2f} Hz`, `zeta_min = {zeta_min:.4f}` and "
        f"`margin = {margin:.3f}`"
    )
    assert len({f"{x:.4f}" for x in legs}) == 1
    assert said in readme, f"the README does not say: {said}"


@pytest.mark.parametrize("damping", DAMPINGS)
def test_overdamping_matches_reference(rng, damping):
    xi = 4e-3
    for _ in range(4):
        d = random_platform_dict(rng, damping)
        p, m = sv.Platform.from_dict(d), ref.Model.from_dict(d)
        for _ in range(5):
            pose = random_pose(rng)
            k, dd, n = ref.matrices(m, pose, "base")
            mu = ref.frequencies_rad_s(k, n)
            lam = ref.eigenvalues12(k, dd, n)
            for frame in ["com", "base", random_frame(rng)]:
                o = p.overdamping(pose, frame=frame)
                assert o.xi_req_s == pytest.approx(2 / mu[0], rel=1e-9)
                if damping == "proportional":
                    kf, _, nf = ref.matrices(m, pose, frame)
                    mat = xi**2 * kf - 4 * nf
                    least = np.linalg.eigvalsh(mat)[0]
                    assert o.min_eig == pytest.approx(least, rel=1e-7, abs=1e-9 * np.abs(mat).max())
                    margin = xi**2 * mu[0] ** 2 - 4
                    assert o.margin == pytest.approx(margin, rel=1e-8, abs=1e-10)
                    assert o.overdamped == (margin > 0)
                    assert np.sign(o.min_eig) == np.sign(margin)  # Sylvester: the sign is frame-invariant
                else:
                    assert o.min_eig is None and o.margin is None
                    assert o.overdamped == ref.duffin_overdamped(k, dd, n, lam)


def test_overdamping_sees_both_verdicts(rng):
    """The random heavy-damping platforms are over-damped at some poses and not at others, so
    the comparison above checks both branches."""
    seen = set()
    for damping in ["proportional", "general"]:
        for _ in range(6):
            d = random_platform_dict(rng, damping)
            d["legs"]["damping"] = (np.array(d["legs"]["damping"]) * rng.uniform(0.6, 1.6)).tolist()
            p = sv.Platform.from_dict(d)
            for _ in range(4):
                seen.add((damping, p.overdamping(random_pose(rng)).overdamped))
    assert seen == {("proportional", True), ("proportional", False), ("general", True), ("general", False)}


def test_eigenstiffnesses_match_reference(rng):
    q0 = np.block([[np.zeros((3, 3)), np.eye(3)], [np.eye(3), np.zeros((3, 3))]])
    d = random_platform_dict(rng)
    p, m = sv.Platform.from_dict(d), ref.Model.from_dict(d)
    cases = [np.eye(6), -np.eye(6)]
    for _ in range(6):
        k, _, n = ref.matrices(m, random_pose(rng), "com")
        cases.append(k)
        cases.append(4e-3**2 * k - 4 * n)
    for mat in cases:
        e = sv.eigenstiffnesses(mat)
        gamma = np.linalg.eigvals(q0 @ mat)
        scale = np.abs(gamma).max()
        assert_allclose(ref.match(e.values, gamma), gamma, rtol=0, atol=1e-9 * scale)
        assert e.positive_definite == bool(np.linalg.eigvalsh(mat).min() > 0)
        if e.screws is not None:
            s = e.screws
            # M s = γ Q₀ s, unit columns, mutually reciprocal (sᵢᵀ Q₀ sⱼ = 0, i ≠ j)
            g = e.values.real
            assert_allclose(mat @ s, q0 @ s * g, rtol=0, atol=1e-8 * np.abs(mat).max())
            assert_allclose(np.linalg.norm(s, axis=0), 1.0, rtol=1e-12)
            r = s.T @ q0 @ s
            assert_allclose(r - np.diag(np.diag(r)), 0.0, atol=1e-8)
    # the trap: −I has three positive and three negative γ and is not positive definite
    e = sv.eigenstiffnesses(-np.eye(6))
    assert (e.values.real > 0).sum() == 3 and not e.positive_definite
    assert sv.eigenstiffnesses(np.eye(6)).positive_definite
