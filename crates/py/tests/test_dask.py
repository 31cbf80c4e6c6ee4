"""`Result.summary`, `Summary` and `stewart_vib.dask.sweep_to_parquet` on a real Dask
`LocalCluster` bound to 127.0.0.1: the folder it writes is read as one table equal to the
single-machine sweep by DuckDB, `pyarrow.dataset` and `dask.dataframe`, the summary it
returns is the single sweep's and the CLI's, and nothing is left running or listening."""

from __future__ import annotations

import json
import os
import pickle
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from generators import random_platform_dict
from test_columns import sweep_binary

import stewart_vib as sv
from stewart_vib.dask import shard_path, sweep_to_parquet

GRID = "x=-0.12:0.12:9,y=-0.1:0.1:7,z=0.5:0.75:4,yaw=-12:12:5"  # 1260 poses, some out of stroke


def numpy_summary(r: sv.Result) -> dict:
    """The summary's numbers from the columns with numpy (ties: the lowest pose id)."""
    reach = np.asarray(r["reachable"])
    margin = np.ma.filled(r["margin"], np.inf)
    xi = np.ma.filled(r["xi_req_s"], -np.inf)
    i_m, i_x = int(np.argmin(np.where(reach, margin, np.inf))), int(np.argmax(np.where(reach, xi, -np.inf)))
    return {
        "poses": len(reach),
        "reachable": int(reach.sum()),
        "overdamped": int((reach & np.ma.filled(r["overdamped"], False)).sum()),
        "min_margin": (int(r["pose_id"][i_m]), float(margin[i_m])),
        "max_xi_req_s": (int(r["pose_id"][i_x]), float(xi[i_x])),
    }


@pytest.mark.parametrize(("seed", "damping"), [(None, ""), (3, "proportional"), (11, "general")])
def test_summary_is_the_numpy_summary_and_merges_over_shards(seed, damping):
    p = (
        sv.Platform.default()
        if seed is None
        else sv.Platform.from_dict(random_platform_dict(np.random.default_rng(seed), damping, stroke=True))
    )
    r = p.sweep(GRID)
    s = r.summary()
    d = s.to_dict()
    ref = numpy_summary(r)
    assert ref["reachable"] < ref["poses"]  # the grid leaves the stroke: unreachable poses count
    assert (d["poses"], d["reachable"], d["overdamped"]) == (ref["poses"], ref["reachable"], ref["overdamped"])
    assert (s.poses, s.reachable, s.overdamped, s.singular) == (d["poses"], d["reachable"], d["overdamped"], 0)
    if damping == "general":
        assert p.legs.proportional_xi is None and d["min_margin"] is None and s.min_margin is None
    else:
        assert (d["min_margin"]["pose_id"], d["min_margin"]["value"]) == ref["min_margin"]
    assert (d["max_xi_req_s"]["pose_id"], d["max_xi_req_s"]["value"]) == ref["max_xi_req_s"]
    worst = r["pose_id"] == d["max_xi_req_s"]["pose_id"]
    coords = [float(r[c][worst][0]) for c in ("x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg")]
    assert d["max_xi_req_s"]["coordinates"] == coords
    # δ = ξ·k per leg, and the required ξ at that pose from the per-pose analysis: 2/μ_min
    k = p.legs.stiffness
    np.testing.assert_array_equal(s.leg_damping_n_s_per_m, d["max_xi_req_s"]["value"] * k)
    pose = np.radians(coords) * [0, 0, 0, 1, 1, 1] + np.array(coords) * [1, 1, 1, 0, 0, 0]
    assert d["max_xi_req_s"]["value"] == pytest.approx(p.overdamping(pose).xi_req_s, rel=1e-12)
    # the shards' summaries, merged in order, are the whole sweep's, in any cut
    for n in (2, 5, 13):
        parts = [p.sweep(GRID, shard=(k, n)).summary() for k in range(1, n + 1)]
        merged = parts[0]
        for part in parts[1:]:
            merged = merged.merge(part)
        assert merged == s and merged.to_dict() == d
    assert pickle.loads(pickle.dumps(s)) == s


