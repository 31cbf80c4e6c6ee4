"""A workspace map on a Dask cluster: the shards of one grid swept by the workers of a
``distributed`` client into one Hive-style Parquet folder, and the sweep's summary.

    from dask.distributed import Client
    import stewart_vib as sv
    from stewart_vib.dask import sweep_to_parquet

    with Client("tcp://scheduler:8786") as client:
        summary = sweep_to_parquet(client, "maps/run-1", "x=-0.2:0.2:401,y=-0.2:0.2:401,yaw=-10:10:21")
    print(summary)                     # what one `stewart-sweep` run of the whole grid prints

Needs ``pip install stewart-vib[dask]`` (``distributed`` and ``pyarrow``). The folder must be
on a file system every worker writes to (local for a ``LocalCluster``, shared on a cluster).
"""

from __future__ import annotations

import math
import os
import shutil
import threading
import uuid
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Literal

from ._native import Platform, StewartError, Summary, column_info
from ._result import _SUMMARY_COLUMNS, Grid, _need, to_arrow

if TYPE_CHECKING:
    from ._native import FrameLike

__all__ = ["COMPRESSIONS", "SHARD_POSES", "shard_path", "sweep_to_parquet"]

Compression = Literal["zstd", "lz4", "snappy", "none"]

COMPRESSIONS: tuple[Compression, ...] = ("zstd", "lz4", "snappy", "none")
"""The ``compression`` choices of :func:`sweep_to_parquet`: the CLI's ``--compression`` ones
(``lz4`` is Parquet's LZ4_RAW codec, as pyarrow writes it)."""

SHARD_POSES = 1_000_000
"""The default shard size: about this many poses per task (a shard is held in memory, about
100 bytes a pose with the default columns, while it is written)."""

# One sweep at a time in a worker process: it runs with as many threads as the worker has
# (its Dask threads), so that the worker computes on exactly that many threads whatever
# number of tasks Dask gives it at once.
_ONE_AT_A_TIME = threading.Lock()


def shard_path(path: str | os.PathLike[str], k: int, n: int) -> str:
    """The file of shard ``k`` of ``n`` in the folder ``path``: ``shard=K/part.parquet``,
    ``K`` padded with zeros to the width of ``n`` (so that names sort as pose ids do; readers
    of Hive partitions read the ``shard`` column as the integer ``K``)."""
    return os.path.join(os.fspath(path), f"shard={k:0{len(str(n))}d}", "part.parquet")


def _worker_threads() -> int | None:
    """The Dask threads of the worker running this task (None outside a worker)."""
    try:
        from distributed import get_worker

        worker = get_worker()
    except (ImportError, ValueError):
        return None
    return int(worker.state.nthreads)


def _sweep_shard(
    platform: Platform,
    grid: str,
    k: int,
    n: int,
    sweep_columns: list[str],
    written: list[str],
    frame: Any,
    path: str,
    compression: str,
) -> tuple[int, Summary, int | None]:
    """One task: sweep shard ``k``/``n``, write its file (whole, or not at all), and return
    ``(k, its summary, the threads it ran on)``."""
    pq = _need("pyarrow.parquet", "dask")
    threads = _worker_threads()
    with _ONE_AT_A_TIME:
        result = platform.sweep(grid, columns=sweep_columns, shard=(k, n), frame=frame, threads=threads)
    metadata = platform.sweep_metadata(grid, columns=written, shard=(k, n), frame=frame)
    table = to_arrow({c: result[c] for c in written}, metadata)
    dest = shard_path(path, k, n)
    os.makedirs(os.path.dirname(dest), exist_ok=True)
    # written under a hidden name (readers skip names starting with "."), then renamed: a
    # task that dies leaves no file that looks like a shard; a retried task rewrites it.
    # Every page carries its CRC-32 (Parquet's page checksum), which our readers verify
    tmp = os.path.join(os.path.dirname(dest), f".part.{uuid.uuid4().hex}.tmp")
    try:
        pq.write_table(table, tmp, compression=compression, write_page_checksum=True)
        os.replace(tmp, dest)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return k, result.summary(), threads


