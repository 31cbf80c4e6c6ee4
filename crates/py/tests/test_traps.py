"""Inputs that used to give a wrong answer without a word: tables read by position, masked
entries read from under the mask, unreachable poses analysed, frames that differ between
methods, `columns=` that only added, DataFrames whose schema changed. Every expected value is
computed another way (from the input table, the per-pose methods, numpy)."""

from __future__ import annotations

import pickle

import numpy as np
import pandas as pd
import polars as pl
import pyarrow as pa
import pytest
from generators import random_frame, random_platform_dict, random_pose
from numpy.testing import assert_allclose, assert_array_equal

import stewart_vib as sv

P = sv.Platform.default()
POSE_COLUMNS = ["x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg"]
API_NAMES = ["x", "y", "z", "roll", "pitch", "yaw"]
HOME = [0.0, 0.0, 0.6, 0.0, 0.0, 0.0]
FAR = [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]  # every leg longer than the stroke


def f_min_of(p: sv.Platform, poses_rad: np.ndarray) -> np.ndarray:
    """f_min by the per-pose method, NaN where unreachable."""
    return np.array([p.modes(q).frequencies_hz[0] if p.reachable(q) else np.nan for q in poses_rad])


def small_sweep() -> sv.Result:
    return P.sweep("x=-0.05:0.05:3,pitch=-4:4:3,yaw=-10:10:3")


def as_radians(table) -> np.ndarray:
    return np.column_stack(
        [table["x_m"], table["y_m"], table["z_m"], *(np.radians(table[c]) for c in POSE_COLUMNS[3:])]
    )


# ---- 1. tables are read by column name ----------------------------------------------------------


def test_the_sweeps_own_dataframe_evaluates_to_the_same_poses():
    s = small_sweep()
    df = pd.DataFrame(s)[POSE_COLUMNS]
    e = P.evaluate(df)
    for c in POSE_COLUMNS:
        # degrees in, degrees out: the grid values exactly
        assert_array_equal(e[c], df[c].to_numpy(), err_msg=c)
    assert_allclose(np.ma.filled(e["f_min_hz"], np.nan), f_min_of(P, as_radians(s)), rtol=1e-9)


@pytest.mark.parametrize("kind", ["pandas", "polars", "pyarrow", "dict", "result"])
def test_table_columns_in_any_order_are_read_by_name(kind):
    s = small_sweep()
    order = ["yaw_deg", "pitch_deg", "pose_id", "roll_deg", "z_m", "f_min_hz", "y_m", "x_m"]
    data = {c: np.asarray(s[c]) for c in order}
    table = {
        "pandas": lambda: pd.DataFrame(data),
        "polars": lambda: pl.DataFrame(data),
        "pyarrow": lambda: pa.table(data),
        "dict": lambda: data,
        "result": lambda: s,
    }[kind]()
    e = P.evaluate(table)
    for c in POSE_COLUMNS:
        assert_array_equal(e[c], s[c], err_msg=c)
    assert_allclose(np.ma.filled(e["f_min_hz"], np.nan), f_min_of(P, as_radians(s)), rtol=1e-9)


def test_api_names_are_radians_unless_degrees(rng):
    poses = np.array([random_pose(rng) for _ in range(20)])
    shuffled = [5, 2, 0, 4, 1, 3]
    df = pd.DataFrame({API_NAMES[i]: poses[:, i] for i in shuffled})
    e = P.evaluate(df)
    assert_allclose(e["x_m"], poses[:, 0], rtol=0, atol=0)
    assert_allclose(e["yaw_deg"], np.degrees(poses[:, 5]), rtol=1e-15)
    assert_allclose(np.ma.filled(e["f_min_hz"], np.nan), f_min_of(P, poses), rtol=1e-9)
    deg = df.copy()
    for c in ["roll", "pitch", "yaw"]:
        deg[c] = np.degrees(deg[c])
    e_deg = P.evaluate(deg, degrees=True)
    assert_allclose(np.ma.filled(e_deg["f_min_hz"], np.nan), f_min_of(P, poses), rtol=1e-9)
    assert_allclose(e_deg["yaw_deg"], np.degrees(poses[:, 5]), rtol=1e-15)