@pytest.mark.parametrize("design", [False, True], ids=["default", "design"])
def test_summary_prints_what_the_cli_prints(tmp_path, design):
    """The report after a sweep, and `stewart-sweep summary` (text and --json) of its map;
    with `--columns design` (the CLI adds the default columns) the damping design too."""
    out = tmp_path / "map.parquet"
    extra = ["--columns", "design"] if design else []
    run = subprocess.run(
        [str(sweep_binary()), "--grid", GRID, *extra, "--out", str(out)], check=True, capture_output=True, text=True
    )
    lines = run.stderr.splitlines()
    timing = next(i for i, line in enumerate(lines) if line.endswith("poses/s"))
    summary = sv.sweep(GRID, columns="default,design" if design else None).summary()
    assert str(summary).splitlines() == lines[:timing]
    assert any(line.startswith("damping design: ") for line in lines[:timing]) == design
    assert (summary.damping_scale_req is not None) == design
    # and the map the CLI wrote, read back, summarises to the same
    assert sv.read_map(out).summary() == summary
    # as `stewart-sweep summary` of the file says it, in text and as JSON
    text = subprocess.run([str(sweep_binary()), "summary", str(out)], check=True, capture_output=True, text=True)
    assert text.stdout == str(summary)
    run = subprocess.run(
        [str(sweep_binary()), "summary", str(out), "--json"], check=True, capture_output=True, text=True
    )
    cli = json.loads(run.stdout)
    assert {key: cli[key] for key in summary.to_dict()} == summary.to_dict()
    assert (cli["max_damping_scale_req"] is not None) == design
    assert (cli["designed_leg_damping_n_s_per_m"] is not None) == design


def test_summary_errors():
    r = sv.sweep("x=-0.1:0.1:3", columns=["f_min_hz"])
    with pytest.raises(sv.StewartError, match=r"summary: needs the columns reachable, singular, overdamped"):
        r.summary()
    a = sv.sweep("x=-0.1:0.1:3").summary()
    d = sv.Platform.default().to_dict()
    d["legs"]["damping"] = 90_000.0
    b = sv.Platform.from_dict(d).sweep("x=-0.1:0.1:3").summary()
    with pytest.raises(sv.StewartError, match=r"later: must be of the same legs"):
        a.merge(b)


# ---- Dask ------------------------------------------------------------------------------------
# (each test that needs Dask skips without it, through this fixture or on its own: a skip
# at module level would take the tests above, which need no Dask, with it)


@pytest.fixture
def dask_temp(tmp_path, monkeypatch):
    """Dask's scratch space in the test's temporary folder (for the workers too); skips
    without Dask's distributed."""
    pytest.importorskip("distributed")
    import dask

    scratch = tmp_path / "dask-scratch"
    scratch.mkdir()
    monkeypatch.setenv("DASK_TEMPORARY_DIRECTORY", str(scratch))
    with dask.config.set({"temporary-directory": str(scratch)}):
        yield scratch


def listening(proc) -> list:
    return [c for c in proc.net_connections("inet") if c.status == "LISTEN"]


def read_all_three(folder: Path) -> dict[str, pa.Table]:
    import dask.dataframe as dd
    import duckdb
    import pyarrow.dataset as ds

    tables = {
        "duckdb": duckdb.sql(
            f"SELECT * FROM read_parquet('{folder}/*/*.parquet', hive_partitioning = true) ORDER BY pose_id"
        ).to_arrow_table(),
        "pyarrow.dataset": ds.dataset(folder, format="parquet", partitioning="hive").to_table(),
        "dask.dataframe": pa.Table.from_pandas(
            dd.read_parquet(str(folder), dtype_backend="pyarrow").compute(), preserve_index=False
        ),
    }
    return {k: t.sort_by("pose_id") for k, t in tables.items()}


