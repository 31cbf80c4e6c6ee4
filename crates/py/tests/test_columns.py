"""`evaluate` and `sweep`: the same numbers as the per-pose methods, the CLI's Parquet for the
same grid, shards that concatenate, and nulls that pandas, polars and pyarrow recognise."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import polars as pl
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from generators import random_frame, random_platform_dict, random_pose
from numpy.testing import assert_allclose, assert_array_equal

import stewart_vib as sv

DEFAULT = [
    "pose_id", "x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg", "reachable", "singular",
    "f_min_hz", "f_max_hz", "zeta_min", "decay_min_per_s", "min_eig", "margin", "overdamped", "xi_req_s",
]  # fmt: skip
LEGS = [f"l{i}_m" for i in range(1, 7)]
LEG_STIFFNESS = [f"k{i}_n_per_m" for i in range(1, 7)]  # the legs group's computed columns
MODES = [f"f{i}_hz" for i in range(1, 7)] + [f"zeta{i}" for i in range(1, 7)] + [f"h{i}_m" for i in range(1, 7)]
DESIGN = ["damping_scale_req"]
# the load group: null (and `overloaded` false) on these unloaded platforms
LOAD = ["stable"] + [f"leg_force{i}_n" for i in range(1, 7)] + ["overloaded"]
ALL = DEFAULT + LEGS + LEG_STIFFNESS + MODES + DESIGN + LOAD


def expected_rows(p: sv.Platform, poses: np.ndarray, frame) -> dict[str, list]:
    """The columns, built by a Python loop over the per-pose methods (None = null)."""
    out: dict[str, list] = {c: [] for c in ALL}
    for i, pose in enumerate(poses):
        out["pose_id"].append(i)
        for name, v in zip(DEFAULT[1:7], [*pose[:3], *np.degrees(pose[3:])]):
            out[name].append(v)
        reach = p.reachable(pose)
        out["reachable"].append(reach)
        for name, v in zip(LEGS, p.leg_lengths(pose)):
            out[name].append(v)
        out["overloaded"].append(False)
        for name in LOAD[:-1]:
            out[name].append(None)
        if not reach:
            for name in DEFAULT[8:] + LEG_STIFFNESS + MODES + DESIGN:
                out[name].append(None)
            continue
        a = p.analyze(pose, frame=frame)
        m, o = p.modes(pose), p.overdamping(pose, frame=frame)
        f = m.frequencies_hz
        values = {
            "singular": a.singular,
            "f_min_hz": f[0],
            "f_max_hz": f[5],
            "zeta_min": m.zeta_min,
            "decay_min_per_s": m.decay_min_per_s,
            "min_eig": o.min_eig,
            "margin": o.margin,
            "overdamped": o.overdamped,
            "xi_req_s": o.xi_req_s,
        }
        values.update(zip(MODES, [*f, *m.damping_ratios, *m.pitches]))
        values.update(zip(LEG_STIFFNESS, p.leg_stiffness(pose)))
        values["damping_scale_req"] = o.damping_scale_req
        for name, v in values.items():
            out[name].append(v)
    return out


def assert_column(actual, expected: list, name: str, rtol: float, atol: float = 1e-12):
    null = np.array([v is None for v in expected])
    mask = np.ma.getmaskarray(actual)
    assert_array_equal(mask, null, err_msg=f"{name}: nulls")
    data = np.ma.getdata(actual)[~null]
    want = np.array([v for v in expected if v is not None])
    if data.dtype == bool or data.dtype == np.uint64:
        assert_array_equal(data, want.astype(data.dtype), err_msg=name)
    else:
        assert_allclose(data, want.astype(float), rtol=rtol, atol=atol, err_msg=name)


@pytest.mark.parametrize("damping", ["proportional", "general"])
def test_evaluate_equals_a_loop_over_the_per_pose_methods(rng, damping):
    d = random_platform_dict(rng, damping, stroke=True)
    p = sv.Platform.from_dict(d)
    poses = np.array([random_pose(rng) for _ in range(60)])
    for frame in ["com", "base", random_frame(rng)]:
        got = p.evaluate(poses, frame=frame, columns="all")
        want = expected_rows(p, poses, frame)
        assert list(got) == ALL
        reach = np.asarray(want["reachable"])
        assert 0 < reach.sum() < len(poses), "the stroke must leave some poses unreachable"
        for name in got:
            # grid coordinates go through degrees and back: a last-bit difference in the angles
            assert_column(got[name], want[name], name, rtol=1e-9)


@pytest.mark.parametrize("damping", ["proportional", "general"])
def test_default_columns_equal_the_per_pose_methods(rng, damping):
    """The default columns alone take the core's fast kernel (extreme eigenvalues with
    proportional damping, its general QR path otherwise): still the per-pose methods'
    numbers, to 1e-9."""
    p = sv.Platform.from_dict(random_platform_dict(rng, damping, stroke=True))
    poses = np.array([random_pose(rng) for _ in range(60)])
    for frame in ["com", "platform", random_frame(rng)]:
        got = p.evaluate(poses, frame=frame)
        want = expected_rows(p, poses, frame)
        assert list(got) == DEFAULT
        for name in got:
            # min_eig may cross zero: absolute, relative to ‖ξ²K − 4N‖ (~10³)
            assert_column(got[name], want[name], name, rtol=1e-9, atol=1e-6 if name == "min_eig" else 1e-12)


def test_default_columns_and_types():
    r = sv.sweep("x=-0.1:0.1:3,yaw=-10:10:3")
    assert list(r) == DEFAULT
    assert [(n, t, null) for n, t, null in sv.column_info()] == [
        (n, str(np.ma.getdata(r[n]).dtype), isinstance(r[n], np.ma.MaskedArray)) for n in DEFAULT
    ]
    assert r["pose_id"].dtype == np.uint64 and not isinstance(r["pose_id"], np.ma.MaskedArray)
    assert_array_equal(r["pose_id"], np.arange(9))
    # pose ids in C order over x, y, z, roll, pitch, yaw: yaw fastest
    assert_array_equal(r["x_m"], np.repeat([-0.1, 0.0, 0.1], 3))
    assert_array_equal(r["yaw_deg"], np.tile([-10.0, 0.0, 10.0], 3))
    assert_array_equal(r["z_m"], 0.6)
    names = [n for n, _, _ in sv.column_info(["legs", "f3_hz"])]
    assert names == DEFAULT[:7] + LEGS + LEG_STIFFNESS + ["f3_hz"]
    assert [n for n, _, _ in sv.column_info("default,legs")] == DEFAULT + LEGS + LEG_STIFFNESS
    assert [n for n, _, _ in sv.column_info("design")] == DEFAULT[:7] + DESIGN
    assert [n for n, _, _ in sv.column_info("all")] == ALL


def test_sweep_equals_evaluate_of_the_same_poses():
    p = sv.Platform.default()
    r = p.sweep("x=-0.05:0.05:3,z=0.45:0.85:5,pitch=-8:8:3", columns="all")
    poses = np.column_stack(
        [r["x_m"], r["y_m"], r["z_m"], np.radians(r["roll_deg"]), np.radians(r["pitch_deg"]), np.radians(r["yaw_deg"])]
    )
    e = p.evaluate(poses, columns="all")
    assert list(e) == list(r)
    assert not np.all(r["reachable"]) and np.any(r["reachable"])
    for name in r:
        assert_array_equal(np.ma.getmaskarray(e[name]), np.ma.getmaskarray(r[name]), err_msg=name)
        a, b = np.ma.getdata(e[name]), np.ma.getdata(r[name])
        if a.dtype.kind == "f":
            assert_allclose(a, b, rtol=1e-9, atol=1e-12, err_msg=name)
        else:
            assert_array_equal(a, b, err_msg=name)


def test_shards_concatenate_to_the_whole_sweep():
    p = sv.Platform.default()
    grid = "x=-0.1:0.1:7,y=-0.05:0.05:3,yaw=-10:10:5"
    whole = p.sweep(grid, columns="legs")
    parts = [p.sweep(grid, columns="legs", shard=f"{k}/4") for k in range(1, 5)]
    assert sum(len(s["pose_id"]) for s in parts) == 105
    assert_array_equal(np.concatenate([s["pose_id"] for s in parts]), np.arange(105))
    for name in whole:
        cat = np.ma.concatenate([s[name] for s in parts])
        assert_array_equal(np.ma.getmaskarray(cat), np.ma.getmaskarray(whole[name]))
        assert_array_equal(np.ma.getdata(cat), np.ma.getdata(whole[name]))
    assert_array_equal(p.sweep(grid, shard=(2, 4))["pose_id"], parts[1]["pose_id"])
    one = p.sweep(grid, shard=(3, 3), threads=1)
    assert_array_equal(one["pose_id"], np.arange(70, 105))


def test_threads_do_not_change_the_result():
    p = sv.Platform.default()
    grid = "x=-0.1:0.1:9,roll=-5:5:5,yaw=-10:10:5"
    a = p.sweep(grid, threads=1, columns="all")
    b = p.sweep(grid, threads=2, columns="all")
    for name in a:
        assert_array_equal(np.ma.getdata(a[name]), np.ma.getdata(b[name]))
        assert_array_equal(np.ma.getmaskarray(a[name]), np.ma.getmaskarray(b[name]))


def mixed_result(rng):
    """Unreachable rows (nulls everywhere) and non-proportional damping (min_eig, margin null)."""
    p = sv.Platform.from_dict(random_platform_dict(rng, "general", stroke=True))
    return p.sweep("x=-0.12:0.12:9,z=0.55:0.75:5", columns="all")


def test_nulls_are_missing_in_pandas_polars_and_pyarrow(rng):
    r = mixed_result(rng)
    unreachable = ~r["reachable"]
    assert unreachable.any() and (~unreachable).any()
    df = pd.DataFrame(r)
    assert list(df.columns) == list(r)
    assert_array_equal(df["f_min_hz"].isna(), unreachable)
    assert_array_equal(df["overdamped"].isna(), unreachable)
    assert df["min_eig"].isna().all()
    assert df["pose_id"].dtype == np.uint64 and df["x_m"].dtype == np.float64 and df["reachable"].dtype == bool
    assert df["l1_m"].notna().all()

    pf = pl.DataFrame(r)
    assert pf.columns == list(r)
    assert pf["f_min_hz"].null_count() == unreachable.sum()
    assert pf["singular"].null_count() == unreachable.sum()
    assert pf["overdamped"].dtype == pl.Boolean and pf["pose_id"].dtype == pl.UInt64
    assert pf["min_eig"].null_count() == len(pf)
    assert pf["f_min_hz"].is_nan().sum() == 0  # nulls, not NaN values
    assert_array_equal(pf["f_min_hz"].is_null().to_numpy(), unreachable)

    t = sv.to_arrow(r)
    assert t.column_names == list(r)
    assert t.column("f_min_hz").null_count == unreachable.sum()
    assert t.column("overdamped").null_count == unreachable.sum()
    assert t.schema.field("overdamped").type == pa.bool_() and t.schema.field("overdamped").nullable
    assert t.schema.field("pose_id").type == pa.uint64() and not t.schema.field("pose_id").nullable
    assert pl.from_arrow(t)["f_min_hz"].null_count() == unreachable.sum()


def test_masked_data_is_nan_for_floats():
    r = sv.sweep("z=0.3:0.9:7")  # the ends are outside the stroke
    assert r["f_min_hz"].mask.any()
    assert np.isnan(np.asarray(r["f_min_hz"].data)[r["f_min_hz"].mask]).all()
    assert np.isfinite(r["f_min_hz"].compressed()).all()


def build_version() -> str:
    """The version a map of this checkout's wheel records: `0.1.0 (abc1234)`, the commit
    being `git rev-parse --short HEAD` (the version alone outside a git checkout)."""
    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=Path(__file__).parent, capture_output=True, text=True
        )
    except FileNotFoundError:  # no git
        return sv.__version__
    return f"{sv.__version__} ({head.stdout.strip()})" if head.returncode == 0 else sv.__version__


def test_sweep_table_metadata():
    t = sv.sweep_table("x=-0.1:0.1:3", shard="2/3", frame="base")
    md = {k.decode(): v.decode() for k, v in t.schema.metadata.items()}
    assert md["stewart_vib.version"] == build_version()
    assert md["stewart_vib.tool"] == f"stewart_vib (Python) {build_version()}"
    assert md["stewart_vib.shard"] == "2/3" and md["stewart_vib.pose_ids"] == "1..2"
    assert md["stewart_vib.frame"] == "base" and md["stewart_vib.grid_poses"] == "3"
    assert sv.Platform.from_json(md["stewart_vib.platform"]) == sv.Platform.default()
    assert md["stewart_vib.columns"] == ",".join(DEFAULT)


# ---- the CLI's Parquet ------------------------------------------------------------------------


def sweep_binary() -> Path:
    env = os.environ.get("STEWART_SWEEP_BIN")
    if env:
        return Path(env)
    root = Path(__file__).resolve().parents[3]
    for profile in ["debug", "release"]:
        b = root / "target" / profile / "stewart-sweep"
        if b.exists():
            return b
    pytest.skip("no stewart-sweep binary: set STEWART_SWEEP_BIN or `cargo build -p stewart-sweep`")


def run_cli(tmp_path: Path, *args: str) -> tuple[pa.Table, dict[str, str]]:
    """The CLI's Parquet as a table, and its footer key-value metadata."""
    out = tmp_path / "sweep.parquet"
    subprocess.run([str(sweep_binary()), *args, "--out", str(out), "--quiet"], check=True, capture_output=True)
    kv = {k.decode(): v.decode() for k, v in pq.read_metadata(out).metadata.items() if k != b"ARROW:schema"}
    return pq.read_table(out), kv