def test_degrees_for_a_plain_array(rng):
    poses = np.array([random_pose(rng) for _ in range(10)])
    deg = poses.copy()
    deg[:, 3:] = np.degrees(deg[:, 3:])
    e = P.evaluate(deg, degrees=True)
    assert_array_equal(e["roll_deg"], deg[:, 3])
    assert_allclose(np.ma.filled(e["f_min_hz"], np.nan), f_min_of(P, poses), rtol=1e-9)
    # a plain array keeps its meaning: radians
    assert_allclose(P.evaluate(poses)["yaw_deg"], np.degrees(poses[:, 5]), rtol=1e-15)


@pytest.mark.parametrize(
    ("table", "message"),
    [
        (lambda: pd.DataFrame(np.tile(HOME, (3, 1))), "missing x_m"),  # columns 0..5
        (lambda: pd.DataFrame(np.tile(HOME, (3, 1)), columns=list("abcdef")), "read by column name"),
        (lambda: pd.DataFrame({**{c: [0.0] for c in POSE_COLUMNS}, **{c: [0.0] for c in API_NAMES}}), "not both"),
        (lambda: pd.DataFrame({"x_m": [0.0], "y_m": [0.0], "z_m": [0.6], "roll": [0.0], "pitch": [0.0], "yaw": [0.0]}), "missing roll_deg"),
        (lambda: {c: [0.0, 0.0] if c != "z_m" else [0.6] for c in POSE_COLUMNS}, "as many rows"),
        (lambda: pd.DataFrame({c: [np.nan] if c == "z_m" else [0.0] for c in POSE_COLUMNS}), 'poses["z_m"][0]'),
    ],
)  # fmt: skip
def test_other_tables_are_refused(table, message):
    with pytest.raises(sv.StewartError, match="poses") as info:
        P.evaluate(table())
    assert message in str(info.value)


# ---- 2. masked arrays -----------------------------------------------------------------------------


def test_masked_entries_are_refused_not_read_from_under_the_mask():
    poses = np.tile(HOME, (4, 1))
    poses[2, 2] = 2.0  # unreachable: would be a null row if read
    m = np.zeros_like(poses, dtype=bool)
    m[2, 2] = True
    with pytest.raises(sv.StewartError, match="1 masked entries"):
        P.evaluate(np.ma.masked_array(poses, mask=m))
    # a masked array without masked entries is its data
    e = P.evaluate(np.ma.masked_array(np.tile(HOME, (2, 1)), mask=False))
    assert_allclose(e["f_min_hz"], P.modes(HOME).frequencies_hz[0], rtol=1e-9)
    with pytest.raises(sv.StewartError, match="masked"):
        P.stiffness(np.ma.masked_array(HOME, mask=[1, 0, 0, 0, 0, 0]))
    # masked pose columns of a table too
    s = small_sweep()
    table = {c: np.ma.masked_array(s[c], mask=np.arange(len(s[c])) == 1) for c in POSE_COLUMNS}
    with pytest.raises(sv.StewartError, match=r'poses\["x_m"\]'):
        P.evaluate(table)


# ---- 3. the stroke, one rule for the per-pose calls ----------------------------------------------


PER_POSE = ["leg_wrenches", "stiffness", "damping", "inertia", "modes", "overdamping", "analyze"]


@pytest.mark.parametrize("method", PER_POSE)
def test_per_pose_calls_raise_outside_the_stroke(method):
    assert not P.reachable(FAR)
    lengths = P.leg_lengths(FAR)
    assert (lengths > P.legs.length_max).all()  # why: computed independently of `reachable`
    with pytest.raises(sv.StewartError, match="unreachable") as info:
        getattr(P, method)(FAR)
    assert f"{lengths[0]}" in str(info.value)
    getattr(P, method)(FAR, check_stroke=False)  # the model's numbers anyway
    getattr(P, method)(HOME)


def test_check_stroke_false_says_unreachable_and_the_sweep_agrees():
    a = P.analyze(FAR, check_stroke=False)
    assert not a.reachable
    assert P.analyze(HOME).reachable
    row = P.evaluate(np.array([HOME, FAR]))
    assert_array_equal(row["reachable"], [True, False])
    assert row["f_min_hz"].mask.tolist() == [False, True]
    # where the per-pose call answers, the sweep has the same value
    assert_allclose(row["f_min_hz"][0], P.modes(HOME).frequencies_hz[0], rtol=1e-12)


# ---- 4. one default frame --------------------------------------------------------------------------


