"""Every bad value raises `StewartError` (a `ValueError`) and every wrong type `TypeError`,
with a message that names the argument and the value; no `PanicException` (or
`OverflowError`) reaches Python."""

from __future__ import annotations

import re

import numpy as np
import pytest

import stewart_vib as sv

P = sv.Platform.default()
HOME = [0.0, 0.0, 0.6, 0.0, 0.0, 0.0]


def bad_rotation():
    t = np.eye(4)
    t[0, 1] = 0.1
    return t


def mirror():
    t = np.eye(4)
    t[2, 2] = -1.0
    return t


def nan_dict():
    d = P.to_dict()
    d["payload"]["mass"] = float("nan")
    return d


def bad_inertia_dict():
    d = P.to_dict()
    d["payload"]["inertia"] = [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 5.0]]
    return d


CASES = [
    # poses
    ("short pose", lambda: P.stiffness([0.0, 0.0, 0.6]), "pose: must be a Pose or a sequence of 6 numbers", "(3,)"),
    ("2-d pose", lambda: P.inertia(np.zeros((2, 6))), "pose:", "(2, 6)"),
    ("NaN pose", lambda: P.leg_lengths([0, 0, np.nan, 0, 0, 0]), "pose[2] (z): must be a finite number", "NaN"),
    ("inf pose", lambda: P.modes([0, 0, 0.6, 0, np.inf, 0]), "pose[4] (pitch)", "inf"),
    ("NaN Pose", lambda: sv.Pose(0, 0, float("nan")), "pose z", "NaN"),
    ("poses 1-d", lambda: P.evaluate(np.zeros(6)), "poses: must be an (n, 6) float array", "(6,)"),
    ("poses (n, 5)", lambda: P.evaluate(np.zeros((4, 5))), "poses:", "(4, 5)"),
    ("NaN in poses", lambda: P.evaluate(np.array([HOME, [0, 0, 0.6, 0, np.nan, 0]])), "poses[1, 4] (pitch)", "NaN"),
    # frames
    ("frame name", lambda: P.stiffness(HOME, frame="world"), "frame: must be one of base, platform, com", "world"),
    ("frame shape", lambda: P.stiffness(HOME, frame=np.eye(3)), "frame: must be", "(3, 3)"),
    ("frame last row", lambda: P.inertia(HOME, frame=2 * np.eye(4)), "last row of a homogeneous matrix", "2.0"),
    ("frame not a rotation", lambda: P.damping(HOME, frame=bad_rotation()), "must be a rotation matrix", "RᵀR"),
    ("frame reflection", lambda: P.overdamping(HOME, frame=mirror()), "proper rotation", "det R = -1"),
    ("frame NaN", lambda: P.modes(HOME, frame=np.full((4, 4), np.nan)), "frame[0, 0]", "NaN"),
    ("evaluate frame", lambda: P.evaluate(np.array([HOME]), frame="cog"), "frame:", "cog"),
    ("sweep frame", lambda: P.sweep("x=0", frame=np.eye(3)), "frame:", "(3, 3)"),
    # grids, shards, columns, threads
    ("grid axis", lambda: P.sweep("q=0:1:3"), "grid axis: unknown axis", '"q"'),
    ("grid count", lambda: P.sweep("x=0:1:0"), "grid axis x: count must be >= 1", "0:1:0"),
    ("grid number", lambda: P.sweep("x=zero"), "grid axis x: is not a number", "zero"),
    ("grid syntax", lambda: P.sweep("x"), "NAME=VALUE", '"x"'),
    ("grid twice", lambda: P.sweep("x=0,x=1"), "is given twice", '"x"'),
    ("grid too large", lambda: P.sweep("x=0:1:10000,y=0:1:10000"), "grid: is too large", "100000000 poses"),
    ("shard order", lambda: P.sweep("x=0:1:3", shard="3/2"), "shard: must be K/N", "3/2"),
    ("shard zero", lambda: P.sweep("x=0:1:3", shard=(0, 2)), "shard: must be K/N", "0/2"),
    ("columns", lambda: P.sweep("x=0", columns="f7_hz"), "columns: unknown column", "f7_hz"),
    ("columns list", lambda: P.evaluate(np.array([HOME]), columns=["legs", "nope"]), "unknown column", "nope"),
    ("threads", lambda: P.sweep("x=0", threads=0), "threads: must be between 1 and 1024", "0"),
    ("threads negative", lambda: P.sweep("x=0", threads=-1), "threads: must be between 1 and 1024", "-1"),
    ("threads huge", lambda: P.evaluate(np.array([HOME]), threads=2**70), "threads: must be between", "1180591620717411303424"),
    ("threads too many", lambda: P.sweep("x=0", threads=100_000), "threads: must be between", "100000"),
    ("masked poses", lambda: P.evaluate(np.ma.masked_array([HOME], mask=[[0, 0, 1, 0, 0, 0]])), "poses: must not have masked", "1 masked entries"),
    ("masked pose", lambda: P.modes(np.ma.masked_array(HOME, mask=[0, 0, 0, 0, 0, 1])), "pose: must not have masked", "masked array"),
    ("unreachable pose", lambda: P.modes([0, 0, 2, 0, 0, 0]), "pose: is unreachable: leg 1", "[0.0, 0.0, 2.0"),
    ("pandas dtype backend", lambda: sv.sweep("x=0").to_pandas(dtype_backend="numpy"), "dtype_backend", "'numpy'"),
    # matrices
    ("eig shape", lambda: sv.eigenstiffnesses(np.eye(5)), "matrix: must be a symmetric 6×6", "(5, 5)"),
    ("eig asym", lambda: sv.eigenstiffnesses(np.arange(36.0).reshape(6, 6)), "matrix: must be symmetric", "|M − Mᵀ|"),
    ("eig NaN", lambda: sv.eigenstiffnesses(np.full((6, 6), np.nan)), "matrix[0, 0]", "NaN"),
    # platforms
    ("no file", lambda: sv.Platform.from_file("/nonexistent/hexapod.toml"), "could not read", "hexapod.toml"),
    ("dict field", lambda: sv.Platform.from_dict({"geometry": {}}), "platform dict:", "payload"),
    ("dict NaN", lambda: sv.Platform.from_dict(nan_dict()), "payload.mass: must be a finite number", "NaN"),
    ("dict inertia", lambda: sv.Platform.from_dict(bad_inertia_dict()), "triangle inequality", "payload.inertia"),
    ("json", lambda: sv.Platform.from_json("{"), "JSON error", "EOF"),
    ("symmetric gap", lambda: sv.Platform.symmetric(base_gap=3.0), "base_gap: must be in [0, 2π/3) rad", "3"),
    ("symmetric radius", lambda: sv.Platform.symmetric(base_radius=-1.0), "base_radius: must be > 0 m", "-1"),
    ("symmetric mass", lambda: sv.Platform.symmetric(mass=0.0), "payload.mass: must be > 0 kg", "0"),
    ("symmetric stiffness", lambda: sv.Platform.symmetric(stiffness=[1.0, 2.0]), "stiffness: must be one number", "(2,)"),
    ("symmetric damping", lambda: sv.Platform.symmetric(damping=-1.0), "legs.damping[0]: must be >= 0", "-1"),
    ("symmetric stroke", lambda: sv.Platform.symmetric(length_min=0.9, length_max=0.5), "legs.length_min", "0.9"),
    ("symmetric com", lambda: sv.Platform.symmetric(com=[0, 0]), "com: must be 3 numbers", "(2,)"),
    ("symmetric home", lambda: sv.Platform.symmetric(home=[0, 0, np.nan, 0, 0, 0]), "pose[2] (z)", "NaN"),
]