CLI_CASES = [
    ("x=-0.1:0.1:5,y=-0.08:0.08:3,yaw=-15:15:4", {}, []),
    ("x=-0.05:0.05:3,z=0.5:0.8:7,roll=-4:4:3", {"columns": "all", "frame": "base"}, ["--columns", "all", "--frame", "base"]),
    ("x=-0.1:0.1:11,pitch=-5:5:3", {"columns": "default,legs,f2_hz", "shard": "2/3"}, ["--columns", "legs,f2_hz", "--shard", "2/3"]),
]


@pytest.mark.parametrize(("grid", "kwargs", "flags"), CLI_CASES)
def test_sweep_equals_the_cli_parquet(tmp_path, grid, kwargs, flags):
    cli, md_cli = run_cli(tmp_path, "--grid", grid, *flags)
    ours = sv.sweep_table(grid, **kwargs)
    assert ours.schema.remove_metadata() == cli.schema.remove_metadata()
    assert ours.num_rows == cli.num_rows > 0
    for name in cli.column_names:
        a, b = ours.column(name), cli.column(name)
        assert a.null_count == b.null_count, name
        # the same evaluation (warm-started in the same aligned blocks): equal bit for bit
        assert a.equals(b), name
    assert "stewart_vib.platform" in md_cli
    md_ours = {k.decode(): v.decode() for k, v in ours.schema.metadata.items()}
    for key in md_cli.keys() - {"stewart_vib.tool"}:
        assert md_ours.get(key) == md_cli[key], key


