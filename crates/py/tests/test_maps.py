"""Gridded output: `Result.to_xarray()` against the flat table at every grid point, and
`read_map` of shard files against `sweep()` of the whole grid."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from generators import random_platform_dict
from numpy.testing import assert_array_equal

import stewart_vib as sv

xr = pytest.importorskip("xarray")

P = sv.Platform.default()
# three varying axes, the first descending; the ends of z are outside the stroke
GRID = "x=0.1:-0.1:5,y=-0.05:0.05:3,z=0.4:0.8:5,yaw=7"
POSE_COLUMNS = ["x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg"]


def assert_xarray_equals_table(ds, r: dict, dims: list[str]) -> None:
    """Every row of the flat table, looked up in the Dataset by its coordinates."""
    at = {d: xr.DataArray(np.asarray(r[d]), dims="row") for d in dims}
    for name, col in r.items():
        if name in POSE_COLUMNS:
            continue
        got = ds[name].sel(at).values
        mask = np.ma.getmaskarray(col)
        want = np.ma.getdata(col).astype(float if name != "pose_id" else np.uint64)
        assert_array_equal(np.isnan(got) if got.dtype.kind == "f" else np.zeros(len(got), bool), mask, err_msg=name)
        assert_array_equal(got[~mask], want[~mask], err_msg=name)


def test_to_xarray_equals_the_flat_table_at_every_grid_point():
    r = P.sweep(GRID, columns="all")
    reach = np.asarray(r["reachable"])
    assert reach.any() and not reach.all()
    ds = r.to_xarray()
    assert list(ds.dims) == ["x_m", "y_m", "z_m"] and dict(ds.sizes) == {"x_m": 5, "y_m": 3, "z_m": 5}
    # grid order, not re-sorted; the grid's values by index (no float-jitter duplicates)
    assert_array_equal(ds.x_m.values, [0.1, 0.05, 0.0, -0.05, -0.1])  # as written (see test_grid.py)
    assert np.all(np.diff(ds.x_m.values) < 0) and len(set(ds.z_m.values)) == 5
    assert ds.yaw_deg.item() == 7.0 and ds.roll_deg.item() == 0.0  # pinned axes: scalar coordinates
    assert set(ds.data_vars) == set(r) - set(POSE_COLUMNS)
    assert_xarray_equals_table(ds, r, ["x_m", "y_m", "z_m"])
    # reshape in C order: pose ids run yaw fastest, then z, y, x
    assert_array_equal(ds.pose_id.values.ravel(), np.arange(75))
    assert ds.f_min_hz.attrs["units"] == "Hz" and ds.x_m.attrs["units"] == "m" and ds.h1_m.attrs["units"] == "m/rad"
    assert ds.overdamped.dtype == np.float64 and set(np.unique(ds.overdamped.values[~np.isnan(ds.overdamped.values)])) <= {0.0, 1.0}
    assert sv.Platform.from_json(ds.attrs["platform"]) == P
    assert ds.attrs["frame"] == "com" and ds.attrs["grid_spec"] == GRID
    assert sv.Grid(ds.attrs["grid"]) == sv.Grid(GRID, P) == r.grid


def test_to_xarray_of_a_shard_has_nan_elsewhere():
    whole = P.sweep(GRID).to_xarray()
    part = P.sweep(GRID, shard="2/3")
    assert part.missing == [(0, 25), (50, 75)]
    ds = part.to_xarray()
    ids = whole.pose_id.values
    inside = (ids >= 25) & (ids < 50)
    assert np.isnan(ds.f_min_hz.values[~inside]).all()
    assert_array_equal(ds.f_min_hz.values[inside], whole.f_min_hz.values[inside])


def test_evaluate_has_no_grid():
    with pytest.raises(sv.StewartError, match="to_xarray: needs the result of a sweep"):
        P.evaluate(np.array([[0, 0, 0.6, 0, 0, 0]])).to_xarray()


def test_the_readme_xarray_example_draws_a_map(tmp_path, monkeypatch):
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    code = re.search(r"<!-- xarray-example -->\s*```python\n(.*?)```", readme, re.S)
    assert code, "crates/py/README.md has the xarray example"
    lines = [ln for ln in code.group(1).splitlines() if ln.strip() and not ln.startswith("import")]
    assert len(lines) == 3, lines
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    exec(code.group(1), namespace)
    out = tmp_path / "map.png"
    plt.gcf().savefig(out)
    plt.close("all")
    assert out.stat().st_size > 1000


# ---- read_map -----------------------------------------------------------------------------------


def write_shards(tmp_path: Path, p: sv.Platform, grid: str, shards: list[int], n: int, **kwargs) -> list[Path]:
    """Shard files as the CLI writes them (the same schema and footer keys, tested in
    test_columns against the CLI itself)."""
    files = []
    for k in shards:
        f = tmp_path / f"map-{k}-of-{n}.parquet"
        pq.write_table(sv.sweep_table(grid, platform=p, shard=f"{k}/{n}", **kwargs), f, write_page_checksum=True)
        files.append(f)
    return files


def assert_same_columns(a: dict, b: dict) -> None:
    assert list(a) == list(b)
    for name in a:
        assert_array_equal(np.ma.getmaskarray(a[name]), np.ma.getmaskarray(b[name]), err_msg=name)
        assert_array_equal(np.ma.getdata(a[name]), np.ma.getdata(b[name]), err_msg=name)


def test_read_map_of_shards_equals_the_whole_sweep(tmp_path):
    write_shards(tmp_path, P, GRID, [3, 1, 2], 3, columns="default,legs")
    m = sv.read_map(tmp_path / "map-*.parquet")
    whole = P.sweep(GRID, columns="default,legs")
    assert_same_columns(m, whole)
    assert m.platform == P and m.grid == sv.Grid(GRID, P) and m.frame == "com"
    assert m.columns == list(whole) and m.missing == []
    xr.testing.assert_equal(m.to_xarray(), whole.to_xarray())
    assert m.to_arrow().schema.remove_metadata() == whole.to_arrow().schema.remove_metadata()
    assert str(m.to_pandas()["overdamped"].dtype) == "boolean"


def test_read_map_reports_missing_ranges_and_refuses_foreign_shards(tmp_path):
    files = write_shards(tmp_path, P, GRID, [1, 3], 4)
    m = sv.read_map(files)
    b = [k * 75 // 4 for k in range(5)]  # shard k of 4 holds [b[k-1], b[k])
    assert m.missing == [(b[1], b[2]), (b[3], b[4])]
    assert_array_equal(m["pose_id"], np.r_[b[0] : b[1], b[2] : b[3]])
    other = tmp_path / "other"
    other.mkdir()
    foreign = write_shards(other, P, "x=-0.1:0.1:5", [2], 4)
    with pytest.raises(sv.StewartError, match="not a shard of the same map.*stewart_vib.grid"):
        sv.read_map([files[0], foreign[0]])
    p2 = sv.Platform.symmetric(length_min=0.55, length_max=0.85)
    with pytest.raises(sv.StewartError, match="stewart_vib.platform"):
        sv.read_map([files[0], *write_shards(other, p2, GRID, [2], 4)])
    overlapping = write_shards(other, P, GRID, [1], 3)
    with pytest.raises(sv.StewartError, match="overlaps"):
        sv.read_map([files[0], overlapping[0]])
    with pytest.raises(sv.StewartError, match="no file matches"):
        sv.read_map(tmp_path / "nothing-*.parquet")


def test_read_map_reads_a_folder_and_names_the_odd_file_out(tmp_path):
    # a Hive-style folder as stewart_vib.dask writes it, with entries every reader skips
    maps = tmp_path / "maps"
    for k in (1, 2, 3):
        (maps / f"shard={k}").mkdir(parents=True)
        t = sv.sweep_table(GRID, platform=P, shard=f"{k}/3")
        pq.write_table(t, maps / f"shard={k}" / "part.parquet", write_page_checksum=True)
    (maps / "_SUCCESS").write_text("")
    (maps / "shard=2" / ".part.parquet.tmp-12").write_text("a shard being written")
    m = sv.read_map(maps)
    assert_same_columns(m, P.sweep(GRID))
    assert m.missing == [] and m.metadata["stewart_vib.shard"] == "1/3,2/3,3/3"
    # a map of another platform that sorts before the shards: it is named, not shard 1
    d = P.to_dict()
    d["legs"]["damping"] = 9e4
    stray = maps / "damped.parquet"
    pq.write_table(sv.sweep_table(GRID, platform=sv.Platform.from_dict(d), shard="1/3"), stray, write_page_checksum=True)
    first = str(maps / "shard=1" / "part.parquet")
    want = (
        f"path: {str(stray)!r} is not a shard of the same map: its stewart_vib.platform is another platform: "
        f"legs.damping[0] is 90000.0, not 80000.0; 3 of the 4 files agree with {first!r}"
    )
    with pytest.raises(sv.StewartError, match=f"^{re.escape(want)}$"):
        sv.read_map(maps)
    # of two files that differ either may be the odd one: both named
    other = tmp_path / "other.parquet"
    pq.write_table(sv.sweep_table("x=-0.1:0.1:5", platform=P), other, write_page_checksum=True)
    with pytest.raises(sv.StewartError, match=re.escape(f"with two files the other, {first!r}, may be the odd one")) as e:
        sv.read_map([first, other])
    assert str(e.value).startswith(f"path: {str(other)!r} is not a shard of the same map: its stewart_vib.grid is ")
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(sv.StewartError, match="the folder holds no .parquet file"):
        sv.read_map(empty)


def test_cli_merge_of_a_hive_folder_reads_as_the_whole_sweep(tmp_path):
    """`stewart-sweep merge` of shards pyarrow wrote (as stewart_vib.dask does): one map with
    the shards' footer, shard 1/1 and every pose id, pages pyarrow verifies."""
    from test_columns import sweep_binary

    maps = tmp_path / "maps"
    for k in (1, 2, 3):
        (maps / f"shard={k}").mkdir(parents=True)
        t = sv.sweep_table(GRID, platform=P, shard=f"{k}/3", columns="default,legs")
        pq.write_table(t, maps / f"shard={k}" / "part.parquet", write_page_checksum=True)
    out = tmp_path / "map.parquet"
    subprocess.run([str(sweep_binary()), "merge", str(maps), "-o", str(out), "-q"], check=True)
    m = sv.read_map(out)
    assert_same_columns(m, P.sweep(GRID, columns="default,legs"))
    assert m.missing == []
    keys = lambda f: {k.decode(): v.decode() for k, v in pq.read_metadata(f).metadata.items() if k.startswith(b"stewart_vib.")}  # noqa: E731
    merged, first = keys(out), keys(maps / "shard=1" / "part.parquet")
    assert (merged.pop("stewart_vib.shard"), merged.pop("stewart_vib.pose_ids")) == ("1/1", "0..75")
    assert first.pop("stewart_vib.shard") == "1/3"
    first.pop("stewart_vib.pose_ids")
    assert merged == first
    assert pq.read_table(out, page_checksum_verification=True).num_rows == 75