def test_one_default_frame_com_everywhere(rng):
    p = sv.Platform.from_dict(random_platform_dict(rng))
    pose = random_pose(rng)
    a = p.analyze(pose)
    com = p.frame_matrix(pose, "com")
    assert_array_equal(p.frame_matrix(pose), com)
    assert_array_equal(a.frame, com)
    for name in ["stiffness", "damping", "inertia"]:
        assert_allclose(getattr(p, name)(pose), getattr(a, name), rtol=1e-12, atol=0, err_msg=name)
        assert_allclose(getattr(p, name)(pose), getattr(p, name)(pose, frame="com"), rtol=0, atol=0, err_msg=name)
    assert_allclose(p.leg_wrenches(pose), a.wrenches, rtol=1e-12, atol=1e-15)
    assert_allclose(p.modes(pose).harmonic_screws, a.modes.harmonic_screws, rtol=1e-12, atol=1e-12)
    assert_allclose(p.modes(pose).harmonic_screws, p.modes(pose, frame="com").harmonic_screws, rtol=0, atol=0)
    assert p.overdamping(pose).min_eig == a.overdamping.min_eig
    e = p.evaluate(pose[None, :])
    assert_allclose(e["min_eig"][0], p.overdamping(pose, frame="com").min_eig, rtol=1e-9)
    # and it is the com frame, not the base frame: N is block diagonal about the centre of mass
    n = p.inertia(pose)
    assert_allclose(n[:3, 3:], 0, atol=1e-9)


# ---- 5. columns= selects ---------------------------------------------------------------------------


def test_columns_gives_the_pose_columns_and_what_was_asked(rng):
    poses = np.array([random_pose(rng) for _ in range(8)])
    e = P.evaluate(poses, columns=["f_min_hz"])
    assert list(e) == ["pose_id", *POSE_COLUMNS, "f_min_hz"]
    assert_allclose(np.ma.filled(e["f_min_hz"], np.nan), f_min_of(P, poses), rtol=1e-9)
    e = P.evaluate(poses, columns="f2_hz,l3_m")
    assert list(e) == ["pose_id", *POSE_COLUMNS, "l3_m", "f2_hz"]  # canonical order
    assert_allclose(e["l3_m"], [P.leg_lengths(q)[2] for q in poses], rtol=1e-12)
    s = P.sweep("x=-0.1:0.1:3", columns="legs")
    assert list(s) == ["pose_id", *POSE_COLUMNS, *[f"l{i}_m" for i in range(1, 7)], *[f"k{i}_n_per_m" for i in range(1, 7)]]
    default = [n for n, _, _ in sv.column_info()]
    assert list(P.sweep("x=0", columns="default")) == default == list(P.sweep("x=0"))
    assert list(P.sweep("x=0", columns="default,legs"))[: len(default)] == default


# ---- 6. to_arrow keeps the schema whatever the container ------------------------------------------


def mixed() -> sv.Result:
    """Unreachable rows (nulls in every analysis column, bools included)."""
    return P.sweep("x=-0.1:0.1:3,z=0.4:0.8:5", columns="all")


@pytest.mark.parametrize(
    "convert",
    [pd.DataFrame, pl.DataFrame, lambda r: r.to_pandas(), lambda r: r.to_pandas("pyarrow"), lambda r: sv.to_arrow(r)],
    ids=["pandas", "polars", "pandas-nullable", "pandas-arrow", "arrow"],
)
def test_to_arrow_of_a_dataframe_keeps_the_schema(convert):
    r = mixed()
    reach = np.asarray(r["reachable"])
    assert reach.any() and not reach.all()
    want = pa.schema(
        [pa.field(n, {"uint64": pa.uint64(), "float64": pa.float64(), "bool": pa.bool_()}[t], nullable=null)
         for n, t, null in sv.column_info("all")]
    )  # fmt: skip
    t = sv.to_arrow(convert(r))
    assert t.schema.remove_metadata() == want
    for name, col in r.items():
        got = t.column(name)
        assert_array_equal(got.is_null().to_numpy(zero_copy_only=False), np.ma.getmaskarray(col), err_msg=name)
        valid = ~np.ma.getmaskarray(col)
        assert_array_equal(got.to_numpy(zero_copy_only=False)[valid], np.ma.getdata(col)[valid], err_msg=name)