def test_sweep_equals_the_cli_parquet_for_a_platform_file(tmp_path, rng):
    d = random_platform_dict(rng, "general", stroke=True)
    p = sv.Platform.from_dict(d)
    path = tmp_path / "platform.json"
    path.write_text(p.to_json())
    grid = "x=-0.12:0.12:9,z=0.55:0.75:5,yaw=-5:5:3"
    cli, _ = run_cli(tmp_path, "--grid", grid, "--platform", str(path), "--columns", "modes")
    ours = sv.to_arrow(sv.Platform.from_file(path).sweep(grid, columns="default,modes"))
    assert ours.schema == cli.schema.remove_metadata()
    assert cli.column("min_eig").null_count == cli.num_rows  # non-proportional damping
    assert 0 < cli.column("f_min_hz").null_count < cli.num_rows  # some unreachable rows
    for name in cli.column_names:
        a, b = ours.column(name), cli.column(name)
        assert a.null_count == b.null_count, name
        # The wheel reads JSON floats exactly (serde_json `float_roundtrip`); a CLI built
        # without that feature may read a last bit differently, which the general (12×12)
        # eigensolver amplifies in the damping ratios of real pairs: hence 1e-9, not 1e-12.
        assert a.equals(b) or np.allclose(
            a.to_numpy(zero_copy_only=False).astype(float), b.to_numpy(zero_copy_only=False).astype(float),
            rtol=1e-9, atol=0, equal_nan=True,
        ), name  # fmt: skip