def test_read_map_of_cli_shards_equals_sweep(tmp_path, rng):
    from test_columns import sweep_binary

    binary = sweep_binary()
    p = sv.Platform.from_dict(random_platform_dict(rng, "general", stroke=True))
    path = tmp_path / "platform.json"
    path.write_text(p.to_json())
    grid = "x=-0.12:0.12:9,z=0.55:0.75:5,yaw=5:-5:3"
    for k in (1, 2, 3):
        out = tmp_path / f"cli-{k}.parquet"
        args = ["--grid", grid, "--platform", str(path), "--shard", f"{k}/3", "--out", str(out), "--quiet"]
        subprocess.run([str(binary), *args], check=True, capture_output=True)
    m = sv.read_map(str(tmp_path / "cli-*.parquet"))
    assert m.platform == sv.Platform.from_file(path) and m.missing == []
    whole = sv.Platform.from_file(path).sweep(grid)
    assert_same_columns(m, whole)
    xr.testing.assert_equal(m.to_xarray(), whole.to_xarray())


def test_to_xarray_refuses_a_grid_too_large_for_memory():
    part = P.sweep("x=-0.1:0.1:10000,y=-0.1:0.1:10000", shard="1/100000", columns="default")
    with pytest.raises(sv.StewartError, match="to_xarray: the grid has 100000000 poses"):
        part.to_xarray()