@pytest.mark.parametrize(("label", "call", "message", "value"), CASES, ids=[c[0] for c in CASES])
def test_bad_input_raises_stewart_error(label, call, message, value):
    with pytest.raises(sv.StewartError) as info:
        call()
    text = str(info.value)
    assert message in text, text
    assert value in text, text
    assert isinstance(info.value, ValueError)


TYPE_CASES = [
    ("text pose", lambda: P.damping("abcdef"), "pose: must be a Pose", "str"),
    ("number string pose", lambda: P.damping("1.5"), "pose: must be a Pose", "str"),
    ("complex pose", lambda: P.stiffness(np.array(HOME, complex)), "pose:", "complex"),
    ("None pose", lambda: P.stiffness(None), "pose:", "NoneType"),
    ("object poses", lambda: P.evaluate([[object()] * 6]), "poses:", "list"),
    ("shard type", lambda: P.sweep("x=0:1:3", shard=1.5), "shard: must be", "1.5"),
    ("columns type", lambda: P.sweep("x=0", columns=3), "columns: must be a string", "int"),
    ("columns item", lambda: P.sweep("x=0", columns=["legs", 3]), "columns: must be a string", "non-string"),
    ("threads float", lambda: P.sweep("x=0", threads=1.5), "threads: must be a whole number", "float"),
    ("threads str", lambda: P.evaluate(np.array([HOME]), threads="2"), "threads: must be a whole number", "str"),
    ("threads bool", lambda: P.sweep("x=0", threads=True), "threads: must be a whole number", "bool"),
    ("grid type", lambda: P.sweep(3), "grid", "int"),
    ("dict type", lambda: sv.Platform.from_dict([1, 2]), "platform dict: must be a dict", "list"),
    ("dict object", lambda: sv.Platform.from_dict({"name": {1, 2}}), "name: must be a dict, list", "set"),
    ("to_arrow type", lambda: sv.to_arrow(3), "columns: must be a dict", "int"),
]


