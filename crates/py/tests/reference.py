"""An independent numpy/scipy model of a Stewart platform, written from the paper (Selig &
Ding) and the conventions below, never calling the wheel: the tests compare the wheel with it.

Conventions: screws (ω; v), wrenches (M; F), R = Rz(yaw) Ry(pitch) Rx(roll), SI units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg


@dataclass
class Model:
    a: np.ndarray  # (6, 3) base joints, base frame
    b: np.ndarray  # (6, 3) platform joints, platform frame
    mass: float
    com: np.ndarray  # (3,) platform frame
    inertia: np.ndarray  # (3, 3) about com, platform axes
    k: np.ndarray  # (6,)
    delta: np.ndarray  # (6,)
    length_min: float | None = None
    length_max: float | None = None

    @staticmethod
    def from_dict(d: dict) -> Model:
        g = d["geometry"]
        if "symmetric" in g:
            s = g["symmetric"]
            a, b = symmetric_joints(s["base_radius"], s["platform_radius"], s["base_gap_deg"], s["platform_gap_deg"])
        else:
            a, b = np.array(g["base_joints"], float), np.array(g["platform_joints"], float)
        legs = d["legs"]
        per_leg = lambda v: np.full(6, float(v)) if np.ndim(v) == 0 else np.array(v, float)  # noqa: E731
        return Model(
            a=a,
            b=b,
            mass=float(d["payload"]["mass"]),
            com=np.array(d["payload"]["com"], float),
            inertia=np.array(d["payload"]["inertia"], float),
            k=per_leg(legs["stiffness"]),
            delta=per_leg(legs["damping"]),
            length_min=legs.get("length_min"),
            length_max=legs.get("length_max"),
        )


def symmetric_joints(rb: float, rp: float, gap_b_deg: float, gap_p_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Base pair k at 120k° ± gap_b/2; its legs go to platform joints at 120k° ± (60° − gap_p/2)."""
    a, b = [], []
    for k in range(3):
        for sign in (-1.0, 1.0):
            tb = math.radians(120.0 * k + sign * gap_b_deg / 2.0)
            tp = math.radians(120.0 * k + sign * (60.0 - gap_p_deg / 2.0))
            a.append([rb * math.cos(tb), rb * math.sin(tb), 0.0])
            b.append([rp * math.cos(tp), rp * math.sin(tp), 0.0])
    return np.array(a), np.array(b)