def test_dask_map_is_the_single_machine_sweep(tmp_path, dask_temp):
    import psutil
    from distributed import Client, LocalCluster

    me = psutil.Process()
    assert listening(me) == []
    platform = sv.Platform.from_dict(random_platform_dict(np.random.default_rng(5)))
    folder = tmp_path / "map"
    n = 4
    columns = "default,design"  # the summary keeps the damping design of the design column
    with (
        LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address="127.0.0.1:0") as cluster,
        Client(cluster) as client,
    ):
        assert sorted(client.nthreads().values()) == [1, 1]
        summary = sweep_to_parquet(client, folder, GRID, platform=platform, columns=columns, shards=n)
        # everything this started listens on the loopback interface only
        procs = [me, *me.children(recursive=True)]
        sockets = [c for proc in procs for c in listening(proc)]
        assert len(sockets) >= 3  # the scheduler, the dashboard, the workers
        assert {c.laddr.ip for c in sockets} == {"127.0.0.1"}, sockets
        # multiprocessing's resource tracker (one per Python process, started with the first
        # spawned child, no socket) stays until this interpreter exits: Python's, not the cluster's
        tracker = [w for w in procs[1:] if "multiprocessing.resource_tracker" in " ".join(w.cmdline())]
        assert len(tracker) <= 1 and all(listening(t) == [] for t in tracker)
        workers = [w for w in procs[1:] if w not in tracker]
    # stopped: no worker process, nothing listening
    assert len(workers) >= 2  # the two workers (and their nannies' children, if any)
    psutil.wait_procs(workers, timeout=10)
    left = [w for w in workers if w.is_running() and w.status() != psutil.STATUS_ZOMBIE]
    assert left == [], [w.cmdline() for w in left]
    assert listening(me) == []

    # the files: one per shard, each what the CLI writes for that shard, footer included
    names = sorted(str(f.relative_to(folder)) for f in folder.rglob("*") if f.is_file())
    assert names == [f"shard={k}/part.parquet" for k in range(1, n + 1)]
    for k in range(1, n + 1):
        md = {k_.decode(): v.decode() for k_, v in pq.read_metadata(shard_path(folder, k, n)).metadata.items()}
        expected = platform.sweep_metadata(GRID, shard=(k, n), columns=columns)
        assert {key: md[key] for key in expected} == expected

    assert summary == platform.sweep(GRID, columns=columns).summary()
    assert summary.damping_scale_req is not None and summary.designed_leg_damping_n_s_per_m is not None
    whole = sv.sweep_table(GRID, platform=platform, columns=columns)
    assert "damping_scale_req" in whole.column_names
    ids = whole.column("pose_id").to_numpy()
    ends = [int(platform.sweep_metadata(GRID, shard=(k, n))["stewart_vib.pose_ids"].split("..")[1]) for k in range(1, n + 1)]
    expected_shard = np.searchsorted(ends, ids, side="right") + 1
    for reader, table in read_all_three(folder).items():
        assert table.num_rows == whole.num_rows, reader
        assert table.column("shard").to_numpy().astype(int).tolist() == expected_shard.tolist(), reader
        assert sorted(table.column_names) == sorted([*whole.column_names, "shard"]), reader
        for name in whole.column_names:
            a, b = table.column(name).combine_chunks(), whole.column(name).combine_chunks()
            assert a.type == b.type and a.equals(b), (reader, name)

    # the CLI's summary of the folder is the same summary
    run = subprocess.run(
        [str(sweep_binary()), "summary", str(folder), "--json"], check=True, capture_output=True, text=True
    )
    cli = json.loads(run.stdout)
    assert {key: cli[key] for key in summary.to_dict()} == summary.to_dict()
    assert cli["max_damping_scale_req"]["value"] == summary.damping_scale_req
    assert [f["shard"] for f in cli["files"]] == [f"{k}/{n}" for k in range(1, n + 1)]


def test_dask_columns_overwrite_and_bad_arguments(tmp_path, dask_temp):
    from distributed import Client, LocalCluster

    folder = tmp_path / "map"
    grid = "x=-0.1:0.1:5,yaw=-10:10:3"
    with (
        LocalCluster(n_workers=1, threads_per_worker=1, host="127.0.0.1", dashboard_address="127.0.0.1:0") as cluster,
        Client(cluster) as client,
    ):
        # columns without the summary's: the files hold only those, the summary is still whole
        s = sweep_to_parquet(client, folder, grid, columns=["f_min_hz"], shards=12)
        assert s == sv.sweep(grid).summary()
        assert sorted(p.parent.name for p in folder.glob("*/part.parquet"))[:2] == ["shard=01", "shard=02"]
        t = pq.read_table(shard_path(folder, 12, 12))
        assert t.column_names == [c for c, _t, _n in sv.column_info(["f_min_hz"])]
        # an existing map is not overwritten by accident; with overwrite=True it is replaced whole
        with pytest.raises(sv.StewartError, match=r"path: the folder already holds a map \('shard=01'"):
            sweep_to_parquet(client, folder, grid, shards=3)
        sweep_to_parquet(client, folder, grid, shards=3, overwrite=True, compression="lz4")
        assert sorted(str(p.relative_to(folder)) for p in folder.rglob("*.parquet")) == [
            f"shard={k}/part.parquet" for k in (1, 2, 3)
        ]
        # the CLI's --compression lz4: Parquet's LZ4_RAW, which Arrow names LZ4
        md = pq.read_metadata(shard_path(folder, 2, 3))
        assert {md.row_group(0).column(j).compression for j in range(md.num_columns)} == {"LZ4"}
        bad = tmp_path / "bad"
        for kwargs, err, match in [
            ({"shards": 0}, sv.StewartError, r"shards: must be between 1 and the grid's 15 poses \(got 0\)"),
            ({"shards": 16}, sv.StewartError, r"shards: must be between 1 and the grid's 15 poses \(got 16\)"),
            ({"shards": True}, TypeError, r"shards: must be a whole number"),
            ({"columns": ["f_max"]}, sv.StewartError, r"f_max"),
            ({"frame": "tool"}, sv.StewartError, r"frame"),
            (
                {"compression": "gzip"},
                sv.StewartError,
                r"compression: must be one of zstd, lz4, snappy, none \(got 'gzip'\)",
            ),
            ({"compression": "ZSTD"}, sv.StewartError, r"compression: .* \(got 'ZSTD'\)"),
            ({"compression": 1}, TypeError, r"compression: must be a Parquet codec name \(got int\)"),
        ]:
            with pytest.raises(err, match=match):
                sweep_to_parquet(client, bad, grid, **kwargs)
        with pytest.raises(sv.StewartError, match=r"grid"):
            sweep_to_parquet(client, bad, "x=1:0:0")
        assert not bad.exists()  # nothing written before the arguments are checked


