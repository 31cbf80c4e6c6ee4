"""Constructors and read-only properties of `Platform`, `Pose`, `Payload`, `Legs`."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from generators import random_platform_dict
from numpy.testing import assert_allclose, assert_array_equal

import reference as ref
import stewart_vib as sv


def test_version():
    assert isinstance(sv.__version__, str) and sv.__version__.count(".") == 2


def test_default_platform_properties():
    p = sv.Platform.default()
    a, b = ref.symmetric_joints(0.5, 0.3, 20.0, 20.0)
    assert_allclose(p.base_joints, a, atol=1e-15)
    assert_allclose(p.platform_joints, b, atol=1e-15)
    assert p.payload.mass == 50.0
    assert_array_equal(p.payload.com, [0.0, 0.0, 0.05])
    assert_array_equal(p.payload.inertia, np.diag([2.0, 2.0, 3.5]))
    assert_allclose(p.payload.principal_moments, [2.0, 2.0, 3.5])
    assert_array_equal(p.legs.stiffness, np.full(6, 2e7))
    assert_array_equal(p.legs.damping, np.full(6, 8e4))
    assert (p.legs.length_min, p.legs.length_max) == (0.55, 0.85)
    assert p.legs.proportional_xi == pytest.approx(4e-3)
    assert p.home == sv.Pose(z=0.6)
    assert p.name == "default-6-6"
    # read-only: properties have no setter, and returned arrays are copies
    with pytest.raises(AttributeError):
        p.base_joints = np.zeros((6, 3))
    p.base_joints[0, 0] = 99.0
    assert p.base_joints[0, 0] == pytest.approx(a[0, 0])


def test_symmetric_generator_is_the_default_platform_with_its_stroke():
    p = sv.Platform.symmetric(length_min=0.55, length_max=0.85, name="default-6-6")
    assert p == sv.Platform.default()
    q = sv.Platform.symmetric(0.6, 0.25, math.radians(30), math.radians(10), stiffness=np.arange(1, 7) * 1e7, damping=1e5)
    a, b = ref.symmetric_joints(0.6, 0.25, 30.0, 10.0)
    assert_allclose(q.base_joints, a, atol=1e-14)
    assert_allclose(q.platform_joints, b, atol=1e-14)
    assert_array_equal(q.legs.stiffness, np.arange(1, 7) * 1e7)
    assert q.legs.proportional_xi is None and q.legs.length_min is None


def test_symmetric_stands_at_the_home_given():
    """The home pose is kept as given (radians, not through degrees), and only it is checked
    against the stroke: the default home (z = 0.6 m) is outside this one."""
    home = [0.0, 0.01, 1.0, 0.1, 0.0, -0.2]
    p = sv.Platform.symmetric(length_min=0.9, length_max=1.1, home=home)
    assert_array_equal(p.home.rotation, sv.Pose(*home).rotation)
    assert_array_equal(p.home.position, home[:3])
    assert p.reachable(home) and not p.reachable([0, 0, 0.6, 0, 0, 0])
    with pytest.raises(sv.StewartError, match="outside its stroke"):
        sv.Platform.symmetric(length_min=0.9, length_max=1.1)


def test_dict_json_file_and_pickle_round_trips(tmp_path, rng):
    d = random_platform_dict(rng, "general", stroke=True)
    p = sv.Platform.from_dict(d)
    assert_allclose(p.base_joints, d["geometry"]["base_joints"])
    assert_allclose(p.payload.inertia, d["payload"]["inertia"], atol=1e-15)
    assert sv.Platform.from_dict(p.to_dict()) == p
    assert sv.Platform.from_json(p.to_json()) == p
    assert pickle.loads(pickle.dumps(p)) == p
    path = tmp_path / "p.json"
    path.write_text(p.to_json())
    assert sv.Platform.from_file(path) == p
    assert sv.Platform.from_file(str(path)) == p
    # numpy arrays are accepted where the file has lists
    d2 = dict(d, payload=dict(d["payload"], inertia=np.array(d["payload"]["inertia"]), mass=np.float64(d["payload"]["mass"])))
    assert sv.Platform.from_dict(d2) == p


def test_from_file_toml(tmp_path):
    path = tmp_path / "hexapod.toml"
    path.write_text(
        """
name = "toml-6-6"
[geometry.symmetric]
base_radius = 0.5
platform_radius = 0.3
base_gap_deg = 20
platform_gap_deg = 20
[payload]
mass = 50.0
com = [0.0, 0.0, 0.05]
inertia = [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.5]]
[legs]
stiffness = 2.0e7
damping = 8.0e4
length_min = 0.55
length_max = 0.85
[home]
position = [0.0, 0.0, 0.6]
"""
    )
    p = sv.Platform.from_file(path)
    assert p.name == "toml-6-6"
    assert_allclose(p.stiffness(p.home), sv.Platform.default().stiffness(p.home), rtol=1e-15)


def test_pose():
    pose = sv.Pose(0.1, -0.2, 0.6, 0.01, -0.02, 0.3)
    assert_array_equal(pose.to_array(), [0.1, -0.2, 0.6, 0.01, -0.02, 0.3])
    assert (pose.x, pose.yaw) == (0.1, 0.3)
    assert_array_equal(pose.position, [0.1, -0.2, 0.6])
    assert_allclose(pose.rotation, ref.rotation(pose.to_array()), atol=1e-15)
    assert sv.Pose.from_array(np.array([0.1, -0.2, 0.6, 0.01, -0.02, 0.3])) == pose
    assert pickle.loads(pickle.dumps(pose)) == pose
    assert hash(pose) == hash(sv.Pose.from_array(pose.to_array()))
    assert "Pose(x=0.1" in repr(pose)


def test_result_objects_are_read_only():
    p = sv.Platform.default()
    m = p.modes(p.home)
    with pytest.raises(AttributeError):
        m.frequencies_rad_s = np.zeros(6)
    o = p.overdamping(p.home)
    assert "Overdamping(min_eig=" in repr(o) and "True" in repr(o)
    a = p.analyze(p.home)
    assert a.reachable and not a.singular
    assert_allclose(a.inertia, np.diag([2.0, 2.0, 3.5, 50.0, 50.0, 50.0]), atol=1e-12)
    assert_allclose(a.frame, p.frame_matrix(p.home, "com"))
