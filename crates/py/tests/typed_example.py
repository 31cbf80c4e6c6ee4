"""A small typed use of the API: `tests/test_typing.py` checks it with mypy (strict) and
basedpyright, against the package's stubs."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

import stewart_vib as sv


def softest_pose(p: sv.Platform, grid: str) -> tuple[float, float]:
    r: sv.Result = p.sweep(grid, columns=["f_min_hz"], threads=2)
    f = np.ma.filled(r["f_min_hz"], np.inf)
    i = int(np.argmin(f))
    return float(r["x_m"][i]), float(f[i])


def per_pose(p: sv.Platform) -> float:
    pose = sv.Pose(0.0, 0.0, 0.6, 0.0, 0.0, np.radians(5))
    k: npt.NDArray[np.float64] = p.stiffness(pose, frame="base")
    frame = p.frame_matrix(pose, "com")
    m: sv.Modes = p.modes(pose, frame=frame)
    o: sv.Overdamping = p.overdamping(pose.to_array())
    a: sv.Analysis = p.analyze([0.0, 0.0, 0.6, 0.0, 0.0, 0.0], check_stroke=False)
    xi: float | None = o.xi_req_s
    return float(k[0, 0] + m.frequencies_hz[0] + a.condition_number + (xi or 0.0))


def struts(p: sv.Platform) -> float:
    """Real struts: optional constant k and δ, leg bodies, a cylinder, joints, the design."""
    pose = p.home
    k = p.legs.stiffness
    k_at: npt.NDArray[np.float64] = p.leg_stiffness(pose) if k is None else k
    mass: sv.LegMass | None = p.legs.mass
    lower = 0.0 if mass is None else float(mass.lower.mass.sum())
    cylinder: sv.Actuator | None = p.legs.actuator
    a1, _a2 = (0.0, 0.0) if cylinder is None else cylinder.areas
    joint: sv.Joint = p.joints.base
    scale: float | None = p.overdamping(pose).damping_scale_req
    summary = p.sweep("x=-0.1:0.1:3", columns=["default", "design"]).summary()
    design = summary.designed_leg_damping_n_s_per_m
    return float(
        k_at[0] + lower + a1 + joint.stiffness[0] + (scale or 0.0) + (0.0 if design is None else design[0])
        + (p.proportional_xi or 0.0) + (summary.damping_scale_req or 0.0)
    )


def tables(p: sv.Platform) -> int:
    r = p.evaluate(np.zeros((2, 6)) + [0, 0, 0.6, 0, 0, 0], degrees=True)
    grid = sv.Grid("x=-0.1:0.1:3", p)
    return len(r.columns) + len(grid) + len(r.missing)


if __name__ == "__main__":
    p = sv.Platform.default()
    print(softest_pose(p, "x=-0.1:0.1:5"), per_pose(p), struts(p), tables(p))