def sweep_to_parquet(
    client: Any,
    path: str | os.PathLike[str],
    grid: str = "",
    *,
    platform: Platform | None = None,
    columns: str | Sequence[str] | None = None,
    frame: FrameLike | None = None,
    shards: int | None = None,
    overwrite: bool = False,
    compression: Compression = "zstd",
) -> Summary:
    """Sweep ``grid`` (the CLI's syntax) on the workers of the ``distributed`` ``client`` into
    the folder ``path``, one Parquet file per shard (``shard=K/part.parquet``, see
    :func:`shard_path`), and return the sweep's :class:`Summary` of the whole grid.

    Each task sweeps one shard (``shard=(K, N)``, a contiguous block of pose ids, as the CLI's
    ``--shard K/N``) with as many threads as its worker has Dask threads, one sweep at a time
    per worker, and writes the CLI's columns, schema and footer metadata
    (``stewart_vib.platform``, ``.grid``, ``.shard``, ``.pose_ids``, …): every file is what
    ``stewart-sweep --shard K/N -o …`` writes, so ``stewart-sweep summary PATH``, DuckDB
    (``read_parquet('PATH/*/*.parquet')``), ``pyarrow.dataset.dataset(PATH)``,
    ``dask.dataframe.read_parquet(PATH)`` and polars read the folder as one table (the Hive
    readers add the partition column ``shard``). A file appears whole or not at all.

    ``shards`` defaults to twice the cluster's threads, or more so that no shard holds more
    than :data:`SHARD_POSES` poses. ``platform`` defaults to the default platform, ``columns``
    to the default columns, ``frame`` to ``"com"``. The summary needs ``reachable``,
    ``singular``, ``overdamped``, ``margin`` and ``xi_req_s``: they are computed even when
    ``columns`` leaves them out of the files. When ``columns`` asks for
    ``damping_scale_req`` (the ``design`` group), the summary has the damping design too,
    as ``stewart-sweep summary PATH`` of the folder has. A folder that already holds ``shard=*``
    entries is an error unless ``overwrite=True``, which removes those entries first.
    ``compression`` is the files' codec, one of :data:`COMPRESSIONS` (the CLI's
    ``--compression``): ``"zstd"`` (the default), ``"lz4"``, ``"snappy"`` or ``"none"``.

    Any bad argument raises ``StewartError`` (or ``TypeError``) before a task is sent; a
    task's failure is raised here, after the other tasks ended.
    """
    _need("distributed", "dask")
    _need("pyarrow.parquet", "dask")
    p = Platform.default() if platform is None else platform
    if not isinstance(p, Platform):
        raise TypeError(f"platform: must be a stewart_vib.Platform or None (got {type(p).__name__})")
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path: must be a folder path (got {type(path).__name__})")
    folder = os.path.abspath(os.fspath(path))
    if os.path.exists(folder) and not os.path.isdir(folder):
        raise StewartError(f"path: is not a folder (got {folder!r})")
    poses = len(Grid(grid, p))  # checks the grid
    written = [name for name, _dtype, _nullable in column_info(columns)]
    if p.load is not None:  # a loaded platform's maps hold the `load` group, as the CLI's
        written += [name for name, _dtype, _nullable in column_info("load") if name not in written]
    sweep_columns = written + [c for c in _SUMMARY_COLUMNS if c not in written]
    p.sweep_metadata(grid, columns=written, frame=frame)  # checks the columns and the frame
    if shards is None:
        threads = sum(client.nthreads().values()) or 1
        n = min(poses, max(2 * threads, math.ceil(poses / SHARD_POSES)))
    elif isinstance(shards, bool) or not isinstance(shards, int):
        raise TypeError(f"shards: must be a whole number of shards or None (got {type(shards).__name__})")
    elif not 1 <= shards <= poses:
        raise StewartError(f"shards: must be between 1 and the grid's {poses} poses (got {shards})")
    else:
        n = shards
    if not isinstance(compression, str):
        raise TypeError(f"compression: must be a Parquet codec name (got {type(compression).__name__})")
    if compression not in COMPRESSIONS:
        raise StewartError(f"compression: must be one of {', '.join(COMPRESSIONS)} (got {compression!r})")
    old = sorted(e for e in os.listdir(folder) if e.startswith("shard=")) if os.path.isdir(folder) else []
    if old and not overwrite:
        raise StewartError(
            f"path: the folder already holds a map ({old[0]!r}, … {len(old)} entries named shard=*) "
            f"(got {folder!r}); pass overwrite=True to replace it, or another folder"
        )
    for e in old:
        entry = os.path.join(folder, e)
        if os.path.isdir(entry) and not os.path.islink(entry):
            shutil.rmtree(entry)
        else:
            os.remove(entry)
    os.makedirs(folder, exist_ok=True)

    futures = client.map(
        _sweep_shard,
        [p] * n,
        [grid] * n,
        range(1, n + 1),
        [n] * n,
        [sweep_columns] * n,
        [written] * n,
        [frame] * n,
        [folder] * n,
        [compression] * n,
        key=[f"stewart-vib-shard-{uuid.uuid4().hex[:8]}-{k}-of-{n}" for k in range(1, n + 1)],
        pure=False,
    )
    from distributed import wait

    wait(futures)  # every task ends (well or not) before a failure is raised
    parts = client.gather(futures)
    parts.sort(key=lambda part: part[0])
    summary = parts[0][1]
    for _k, s, _threads in parts[1:]:
        summary = summary.merge(s)
    return summary
