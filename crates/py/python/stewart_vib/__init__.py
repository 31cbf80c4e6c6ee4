"""Vibration and over-damping analysis of Stewart platforms (hexapods).

After Selig & Ding, *Theory of Vibrations in Stewart Platforms*: legs as spring-dashpots,
the stiffness ``K``, damping ``D`` and inertia ``N`` matrices, Ball's harmonic screws, the
12 damped eigen-solutions, the over-damping condition ``ξ²K − 4N ≻ 0`` (Duffin's for
non-proportional damping) and Patterson–Lipkin eigenstiffnesses, per pose or swept over a
workspace grid in parallel.

Conventions
-----------
* SI units and radians everywhere in the API (m, kg, s, N, rad). Grid specs and the sweep's
  output columns use degrees for angles, and every column name carries its unit.
* A ``pose`` is a :class:`Pose` or 6 numbers ``x, y, z`` (m), ``roll, pitch, yaw`` (rad),
  with ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``; a platform joint ``bᴾ`` sits at ``p + R bᴾ``.
* Screws (twists) are 6-vectors ``(ω; v)``, angular part first, ``v`` the velocity of the
  point at the frame's origin; wrenches are ``(M; F)``, moment first. 6×6 matrices act on
  such screws, and columns of 6×6 screw arrays are screws.
* ``frame`` is ``"base"``, ``"platform"``, ``"com"`` (origin at the centre of mass, axes
  along the principal axes) or a 4×4 homogeneous matrix ``[[R, o], [0, 1]]``: the frame's
  axes and origin in the base frame. A matrix in frame F is ``Xᵀ M X`` with
  ``X = [[R, 0], [[o]× R, R]]``.
* Eigen-output is sorted ascending, with deterministic signs.
* Every error is a :class:`StewartError` (a ``ValueError``) naming the argument and value.

Sweep results
-------------
``Platform.evaluate`` and ``Platform.sweep`` return a ``dict`` of numpy columns named as the
``stewart-sweep`` CLI's (``pose_id, x_m, …, yaw_deg, reachable, …``), so
``pandas.DataFrame(result)`` and ``polars.DataFrame(result)`` take it as it is. Columns that
can be null are ``numpy.ma.MaskedArray``\\ s, masked where null (the analysis columns of an
unreachable pose, ``min_eig``/``margin`` under non-proportional damping, ``xi_req_s`` at a
singular pose); the data under the mask is NaN (floats) or False (booleans). pandas reads
them as NaN / missing, polars and pyarrow as nulls. :func:`to_arrow` makes a
``pyarrow.Table`` with real nulls and the CLI's schema.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ._native import (
    Analysis,
    Eigenstiffnesses,
    Legs,
    Modes,
    Overdamping,
    Payload,
    Platform,
    Pose,
    StewartError,
    __version__,
    column_info,
    eigenstiffnesses,
)

if TYPE_CHECKING:
    import pyarrow

__all__ = [
    "Analysis",
    "Eigenstiffnesses",
    "Legs",
    "Modes",
    "Overdamping",
    "Payload",
    "Platform",
    "Pose",
    "StewartError",
    "__version__",
    "column_info",
    "eigenstiffnesses",
    "evaluate",
    "sweep",
    "sweep_table",
    "to_arrow",
]


def evaluate(
    poses: Any,
    *,
    platform: Platform | None = None,
    frame: Any = None,
    columns: str | Sequence[str] | None = None,
    threads: int | None = None,
) -> dict[str, np.ndarray]:
    """``Platform.evaluate`` on ``platform`` (default: the default platform)."""
    p = Platform.default() if platform is None else platform
    return p.evaluate(poses, frame=frame, columns=columns, threads=threads)


def sweep(
    grid: str = "",
    *,
    platform: Platform | None = None,
    columns: str | Sequence[str] | None = None,
    shard: str | tuple[int, int] | None = None,
    frame: Any = None,
    threads: int | None = None,
) -> dict[str, np.ndarray]:
    """``Platform.sweep`` on ``platform`` (default: the default platform)."""
    p = Platform.default() if platform is None else platform
    return p.sweep(grid, columns=columns, shard=shard, frame=frame, threads=threads)


def to_arrow(columns: Mapping[str, np.ndarray], metadata: Mapping[str, str] | None = None) -> pyarrow.Table:
    """A ``pyarrow.Table`` of a result of ``evaluate``/``sweep``: masked entries become
    nulls; masked-array columns are nullable fields, plain arrays non-nullable ones (the
    CLI's Parquet schema). Needs pyarrow (``pip install stewart-vib[arrow]``)."""
    try:
        import pyarrow as pa
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("stewart_vib.to_arrow needs pyarrow: pip install pyarrow") from e
    arrays = []
    fields = []
    for name, col in columns.items():
        if isinstance(col, np.ma.MaskedArray):
            arr = pa.array(np.ma.getdata(col), mask=np.ma.getmaskarray(col))
            fields.append(pa.field(name, arr.type, nullable=True))
        else:
            arr = pa.array(np.asarray(col))
            fields.append(pa.field(name, arr.type, nullable=False))
        arrays.append(arr)
    schema = pa.schema(fields, metadata=dict(metadata) if metadata else None)
    return pa.Table.from_arrays(arrays, schema=schema)


def sweep_table(
    grid: str = "",
    *,
    platform: Platform | None = None,
    columns: str | Sequence[str] | None = None,
    shard: str | tuple[int, int] | None = None,
    frame: Any = None,
    threads: int | None = None,
) -> pyarrow.Table:
    """:func:`sweep` as a ``pyarrow.Table`` (with real nulls). The schema metadata has the
    CLI's Parquet footer keys (``Platform.sweep_metadata``): version, normalised platform
    (JSON), grid, frame, shard, pose ids, columns. ``pyarrow.parquet.write_table`` then
    writes what ``stewart-sweep`` writes."""
    p = Platform.default() if platform is None else platform
    result = p.sweep(grid, columns=columns, shard=shard, frame=frame, threads=threads)
    metadata = p.sweep_metadata(grid, columns=columns, shard=shard, frame=frame)
    return to_arrow(result, metadata)
