"""Vibration and over-damping analysis of Stewart platforms (hexapods).

After Selig & Ding, *Theory of Vibrations in Stewart Platforms*: legs as spring-dashpots,
the stiffness ``K``, damping ``D`` and inertia ``N`` matrices, Ball's harmonic screws, the
12 damped eigen-solutions, the over-damping condition ``ξ²K − 4N ≻ 0`` (Duffin's for
non-proportional damping) and Patterson–Lipkin eigenstiffnesses, per pose or swept over a
workspace grid in parallel.

Beyond the paper's massless spring-dashpot legs, a platform may have real struts and joints
(the platform file's ``[legs.mass]``, ``[legs.actuator]``, ``legs.xi`` and ``[joints]``):
leg bodies that add to ``N`` (:attr:`Legs.mass`), a hydraulic cylinder whose oil columns
make each leg's stiffness depend on its length, ``k(L)`` (:attr:`Legs.actuator`,
:meth:`Platform.leg_stiffness`), damping given as ``δᵢ = ξ·kᵢ`` (:attr:`Legs.xi`), and joint
stiffness and friction that add to ``K`` and ``D`` (:attr:`Platform.joints`). Friction in the
joints, or a constant leg damping with a varying ``k``, makes the damping non-proportional
(:attr:`Platform.proportional_xi` is None): Duffin's condition decides, and
``damping_scale_req`` (per pose, and the sweep's ``design`` column) is the least factor on
the legs' damping that over-damps a pose.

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
* An argument of the wrong type raises ``TypeError``; a wrong value (and any failure of the
  analysis) raises :class:`StewartError`, a ``ValueError``. Both name the argument and value.
* The default ``frame`` is ``"com"`` everywhere.
* The per-pose methods raise ``StewartError`` at a pose with a leg outside its stroke (where
  the sweep writes nulls), unless ``check_stroke=False`` (a platform with ``[legs.actuator]``
  raises there anyway: ``k(L)`` is defined inside the stroke only).

Sweep results
-------------
``Platform.evaluate`` and ``Platform.sweep`` return a :class:`Result`, a ``dict`` of numpy
columns named as the
``stewart-sweep`` CLI's (``pose_id, x_m, …, yaw_deg, reachable, …``), so
``pandas.DataFrame(result)`` and ``polars.DataFrame(result)`` take it as it is. Columns that
can be null are ``numpy.ma.MaskedArray``\\ s, masked where null (the analysis columns of an
unreachable pose, ``min_eig``/``margin`` under non-proportional damping, ``xi_req_s`` and
``damping_scale_req`` at a singular pose); the data under the mask is NaN (floats) or False (booleans). pandas reads
them as NaN / missing, polars and pyarrow as nulls. :func:`to_arrow` (or
``Result.to_arrow``) makes a ``pyarrow.Table`` with real nulls and the CLI's schema;
``Result.to_pandas`` a DataFrame with nullable ``boolean`` / ``Float64`` columns;
``Result.to_xarray`` an ``xarray.Dataset`` on the sweep's grid. :func:`read_map` reads the
``stewart-sweep`` CLI's Parquet files (one map, or its shards) back as a ``Result``.
"""

from __future__ import annotations

from collections.abc import Callable as _Callable
from collections.abc import Sequence as _Sequence
from typing import TYPE_CHECKING

from ._native import (
    Actuator,
    Analysis,
    Eigenstiffnesses,
    Joint,
    Load,
    Joints,
    LegBody,
    LegMass,
    Legs,
    Modes,
    Overdamping,
    Payload,
    Platform,
    Pose,
    StewartError,
    Summary,
    __version__,
    column_info,
    eigenstiffnesses,
)
from ._result import Grid, Result, read_map, to_arrow

if TYPE_CHECKING:
    import pyarrow

    from ._native import FrameLike

__all__ = [
    "Actuator",
    "Analysis",
    "Eigenstiffnesses",
    "Grid",
    "Joint",
    "Load",
    "Joints",
    "LegBody",
    "LegMass",
    "Legs",
    "Modes",
    "Overdamping",
    "Payload",
    "Platform",
    "Pose",
    "Result",
    "StewartError",
    "Summary",
    "__version__",
    "column_info",
    "eigenstiffnesses",
    "evaluate",
    "read_map",
    "sweep",
    "sweep_table",
    "to_arrow",
]


def __dir__() -> list[str]:
    return sorted(__all__)


def evaluate(
    poses: object,
    *,
    platform: Platform | None = None,
    frame: FrameLike | None = None,
    columns: str | _Sequence[str] | None = None,
    degrees: bool = False,
    threads: int | None = None,
    progress: bool | _Callable[[int, int], object] | None = None,
) -> Result:
    """``Platform.evaluate`` on ``platform`` (default: the default platform)."""
    p = Platform.default() if platform is None else platform
    return p.evaluate(poses, frame=frame, columns=columns, degrees=degrees, threads=threads, progress=progress)


def sweep(
    grid: str = "",
    *,
    platform: Platform | None = None,
    columns: str | _Sequence[str] | None = None,
    shard: str | tuple[int, int] | None = None,
    frame: FrameLike | None = None,
    threads: int | None = None,
    max_poses: int | None = None,
    progress: bool | _Callable[[int, int], object] | None = None,
) -> Result:
    """``Platform.sweep`` on ``platform`` (default: the default platform)."""
    p = Platform.default() if platform is None else platform
    return p.sweep(
        grid, columns=columns, shard=shard, frame=frame, threads=threads, max_poses=max_poses, progress=progress
    )


def sweep_table(
    grid: str = "",
    *,
    platform: Platform | None = None,
    columns: str | _Sequence[str] | None = None,
    shard: str | tuple[int, int] | None = None,
    frame: FrameLike | None = None,
    threads: int | None = None,
) -> pyarrow.Table:
    """:func:`sweep` as a ``pyarrow.Table`` (with real nulls). The schema metadata has the
    CLI's Parquet footer keys (``Platform.sweep_metadata``): version, normalised platform
    (JSON), grid, frame, shard, pose ids, columns.
    ``pyarrow.parquet.write_table(table, path, write_page_checksum=True)`` then writes what
    ``stewart-sweep`` writes, a checksum in every page included (which stewart-sweep's
    readers require)."""
    return sweep(grid, platform=platform, columns=columns, shard=shard, frame=frame, threads=threads).to_arrow()