@pytest.mark.parametrize(("label", "call", "message", "value"), TYPE_CASES, ids=[c[0] for c in TYPE_CASES])
def test_wrong_types_raise_type_error(label, call, message, value):
    """Python's convention: a wrong type raises TypeError (not StewartError, not OverflowError)."""
    with pytest.raises(TypeError) as info:
        call()
    text = str(info.value)
    assert not isinstance(info.value, ValueError)
    assert message in text, text
    assert value in text, text


def test_stewart_error_is_importable_and_documented():
    assert issubclass(sv.StewartError, ValueError)
    assert sv.StewartError.__module__ == "stewart_vib"
    assert "names the argument" in sv.StewartError.__doc__


EXTREME = [1e300, -1e300, 1e-300, 5e-324, 1e154, 1e20, 0.0]


@pytest.mark.parametrize("value", EXTREME)
def test_extreme_finite_inputs_never_panic(value):
    """Huge or tiny finite numbers give a result or a StewartError, never a PanicException
    (which is a BaseException: it would escape `except Exception`)."""
    calls = []
    for i in range(6):
        pose = np.array(HOME)
        pose[i] = value
        frame = np.eye(4)
        frame[i % 3, 3] = value
        calls += [
            lambda pose=pose: P.stiffness(pose, frame="com", check_stroke=False),
            lambda pose=pose: P.stiffness(pose),
            lambda pose=pose: P.modes(pose, check_stroke=False),
            lambda pose=pose: P.overdamping(pose, check_stroke=False),
            lambda pose=pose: P.analyze(pose, check_stroke=False),
            lambda pose=pose: P.analyze(pose),
            lambda pose=pose: P.evaluate(pose[None, :], columns="all"),
            lambda frame=frame: P.overdamping(HOME, frame=frame),
            lambda frame=frame: P.modes(HOME, frame=frame),
        ]
    calls.append(lambda: sv.eigenstiffnesses(np.full((6, 6), value)))
    calls.append(lambda: P.sweep(f"x={value}", columns="all"))
    calls.append(lambda: sv.Platform.symmetric(mass=value))
    calls.append(lambda: sv.Platform.symmetric(stiffness=value))
    general = P.to_dict()
    general["legs"]["damping"] = [value, 1e4, 2e4, 3e4, 4e4, 5e4]
    calls.append(lambda: sv.Platform.from_dict(general).modes(HOME))
    found = {}
    for k, call in enumerate(calls):
        try:
            result = call()
        except sv.StewartError:
            continue
        bad = nan_in(result, "result")
        if bad:
            found[k] = bad
    assert found == {}, f"NaN, or an infinity that is not a pitch or a condition number, with {value}: {found}"


# Where a result may be infinite and mean it: the pitch of a pure translation (a harmonic
# screw's, a principal screw's, the h*_m columns) and the condition number of singular legs.
INFINITE_MEANS_SOMETHING = re.compile(r"(pitches|\['h[1-6]_m'\]|condition_number)(\[\d+\])?$")


def nan_in(x, where: str, depth: int = 0) -> list[str]:
    """Where a result holds NaN, or an infinity where no infinity means anything
    (:data:`INFINITE_MEANS_SOMETHING`): its arrays (masked cells, i.e. nulls, aside), floats,
    dicts, sequences and public attributes, a few levels deep."""
    if depth > 4 or x is None or isinstance(x, (str, bytes, bool, int)):
        return []
    inf_ok = INFINITE_MEANS_SOMETHING.search(where) is not None
    if isinstance(x, float):
        return [where] if np.isnan(x) or (np.isinf(x) and not inf_ok) else []
    if isinstance(x, np.ma.MaskedArray):
        x = x.compressed()
    if isinstance(x, np.ndarray):
        if x.dtype.kind not in "fc":
            return []
        return [where] if np.isnan(x).any() or (np.isinf(x).any() and not inf_ok) else []
    if isinstance(x, dict):
        return [w for key, v in x.items() for w in nan_in(v, f"{where}[{key!r}]", depth + 1)]
    if isinstance(x, (list, tuple)):
        return [w for i, v in enumerate(x) for w in nan_in(v, f"{where}[{i}]", depth + 1)]
    out = []
    for name in dir(x):
        if name.startswith("_") or name in ("platform",):
            continue
        try:
            v = getattr(x, name)
        except Exception:  # noqa: BLE001 - a property that refuses (e.g. needs a grid)
            continue
        if not callable(v):
            out += nan_in(v, f"{where}.{name}", depth + 1)
    return out
