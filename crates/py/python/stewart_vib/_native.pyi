"""Type stubs of the native module ``stewart_vib._native`` (re-exported by ``stewart_vib``).

Units are SI and angles radians; screws are ``(ω; v)`` and wrenches ``(M; F)``.
"""

from collections.abc import Callable, Mapping, Sequence
from os import PathLike
from typing import Any, Literal, TypeAlias, final

import numpy as np
import numpy.typing as npt

from ._result import Result

__version__: str

FloatArray: TypeAlias = npt.NDArray[np.float64]
ComplexArray: TypeAlias = npt.NDArray[np.complex128]
PoseLike: TypeAlias = Pose | Sequence[float] | npt.NDArray[np.floating[Any]] | npt.NDArray[np.integer[Any]]
"""A ``Pose`` or 6 numbers ``x, y, z`` (m), ``roll, pitch, yaw`` (rad)."""
FrameLike: TypeAlias = Literal["base", "platform", "com"] | npt.NDArray[np.float64] | Sequence[Sequence[float]]
"""A frame name or a 4×4 homogeneous matrix ``[[R, o], [0, 1]]`` (the frame in the base frame)."""
Columns: TypeAlias = str | Sequence[str]
"""Column selection in the CLI's syntax: ``"default"``, ``"legs"``, ``"modes"``, ``"design"``, ``"all"`` or names."""

class StewartError(ValueError):
    """A bad argument or a failure of the analysis; the message names the argument and value."""