def test_to_arrow_refuses_nulls_in_a_never_null_column():
    df = pd.DataFrame(small_sweep())
    df.loc[1, "x_m"] = np.nan
    with pytest.raises(sv.StewartError, match=r"columns\['x_m'\]: must have no nulls"):
        sv.to_arrow(df)


# ---- 9. pandas-native nullable columns --------------------------------------------------------------


def test_to_pandas_has_nullable_dtypes_and_boolean_masks_work():
    r = mixed()
    df = r.to_pandas()
    assert str(df["overdamped"].dtype) == "boolean" and str(df["singular"].dtype) == "boolean"
    assert str(df["f_min_hz"].dtype) == "Float64"
    assert df["pose_id"].dtype == np.uint64 and df["reachable"].dtype == bool and df["x_m"].dtype == np.float64
    over = np.ma.filled(r["overdamped"], False)
    assert 0 < over.sum() < len(over)
    assert_array_equal(df[df.overdamped]["pose_id"].to_numpy(), np.flatnonzero(over))
    assert_array_equal(df["f_min_hz"].isna().to_numpy(), ~np.asarray(r["reachable"]))
    valid = np.asarray(r["reachable"])
    assert_array_equal(df["f_min_hz"].to_numpy(dtype=float, na_value=np.nan)[valid], r["f_min_hz"].compressed())
    da = r.to_pandas(dtype_backend="pyarrow")
    assert isinstance(da["overdamped"].dtype, pd.ArrowDtype)
    assert_array_equal(da[da.overdamped]["pose_id"].to_numpy(), np.flatnonzero(over))
    pf = r.to_polars()
    assert pf["overdamped"].null_count() == (~valid).sum()


# ---- 13. smaller ------------------------------------------------------------------------------------


def test_results_pickle(rng):
    p = sv.Platform.from_dict(random_platform_dict(rng, "general"))
    pose = random_pose(rng)
    for frame in [None, "base", random_frame(rng)]:
        m = p.modes(pose, frame=frame)
        m2 = pickle.loads(pickle.dumps(m))
        assert type(m2) is sv.Modes
        for name in ["frequencies_rad_s", "harmonic_screws", "eigenvalues", "damping_ratios", "pitches"]:
            assert_array_equal(getattr(m2, name), getattr(m, name), err_msg=name)
        a = p.analyze(pose, frame=frame)
        a2 = pickle.loads(pickle.dumps(a))
        for name in ["stiffness", "inertia", "frame", "wrenches", "leg_lengths"]:
            assert_array_equal(getattr(a2, name), getattr(a, name), err_msg=name)
        assert_array_equal(a2.modes.eigenvalues, a.modes.eigenvalues)
        o = p.overdamping(pose, frame=frame)
        o2 = pickle.loads(pickle.dumps(o))
        assert (o2.overdamped, o2.xi_req_s, o2.min_eig) == (o.overdamped, o.xi_req_s, o.min_eig)
    far = pickle.loads(pickle.dumps(P.analyze(FAR, check_stroke=False)))
    assert not far.reachable
    r = pickle.loads(pickle.dumps(small_sweep()))
    assert isinstance(r, sv.Result) and r.platform == P and r.frame == "com"


def test_dir_shows_only_the_api():
    names = dir(sv)
    assert set(names) == set(sv.__all__)
    for private in ["np", "Any", "Mapping", "Sequence", "TYPE_CHECKING", "annotations"]:
        assert private not in names


def test_one_name_for_xi_req_s():
    o = P.overdamping(HOME)
    assert not hasattr(o, "xi_required_s")
    mu_min = P.modes(HOME).frequencies_rad_s[0]
    assert o.xi_req_s == pytest.approx(2 / mu_min, rel=1e-12)
    assert P.evaluate(np.array([HOME]))["xi_req_s"][0] == pytest.approx(o.xi_req_s, rel=1e-9)
    assert "xi_req_s" in repr(o)


def test_coincident_base_joints_refused():
    # six base joints at one point cannot hold the platform at home (as in the CLI)
    d = P.to_dict()
    d["geometry"] = {"base_joints": [[0.3, 0.1, 0.0]] * 6, "platform_joints": d["geometry"]["platform_joints"]}
    d["legs"].pop("length_min", None)
    d["legs"].pop("length_max", None)
    with pytest.raises(sv.StewartError, match=r"^geometry: the legs cannot hold the platform at the home pose.*base_joints"):
        sv.Platform.from_dict(d)