def stewart_threads() -> int:
    """Threads of this process named as the wheel names its sweep threads."""
    n = 0
    for task in Path("/proc/self/task").iterdir():
        try:
            n += (task / "comm").read_text().startswith("stewart-vib-")
        except OSError:  # the thread ended meanwhile
            pass
    return n


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs Linux's /proc")
def test_the_sweep_runs_on_the_threads_asked_for():
    seen = []
    p = sv.Platform.default()
    p.sweep("x=-0.1:0.1:201,yaw=-10:10:500", threads=3, progress=lambda done, total: seen.append(stewart_threads()))
    assert max(seen) == 3


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs Linux's /proc")
def test_a_sweep_leaves_no_thread_behind():
    """A sweep's own threads have ended when it returns (joined, not only idle), so that the
    next sweep, e.g. the next Dask task of the worker, starts with none of them left."""
    p = sv.Platform.default()
    left = []
    for _ in range(30):
        p.sweep("x=-0.1:0.1:21,yaw=-10:10:50", threads=2)
        left.append(stewart_threads())
    assert left == [0] * 30


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs Linux's /proc")
def test_a_worker_computes_on_its_dask_threads(tmp_path, dask_temp):
    """A worker in this process (processes=False: in-process transport, only the dashboard
    listens, on 127.0.0.1), so that a thread here sees the sweep's threads: a worker of 2 Dask
    threads computes on exactly 2, however many tasks it runs at once."""
    from distributed import Client, LocalCluster

    seen, stop = [], threading.Event()

    def sample():
        while not stop.is_set():
            seen.append(stewart_threads())
            time.sleep(0.001)

    with (
        LocalCluster(
            n_workers=1, threads_per_worker=2, processes=False, dashboard_address="127.0.0.1:0"
        ) as cluster,
        Client(cluster) as client,
    ):
        sampler = threading.Thread(target=sample)
        sampler.start()
        try:
            sweep_to_parquet(client, tmp_path / "map", "x=-0.1:0.1:201,yaw=-10:10:600", shards=6)
        finally:
            stop.set()
            sampler.join()
    assert max(seen) == 2
    assert os.listdir(tmp_path / "map")


def test_the_readme_dask_example_runs(tmp_path):
    root = Path(__file__).resolve().parents[3]
    example = root / "crates" / "py" / "examples" / "dask_map.py"
    readme = (root / "README.md").read_text()
    code = re.search(r"<!-- dask-example -->\s*```python\n(.*?)```", readme, re.S)
    assert code and code.group(1) == example.read_text(), "the README shows crates/py/examples/dask_map.py as it is"
    pytest.importorskip("distributed")
    env = {**os.environ, "DASK_TEMPORARY_DIRECTORY": str(tmp_path / "dask-scratch")}
    run = subprocess.run([sys.executable, str(example)], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    grid = re.search(r'^GRID = "(.*)"$', code.group(1), re.M).group(1)
    whole = sv.sweep(grid).summary()
    assert run.stdout == str(whole) + "\n"
    assert sv.read_map(str(tmp_path / "maps" / "dask" / "*" / "part.parquet")).summary() == whole