@final
class Pose:
    """Position ``x, y, z`` (m) and orientation ``roll, pitch, yaw`` (rad), ``R = Rz·Ry·Rx``."""

    def __new__(
        cls, x: float = 0.0, y: float = 0.0, z: float = 0.0, roll: float = 0.0, pitch: float = 0.0, yaw: float = 0.0
    ) -> Pose: ...
    @staticmethod
    def from_array(a: PoseLike) -> Pose: ...
    def to_array(self) -> FloatArray:
        """``[x, y, z, roll, pitch, yaw]`` (m, rad), shape (6,)."""
    @property
    def x(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def z(self) -> float: ...
    @property
    def roll(self) -> float: ...
    @property
    def pitch(self) -> float: ...
    @property
    def yaw(self) -> float: ...
    @property
    def position(self) -> FloatArray:
        """Origin of the platform frame in the base frame, m, shape (3,)."""
    @property
    def rotation(self) -> FloatArray:
        """``R``, shape (3, 3): columns are the platform axes in the base frame."""
    @property
    def matrix(self) -> FloatArray:
        """``[[R, p], [0, 1]]``, shape (4, 4)."""
    def __eq__(self, other: object, /) -> bool: ...
    def __hash__(self) -> int: ...

@final
class Payload:
    @property
    def mass(self) -> float:
        """kg."""
    @property
    def com(self) -> FloatArray:
        """Centre of mass, platform frame, m, shape (3,)."""
    @property
    def inertia(self) -> FloatArray:
        """About the centre of mass, platform axes, kg m², shape (3, 3)."""
    @property
    def principal_moments(self) -> FloatArray:
        """Ascending, kg m², shape (3,)."""
    @property
    def principal_axes(self) -> FloatArray:
        """Columns, platform axes, right-handed, shape (3, 3)."""

@final
class Legs:
    @property
    def stiffness(self) -> FloatArray | None:
        """Constant ``kᵢ``, N/m, shape (6,); None for ``k(L)`` (``[legs.actuator]``:
        ``Platform.leg_stiffness(pose)``)."""
    @property
    def damping(self) -> FloatArray | None:
        """Constant ``δᵢ``, N s/m, shape (6,); None when given as ``xi``
        (``Platform.leg_damping(pose)``)."""
    @property
    def xi(self) -> float | None:
        """``ξ`` (s) when the damping is given as ``δᵢ = ξ·kᵢ`` (``legs.xi``)."""
    @property
    def massive(self) -> bool:
        """The legs have bodies (``[legs.mass]``)."""
    @property
    def fluid(self) -> bool:
        """The stiffness is a cylinder's ``k(L)`` (``[legs.actuator]``)."""
    @property
    def mass(self) -> LegMass | None:
        """The legs' two bodies, or None (massless legs)."""
    @property
    def actuator(self) -> Actuator | None:
        """The cylinder that makes ``k(L)``, or None."""
    @property
    def force_max(self) -> FloatArray | None:
        """The largest axial force each actuator holds, N, either sign, shape (6,), or None."""
    @property
    def length_min(self) -> float | None: ...
    @property
    def length_max(self) -> float | None: ...
    @property
    def proportional_xi(self) -> float | None:
        """The legs' part of proportional damping: ``ξ = δ/k`` (s) when equal for every leg at
        every pose, else None. Joints not counted: see ``Platform.proportional_xi``."""
    @property
    def is_ideal(self) -> bool:
        """Massless legs of constant stiffness (the paper's)."""

@final
class LegMass:
    """The two bodies of every leg: ``lower`` turns about the base joint, ``upper`` moves
    with the platform joint."""

    @property
    def lower(self) -> LegBody: ...
    @property
    def upper(self) -> LegBody: ...
    @property
    def is_zero(self) -> bool:
        """No mass and no inertia in any body."""

@final
class LegBody:
    @property
    def mass(self) -> FloatArray:
        """kg, shape (6,)."""
    @property
    def com(self) -> FloatArray:
        """Distance of the centre of mass from the body's joint along the leg, m, shape (6,)."""
    @property
    def inertia(self) -> FloatArray:
        """Transverse moment of inertia about the centre of mass, kg m², shape (6,)."""

@final
class Actuator:
    """``k(L) = β(A₁²/V₁ + A₂²/V₂)``, ``V₁ = V₁⁰ + A₁(L − L_min)``, ``V₂ = V₂⁰ + A₂(L_max − L)``,
    in series with ``k_s`` if given."""

    @property
    def bulk_modulus(self) -> float:
        """β, Pa."""
    @property
    def areas(self) -> tuple[float, float]:
        """``(A₁, A₂)``, m²."""
    @property
    def dead_volumes(self) -> tuple[float, float]:
        """``(V₁⁰, V₂⁰)``, m³."""
    @property
    def series_stiffness(self) -> float | None:
        """``k_s``, N/m."""

@final
class Joints:
    """Universal joints at the base, spherical joints at the platform."""

    @property
    def base(self) -> Joint: ...
    @property
    def platform(self) -> Joint: ...
    @property
    def is_free(self) -> bool: ...

@final
class Joint:
    @property
    def stiffness(self) -> FloatArray:
        """``k_θ`` per leg, N m/rad, shape (6,)."""
    @property
    def damping(self) -> FloatArray:
        """``c_θ`` per leg, N m s/rad, shape (6,)."""
    @property
    def is_free(self) -> bool: ...

@final
class Load:
    """The constant load a platform carries (``[load]``, read-only)."""

    @property
    def gravity(self) -> FloatArray:
        """m/s², base frame, shape (3,): on the payload and on the legs' bodies."""
    @property
    def force(self) -> FloatArray:
        """N, base frame, shape (3,), constant in size and direction."""
    @property
    def point(self) -> FloatArray | None:
        """Where ``force`` acts, m, platform frame, shape (3,); None: the payload's centre of mass."""
    @property
    def is_zero(self) -> bool: ...

@final
class Modes:
    """Harmonic screws (``K s = μ² N s``) and damped eigenvalues (``(λ²N + λD + K) z = 0``)."""

    @property
    def frequencies_rad_s(self) -> FloatArray:
        """``μᵢ``, ascending, rad/s, shape (6,)."""
    @property
    def frequencies_hz(self) -> FloatArray: ...
    @property
    def harmonic_screws(self) -> FloatArray:
        """Columns ``(ω; v)``, shape (6, 6), ``sᵢᵀNsᵢ = 1``, largest-|·| entry positive."""
    @property
    def pitches(self) -> FloatArray:
        """Pitches of the harmonic screws, m/rad (inf: pure translation), shape (6,)."""
    @property
    def eigenvalues(self) -> ComplexArray:
        """The 12 ``λ``, sorted by real then imaginary part, 1/s, shape (12,)."""
    @property
    def damping_ratios(self) -> FloatArray:
        """By ascending natural frequency, shape (6,)."""
    @property
    def zeta_min(self) -> float: ...
    @property
    def decay_min_per_s(self) -> float:
        """``−max Re λ``, 1/s."""
    @property
    def proportional_xi(self) -> float | None: ...

@final
class Overdamping:
    @property
    def min_eig(self) -> float | None:
        """Least eigenvalue of ``ξ²K − 4N`` in the frame (mixed units); None unless proportional."""
    @property
    def margin(self) -> float | None:
        """``ξ²μ_min² − 4``, frame-invariant; None unless proportional."""
    @property
    def overdamped(self) -> bool: ...
    @property
    def xi_req_s(self) -> float | None:
        """``2/μ_min``, s; None at a singular pose."""
    @property
    def damping_scale_req(self) -> float | None:
        """The least common factor on every leg's damping (joints unchanged) that over-damps
        the pose (Duffin); ``ξ_req/ξ`` when ``D = ξK``; None at a singular pose."""

@final
class Summary:
    """The sweep's summary: counts, the pose of smallest margin, the pose that needs the most
    damping and the leg damping that over-damps every reachable pose, and the damping design
    with the ``design`` column (``Result.summary()``)."""
    @staticmethod
    def _from_columns(
        platform: Platform,
        pose_id: npt.NDArray[np.uint64],
        coordinates: FloatArray,
        reachable: npt.NDArray[np.bool_],
        singular: npt.NDArray[np.bool_],
        overdamped: npt.NDArray[np.bool_],
        margin: FloatArray,
        xi_req_s: FloatArray,
        damping_scale_req: FloatArray | None = None,
        stable: npt.NDArray[np.bool_] | None = None,
        overloaded: npt.NDArray[np.bool_] | None = None,
        leg_forces: FloatArray | None = None,
    ) -> Summary: ...
    @staticmethod
    def _from_state(state: Any) -> Summary: ...
    def merge(self, later: Summary) -> Summary:
        """This summary's rows followed by ``later``'s (the next shards, in pose-id order)."""
    @property
    def poses(self) -> int: ...
    @property
    def reachable(self) -> int: ...
    @property
    def overdamped(self) -> int: ...
    @property
    def singular(self) -> int: ...
    @property
    def unstable(self) -> int:
        """Reachable poses a load makes statically unstable (0 without a load)."""
    @property
    def overloaded(self) -> int:
        """Poses inside the stroke whose load needs more than ``legs.force_max``."""
    @property
    def max_leg_force_n(self) -> float | None:
        """The leg force of largest magnitude over the reachable poses (N, compression
        positive), or None without the load columns."""
    @property
    def xi_req_s(self) -> float | None:
        """The largest ``ξ = δ/k`` required over the reachable non-singular poses, s."""
    @property
    def min_margin(self) -> float | None: ...
    @property
    def leg_damping_n_s_per_m(self) -> FloatArray | None:
        """``δ = ξ·k`` per leg for the largest ``ξ`` required, shape (6,); None unless ``k`` is constant."""
    @property
    def damping_scale_req(self) -> float | None:
        """The largest ``damping_scale_req`` over the reachable poses; None without the ``design`` column."""
    @property
    def designed_leg_damping_n_s_per_m(self) -> FloatArray | None:
        """``damping_scale_req`` times the legs' constant ``δᵢ``, N s/m, shape (6,)."""
    @property
    def designed_leg_xi_s(self) -> float | None:
        """``damping_scale_req`` times the legs' ``ξ`` (s), when their damping is given as ``xi``."""
    def to_dict(self) -> dict[str, Any]:
        """As ``stewart-sweep summary --json`` (without ``grid``, ``frame``, ``platform``, ``files``)."""
    def __eq__(self, other: object, /) -> bool: ...

@final
class Eigenstiffnesses:
    @property
    def values(self) -> ComplexArray:
        """``γᵢ``, shape (6,)."""
    @property
    def screws(self) -> FloatArray | None:
        """Principal screws as unit columns ``(ω; v)``; None when some γ is complex."""
    @property
    def pitches(self) -> FloatArray | None: ...
    @property
    def positive_definite(self) -> bool: ...

@final
class Analysis:
    @property
    def pose(self) -> Pose: ...
    @property
    def frame(self) -> FloatArray:
        """4×4 homogeneous matrix of the frame of the matrices."""
    @property
    def leg_lengths(self) -> FloatArray: ...
    @property
    def reachable(self) -> bool:
        """Every leg inside its stroke (False only with ``check_stroke=False``)."""
    @property
    def singular(self) -> bool: ...
    @property
    def condition_number(self) -> float: ...
    @property
    def wrenches(self) -> FloatArray: ...
    @property
    def stiffness(self) -> FloatArray: ...
    @property
    def damping(self) -> FloatArray: ...
    @property
    def inertia(self) -> FloatArray: ...
    @property
    def damping_legs(self) -> FloatArray:
        """The legs' part of ``D``, ``Σ δᵢ wᵢwᵢᵀ``, in the frame (``damping`` less the joints')."""
    @property
    def leg_stiffness(self) -> FloatArray:
        """``kᵢ`` at the pose, N/m, shape (6,)."""
    @property
    def leg_damping(self) -> FloatArray:
        """``δᵢ`` at the pose, N s/m, shape (6,)."""
    @property
    def damping_scale_req(self) -> float | None:
        """As ``Overdamping.damping_scale_req``."""
    @property
    def stable(self) -> bool | None:
        """With ``[load]``: the loaded ``K`` positive definite; None without a load."""
    @property
    def leg_forces(self) -> FloatArray | None:
        """With ``[load]``: leg forces, N, compression positive, shape (6,); else None."""
    @property
    def geometric_stiffness(self) -> FloatArray | None:
        """With ``[load]``: ``K_g``, the load's part of ``stiffness``, in the frame, shape (6, 6)."""
    @property
    def overloaded(self) -> bool:
        """A leg force beyond its ``legs.force_max`` (then ``reachable`` is False)."""
    @property
    def modes(self) -> Modes: ...
    @property
    def overdamping(self) -> Overdamping: ...

@final
class Platform:
    """A Stewart platform: six spring-dashpot legs ``aᵢ → bᵢ`` (optionally with bodies and
    ``k(L)``), a rigid payload, joints (free, or stiff and rubbing), a home pose."""

    @staticmethod
    def default() -> Platform: ...
    @staticmethod
    def from_file(path: str | PathLike[str]) -> Platform:
        """TOML, or JSON if the extension is ``.json``."""
    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> Platform:
        """The platform file's fields (``name``, ``geometry``, ``payload``, ``legs``, ``joints``, ``home``)."""
    @staticmethod
    def from_json(s: str) -> Platform: ...
    @staticmethod
    def symmetric(
        base_radius: float = 0.5,
        platform_radius: float = 0.3,
        base_gap: float = 0.3490658503988659,
        platform_gap: float = 0.3490658503988659,
        *,
        mass: float = 50.0,
        com: npt.ArrayLike | None = None,
        inertia: npt.ArrayLike | None = None,
        stiffness: float | npt.ArrayLike | None = None,
        damping: float | npt.ArrayLike | None = None,
        length_min: float | None = None,
        length_max: float | None = None,
        home: PoseLike | None = None,
        name: str = "symmetric-6-6",
    ) -> Platform:
        """Symmetric 6-6 generator; gaps in rad (default 20°); defaults are the default
        platform's except no stroke limits."""
    def to_json(self) -> str: ...
    def to_dict(self) -> dict[str, Any]: ...
    @property
    def name(self) -> str: ...
    @property
    def base_joints(self) -> FloatArray:
        """``aᵢ``, base frame, m, shape (6, 3)."""
    @property
    def platform_joints(self) -> FloatArray:
        """``bᵢᴾ``, platform frame, m, shape (6, 3)."""
    @property
    def payload(self) -> Payload: ...
    @property
    def legs(self) -> Legs: ...
    @property
    def joints(self) -> Joints: ...
    @property
    def load(self) -> Load | None:
        """The constant load (``[load]``), or None."""
    @property
    def home(self) -> Pose: ...
    @property
    def proportional_xi(self) -> float | None:
        """``ξ`` (s) when ``D = ξK`` at every pose: legs ``δᵢ = ξkᵢ`` and joints ``c_θ = ξk_θ``."""
    @property
    def is_ideal(self) -> bool:
        """Massless legs of constant stiffness, free joints (the paper's model)."""
    def leg_lengths(self, pose: PoseLike) -> FloatArray:
        """m, shape (6,)."""
    def leg_stiffness(self, pose: PoseLike, *, check_stroke: bool = True) -> FloatArray:
        """``kᵢ`` at the pose (``k(L)`` with ``[legs.actuator]``), N/m, shape (6,)."""
    def leg_damping(self, pose: PoseLike, *, check_stroke: bool = True) -> FloatArray:
        """``δᵢ`` at the pose (``ξ·kᵢ`` with ``legs.xi``), N s/m, shape (6,)."""
    def reachable(self, pose: PoseLike) -> bool: ...
    def leg_forces(self, pose: PoseLike) -> FloatArray | None:
        """Leg forces holding the ``[load]``, N, compression positive, shape (6,); None without a load."""
    def leg_wrenches(self, pose: PoseLike, frame: FrameLike | None = None, *, check_stroke: bool = True) -> FloatArray:
        """Columns ``(aᵢ×uᵢ; uᵢ)`` in ``frame``, shape (6, 6)."""
    def stiffness(self, pose: PoseLike, frame: FrameLike | None = None, *, check_stroke: bool = True) -> FloatArray:
        """``K = Σ kᵢ wᵢwᵢᵀ`` and the joints' stiffness, in ``frame``, shape (6, 6)."""
    def damping(self, pose: PoseLike, frame: FrameLike | None = None, *, check_stroke: bool = True) -> FloatArray:
        """``D = Σ δᵢ wᵢwᵢᵀ`` and the joints' friction, in ``frame``, shape (6, 6)."""
    def inertia(self, pose: PoseLike, frame: FrameLike | None = None, *, check_stroke: bool = True) -> FloatArray:
        """``N`` (payload and legs' bodies) about the frame's origin, in ``frame``, shape (6, 6)."""
    def frame_matrix(self, pose: PoseLike, frame: FrameLike | None = None) -> FloatArray:
        """The frame at the pose as a 4×4 homogeneous matrix in the base frame."""
    def modes(self, pose: PoseLike, frame: FrameLike | None = None, *, check_stroke: bool = True) -> Modes: ...
    def overdamping(
        self, pose: PoseLike, frame: FrameLike | None = None, *, check_stroke: bool = True
    ) -> Overdamping: ...
    def analyze(self, pose: PoseLike, frame: FrameLike | None = None, *, check_stroke: bool = True) -> Analysis: ...
    def certify(self, box: str, *, tol: float = 1e-3, max_evals: int = 5000000) -> dict[str, Any]:
        """The workspace certificate over a box of poses (``"x=-0.1:0.1,yaw=-10:10"``, m and deg):
        ``mu_lower_rad_s`` (sound lower bound of the least ``μ_min`` over the reachable poses),
        ``mu_upper_rad_s`` (attained at ``worst_pose``), ``xi_req_lower_s``/``xi_req_upper_s``
        (``None`` when infinite), ``verdict``, ``cells``, ``evaluations``, …: the fields of
        ``stewart-sweep certify --json``."""
    def evaluate(
        self,
        poses: object,
        *,
        frame: FrameLike | None = None,
        columns: Columns | None = None,
        degrees: bool = False,
        threads: int | None = None,
        progress: bool | Callable[[int, int], object] | None = None,
    ) -> Result:
        """Columns for an (n, 6) array of poses (m, rad; deg with ``degrees=True``) or a table
        read by column name (``x_m … yaw_deg`` or ``x … yaw``); nullable columns are masked."""
    def sweep(
        self,
        grid: str | None = None,
        *,
        columns: Columns | None = None,
        shard: str | tuple[int, int] | None = None,
        frame: FrameLike | None = None,
        threads: int | None = None,
        max_poses: int | None = None,
        progress: bool | Callable[[int, int], object] | None = None,
    ) -> Result:
        """Columns for a grid (CLI syntax, angles in degrees), rows in pose-id order."""
    def sweep_metadata(
        self,
        grid: str | None = None,
        *,
        columns: Columns | None = None,
        shard: str | tuple[int, int] | None = None,
        frame: FrameLike | None = None,
    ) -> dict[str, str]:
        """The CLI's ``stewart_vib.*`` Parquet footer keys for this sweep."""
    def __eq__(self, other: object, /) -> bool: ...

def eigenstiffnesses(matrix: npt.ArrayLike) -> Eigenstiffnesses:
    """Patterson–Lipkin eigenstiffnesses of a symmetric 6×6 matrix: ``M s = γ Q₀ s``."""

def column_info(columns: Columns | None = None) -> list[tuple[str, str, bool]]:
    """``(name, dtype, nullable)`` of each selected column, in output order."""

def _rebuild(kind: str, platform: Platform, pose: PoseLike, frame: FrameLike, check_stroke: bool) -> Any:
    """Unpickle a ``Modes``, ``Overdamping`` or ``Analysis`` (analyses the pose again)."""
def _column_units() -> dict[str, str]:
    """``{column: unit}`` of every column (``""``: dimensionless)."""

def _grid_axes(grid: str, platform: Platform) -> tuple[str, list[tuple[str, str, bool, FloatArray]]]:
    """``(normalised grid, [(axis, column, named, values)])``."""

def _cli_main(argv: list[str]) -> int:
    """Run the ``stewart-sweep`` command line ``argv`` (its name first): the exit status."""
