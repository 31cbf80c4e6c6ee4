"""The loaded platform (``[load]``) from Python against the independent numpy statics of
reference.py: leg forces T = −W⁻¹G (massless and massive legs), the loaded K against a
finite-difference Hessian of the total potential, and the read-only views."""

from __future__ import annotations

import numpy as np
import pytest
from generators import random_platform_dict, random_pose
from numpy.testing import assert_allclose

import reference as ref
import stewart_vib as sv


def random_load(rng) -> dict:
    return {
        "gravity": [float(v) for v in rng.normal(0.0, 1.0, 3) + [0.0, 0.0, -9.81]],
        "force": rng.normal(0.0, 400.0, 3).tolist(),
        "point": rng.normal(0.0, 0.1, 3).tolist(),
    }


def leg_mass(rng):
    m1, r1, m2, r2 = rng.uniform(0.5, 3.0, 6), rng.uniform(0.05, 0.2, 6), rng.uniform(0.5, 3.0, 6), rng.uniform(0.05, 0.2, 6)
    table = {
        "lower": {"mass": m1.tolist(), "com": r1.tolist(), "inertia": 1e-3},
        "upper": {"mass": m2.tolist(), "com": r2.tolist(), "inertia": 1e-3},
    }
    return table, (m1, r1, m2, r2)


@pytest.mark.parametrize("massive", [False, True])
def test_leg_forces_match_the_numpy_statics(rng, massive):
    for _ in range(4):
        d = random_platform_dict(rng)
        load = random_load(rng)
        d["load"] = load
        masses = None
        if massive:
            d["legs"]["mass"], masses = leg_mass(rng)
        p = sv.Platform.from_dict(d)
        m = ref.Model.from_dict(d)
        for _ in range(3):
            pose = random_pose(rng)
            want = ref.leg_forces(m, pose, load["gravity"], load["force"], load["point"], masses)
            got = p.leg_forces(pose)
            assert got is not None and got.shape == (6,)
            assert_allclose(got, want, rtol=0, atol=1e-9 * np.abs(want).max())
            a = p.analyze(pose, check_stroke=False)
            assert_allclose(a.leg_forces, want, rtol=0, atol=1e-9 * np.abs(want).max())
            assert a.stable is True and a.overloaded is False


def test_the_load_on_the_payload_alone_balances_its_wrench(rng):
    # the reference's statics against the wheel's leg wrenches: Σ Tᵢ wᵢ = −G (base frame)
    d = random_platform_dict(rng)
    load = random_load(rng)
    d["load"] = load
    p, m = sv.Platform.from_dict(d), ref.Model.from_dict(d)
    pose = random_pose(rng)
    t = p.leg_forces(pose)
    g = ref.load_wrench(m, pose, load["gravity"], load["force"], load["point"])
    assert_allclose(p.leg_wrenches(pose, "base") @ t, -g, rtol=0, atol=1e-9 * np.abs(g).max())


def test_loaded_stiffness_is_the_hessian_of_the_total_potential(rng):
    # soft legs, so that K_g is a sizeable part of K
    for _ in range(3):
        d = random_platform_dict(rng)
        d["legs"]["stiffness"] = [k * 2e-3 for k in d["legs"]["stiffness"]]
        d["legs"]["damping"] = [c * 2e-3 for c in d["legs"]["damping"]]
        load = random_load(rng)
        d["load"] = load
        p, m = sv.Platform.from_dict(d), ref.Model.from_dict(d)
        pose = random_pose(rng)
        hess = ref.loaded_potential_hessian(m, pose, load["gravity"], load["force"], load["point"], h=1e-5)
        a = p.analyze(pose, "base", check_stroke=False)
        scale = np.abs(hess).max()
        assert_allclose(a.stiffness, hess, rtol=0, atol=1e-7 * scale)
        kg = hess - ref.stiffness_base(m, pose)
        assert np.abs(kg).max() > 1e-3 * scale, "K_g is not negligible here"
        assert_allclose(a.geometric_stiffness, kg, rtol=0, atol=1e-7 * scale)


def test_views_and_the_unloaded_platform(rng):
    p = sv.Platform.default()
    assert p.load is None and p.legs.force_max is None
    assert p.leg_forces(p.home) is None
    a = p.analyze(p.home)
    assert a.stable is None and a.leg_forces is None and a.geometric_stiffness is None and a.overloaded is False
    d = p.to_dict()
    d["load"] = {"gravity": [0.0, 0.0, -9.81], "force": [10.0, 0.0, -50.0]}
    d["legs"]["force_max"] = [1e3, 2e3, 3e3, 4e3, 5e3, 6e3]
    q = sv.Platform.from_dict(d)
    assert_allclose(q.load.gravity, [0.0, 0.0, -9.81])
    assert_allclose(q.load.force, [10.0, 0.0, -50.0])
    assert q.load.point is None and not q.load.is_zero
    assert_allclose(q.legs.force_max, [1e3, 2e3, 3e3, 4e3, 5e3, 6e3])
    t = q.leg_forces(q.home)
    a = q.analyze(q.home)
    assert a.stable is True
    assert a.overloaded == bool(np.any(np.abs(t) > q.legs.force_max))
    # a limit below the largest force: overloaded, not reachable
    d["legs"]["force_max"] = float(0.5 * np.abs(t).max())
    a = sv.Platform.from_dict(d).analyze(q.home, check_stroke=False)
    assert a.overloaded is True and a.reachable is False


ISOLATOR = str(__import__("pathlib").Path(__file__).resolve().parents[3] / "examples" / "pneumatic-isolator.toml")
TILTS = "z=0.55:0.7:7,roll=-20:20:9,x=-0.02:0.02:3"


def test_a_loaded_sweep_carries_the_load_columns_and_their_summary():
    """The isolator buckles at its low, tilted poses: the sweep's default columns hold the
    `load` group, and the summary's unstable count, overloaded count and largest leg force
    are those of the columns counted here with numpy; they survive pickling and merging."""
    import pickle

    p = sv.Platform.from_file(ISOLATOR)
    r = p.sweep(TILTS)
    for c in ["stable", "overloaded"] + [f"leg_force{i}_n" for i in range(1, 7)]:
        assert c in r, c
    reach = np.asarray(r["reachable"])
    stable = np.ma.filled(r["stable"], True)
    unstable = int(np.sum(reach & ~stable))
    forces = np.column_stack([np.ma.filled(r[f"leg_force{i}_n"], 0.0) for i in range(1, 7)])[reach]
    s = r.summary()
    assert unstable > 0 and s.unstable == unstable
    assert s.overloaded == int(np.sum(np.asarray(r["overloaded"]))) == 0
    big = forces.flat[np.argmax(np.abs(forces))]
    assert s.max_leg_force_n == big
    # no NaN where a value is claimed; nulls where unstable
    for name in r:
        col = r[name]
        if isinstance(col, np.ma.MaskedArray) and col.dtype.kind == "f":
            assert not np.any(np.isnan(np.ma.compressed(col))), name
    f_min = r["f_min_hz"]
    assert np.all(np.ma.getmaskarray(f_min)[reach & ~stable])
    back = pickle.loads(pickle.dumps(s))
    assert back == s and back.unstable == unstable and back.max_leg_force_n == big
    # two halves merged are the whole
    n = len(sv.Grid(TILTS, p))
    a, b = p.sweep(TILTS, shard=(1, 2)).summary(), p.sweep(TILTS, shard=(2, 2)).summary()
    assert a.merge(b) == s and n == 63 * 3
    assert "unstable under the load" in str(s)