def rot_x(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotation(pose) -> np.ndarray:
    _, _, _, roll, pitch, yaw = pose
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def skew(v) -> np.ndarray:
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def platform_joints_base(m: Model, pose) -> np.ndarray:
    """b_i = p + R b_iᴾ, (6, 3)."""
    p, r = np.asarray(pose[:3], float), rotation(pose)
    return p + m.b @ r.T


def leg_lengths(m: Model, pose) -> np.ndarray:
    return np.linalg.norm(platform_joints_base(m, pose) - m.a, axis=1)


def reachable(m: Model, pose) -> bool:
    lengths = leg_lengths(m, pose)
    lo = -np.inf if m.length_min is None else m.length_min
    hi = np.inf if m.length_max is None else m.length_max
    return bool(np.all((lengths >= lo) & (lengths <= hi)))


def leg_wrenches(m: Model, pose) -> np.ndarray:
    """W = [w_1 … w_6], w_i = (a_i × u_i; u_i), base frame."""
    b = platform_joints_base(m, pose)
    u = (b - m.a) / np.linalg.norm(b - m.a, axis=1)[:, None]
    return np.vstack([np.cross(m.a, u).T, u.T])


def stiffness_base(m: Model, pose) -> np.ndarray:
    w = leg_wrenches(m, pose)
    return w @ np.diag(m.k) @ w.T


def damping_base(m: Model, pose) -> np.ndarray:
    w = leg_wrenches(m, pose)
    return w @ np.diag(m.delta) @ w.T


def inertia_base(m: Model, pose) -> np.ndarray:
    """N = [[R Ic Rᵀ − m C², m C], [m Cᵀ, m I]], C = [c]×, c = p + R cᴾ."""
    r = rotation(pose)
    c = np.asarray(pose[:3], float) + r @ m.com
    cm = skew(c)
    io = r @ m.inertia @ r.T - m.mass * cm @ cm
    return np.block([[io, m.mass * cm], [m.mass * cm.T, m.mass * np.eye(3)]])


def principal_axes(ic: np.ndarray) -> np.ndarray:
    """Columns along the principal axes, ascending moments, largest-|·| entry positive, then
    right-handed (the third column flipped if needed)."""
    _, vecs = np.linalg.eigh(ic)
    for j in range(3):
        if vecs[np.argmax(np.abs(vecs[:, j])), j] < 0:
            vecs[:, j] = -vecs[:, j]
    if np.linalg.det(vecs) < 0:
        vecs[:, 2] = -vecs[:, 2]
    return vecs


def homogeneous(r: np.ndarray, o) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = r
    t[:3, 3] = o
    return t


def frame_at(m: Model, pose, frame) -> np.ndarray:
    """The frame's 4×4 homogeneous matrix in the base frame."""
    r = rotation(pose)
    p = np.asarray(pose[:3], float)
    if isinstance(frame, str):
        if frame == "base":
            return np.eye(4)
        if frame == "platform":
            return homogeneous(r, p)
        if frame == "com":
            return homogeneous(r @ principal_axes(m.inertia), p + r @ m.com)
        raise ValueError(frame)
    return np.asarray(frame, float)


def twist_to_base(t: np.ndarray) -> np.ndarray:
    """X = [[R, 0], [[o]× R, R]]: s_base = X s_frame."""
    r, o = t[:3, :3], t[:3, 3]
    return np.block([[r, np.zeros((3, 3))], [skew(o) @ r, r]])


def in_frame(mat: np.ndarray, t: np.ndarray) -> np.ndarray:
    x = twist_to_base(t)
    return x.T @ mat @ x


def matrices(m: Model, pose, frame="base") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = frame_at(m, pose, frame)
    return (
        in_frame(stiffness_base(m, pose), t),
        in_frame(damping_base(m, pose), t),
        in_frame(inertia_base(m, pose), t),
    )


def frequencies_rad_s(k: np.ndarray, n: np.ndarray) -> np.ndarray:
    mu2 = scipy.linalg.eigh(k, n, eigvals_only=True)
    return np.sqrt(np.clip(mu2, 0.0, None))


def eigenvalues12(k: np.ndarray, d: np.ndarray, n: np.ndarray) -> np.ndarray:
    """The 12 λ of (λ²N + λD + K) z = 0 from A = [[0, I], [−N⁻¹K, −N⁻¹D]]."""
    a = np.block([[np.zeros((6, 6)), np.eye(6)], [-np.linalg.solve(n, k), -np.linalg.solve(n, d)]])
    return scipy.linalg.eig(a, right=False)


def duffin_overdamped(k: np.ndarray, d: np.ndarray, n: np.ndarray, lam: np.ndarray) -> bool:
    """All 12 λ real and Q(σ) = σ²N + σD + K negative definite between the 6th and 7th."""
    if np.any(np.abs(lam.imag) > 1e-9 * np.abs(lam)):
        return False
    r = np.sort(lam.real)
    sigma = 0.5 * (r[5] + r[6])
    q = sigma**2 * n + sigma * d + k
    return bool(np.linalg.eigvalsh(q).max() < 0)


def match(actual: np.ndarray, expected: np.ndarray) -> np.ndarray:
    """`actual` reordered to pair each entry with the nearest of `expected` (optimal matching)."""
    from scipy.optimize import linear_sum_assignment

    cost = np.abs(np.asarray(expected)[:, None] - np.asarray(actual)[None, :])
    rows, cols = linear_sum_assignment(cost)
    out = np.empty_like(np.asarray(actual))
    out[rows] = np.asarray(actual)[cols]
    return out


def load_wrench(m: Model, pose, gravity, force, point=None, leg_mass=None) -> np.ndarray:
    """G = Σ_j (x_j × f_j; f_j), base frame: the payload's weight at its centre of mass, `force`
    at `point` (platform frame; None: the centre of mass) and, with `leg_mass` = (m1, r1, m2, r2)
    (each (6,): the lower body's mass and distance from the base joint, the upper body's from the
    platform joint), each leg's weight carried by its platform joint b_i:
    f_i = m2 g + α_i (I − u uᵀ) g / L, α_i = m1 r1 − m2 r2 (from the bodies' potential
    −m2 g·(b − r2 u) − m1 g·(a + r1 u), whose gradient in b is f_i)."""
    g, f = np.asarray(gravity, float), np.asarray(force, float)
    p, r = np.asarray(pose[:3], float), rotation(pose)
    c = p + r @ m.com
    x_f = p + r @ (m.com if point is None else np.asarray(point, float))
    wrench = np.concatenate([np.cross(c, m.mass * g) + np.cross(x_f, f), m.mass * g + f])
    if leg_mass is not None:
        m1, r1, m2, r2 = (np.asarray(v, float) for v in leg_mass)
        b = platform_joints_base(m, pose)
        for i in range(6):
            d = b[i] - m.a[i]
            length = np.linalg.norm(d)
            u = d / length
            alpha = m1[i] * r1[i] - m2[i] * r2[i]
            fi = m2[i] * g + alpha * (g - u * (u @ g)) / length
            wrench += np.concatenate([np.cross(b[i], fi), fi])
    return wrench


def leg_forces(m: Model, pose, gravity, force, point=None, leg_mass=None) -> np.ndarray:
    """The springs' forces T (compression positive: leg i pushes the platform along u_i) that
    balance the load: Σ T_i w_i + G = 0, T = −W⁻¹ G."""
    return -np.linalg.solve(leg_wrenches(m, pose), load_wrench(m, pose, gravity, force, point, leg_mass))


def rodrigues(theta) -> np.ndarray:
    """exp([θ]×)."""
    t = np.linalg.norm(theta)
    if t == 0.0:
        return np.eye(3)
    k = skew(np.asarray(theta) / t)
    return np.eye(3) + math.sin(t) * k + (1.0 - math.cos(t)) * (k @ k)


def loaded_potential_hessian(m: Model, pose, gravity, force, point=None, h=1e-6) -> np.ndarray:
    """The Hessian of the total potential of a loaded platform with massless legs at `pose`, by
    central differences in the chart s = (θ; t) ↦ the platform moved by x ↦ exp([θ]×) x + t
    (base frame): the springs ½ k (L − L₀)² with the rest lengths L₀ = L + T/k that make the pose
    the equilibrium, the payload's weight −m g·c and the dead force −f·x_f. Base frame, (ω; v)."""
    g, f = np.asarray(gravity, float), np.asarray(force, float)
    t_legs = leg_forces(m, pose, gravity, force, point)
    p0, r0 = np.asarray(pose[:3], float), rotation(pose)
    b0 = p0 + m.b @ r0.T
    c0 = p0 + r0 @ m.com
    xf0 = p0 + r0 @ (m.com if point is None else np.asarray(point, float))
    l0 = np.linalg.norm(b0 - m.a, axis=1)
    rest = l0 + t_legs / m.k

    def potential(s):
        rot, t = rodrigues(s[:3]), s[3:]
        b = b0 @ rot.T + t
        lengths = np.linalg.norm(b - m.a, axis=1)
        # the load's terms as differences from the pose, to keep their large constants out
        dc = (c0 @ rot.T + t) - c0
        dxf = (xf0 @ rot.T + t) - xf0
        return 0.5 * np.sum(m.k * (lengths - rest) ** 2) - m.mass * (g @ dc) - f @ dxf

    hess = np.zeros((6, 6))
    for i in range(6):
        for j in range(6):
            e_i, e_j = np.eye(6)[i] * h, np.eye(6)[j] * h
            hess[i, j] = (
                potential(e_i + e_j) - potential(e_i - e_j) - potential(-e_i + e_j) + potential(-e_i - e_j)
            ) / (4.0 * h * h)
    return 0.5 * (hess + hess.T)
