"""Seeded generators shared by the tests: random platforms (as platform-file dicts), poses, frames."""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation


def random_platform_dict(rng: np.random.Generator, damping: str = "proportional", stroke: bool = False) -> dict:
    """A perturbed 6-6 platform with explicit joints, a payload with distinct principal
    moments in random axes, and per-leg stiffness. `damping`: "proportional" (δᵢ = ξ kᵢ),
    "general" (six unrelated δᵢ, heavy) or "light" (six unrelated δᵢ, under-damped)."""
    a, b = [], []
    for k in range(3):
        for s in (-1.0, 1.0):
            tb = math.radians(120 * k + s * 10) + rng.normal(0, 0.03)
            tp = math.radians(120 * k + s * 50) + rng.normal(0, 0.03)
            a.append([0.5 * math.cos(tb), 0.5 * math.sin(tb), rng.normal(0, 0.01)])
            b.append([0.3 * math.cos(tp), 0.3 * math.sin(tp), rng.normal(0, 0.01)])
    i1, i2 = rng.uniform(1.5, 2.5, 2)
    i3 = rng.uniform(max(i1, i2) + 0.2, i1 + i2 - 0.2)
    q = Rotation.random(random_state=rng).as_matrix()
    ic = q @ np.diag([i1, i2, i3]) @ q.T
    ic = 0.5 * (ic + ic.T)
    k = rng.uniform(1.0e7, 3.0e7, 6)
    if damping == "proportional":
        delta = 4e-3 * k
    elif damping == "general":
        delta = rng.uniform(4e4, 1.6e5, 6)
    else:
        delta = rng.uniform(5e2, 5e3, 6)
    legs: dict = {"stiffness": k.tolist(), "damping": delta.tolist()}
    if stroke:
        legs.update(length_min=0.6, length_max=0.78)
    return {
        "name": f"random-{damping}",
        "geometry": {"base_joints": a, "platform_joints": b},
        "payload": {"mass": float(rng.uniform(20, 80)), "com": rng.normal(0, 0.03, 3).tolist(), "inertia": ic.tolist()},
        "legs": legs,
        "home": {"position": [0.0, 0.0, 0.65], "rpy_deg": [0.0, 0.0, 0.0]},
    }


def random_pose(rng: np.random.Generator) -> np.ndarray:
    return np.array(
        [
            rng.uniform(-0.08, 0.08),
            rng.uniform(-0.08, 0.08),
            rng.uniform(0.58, 0.72),
            rng.uniform(-0.15, 0.15),
            rng.uniform(-0.15, 0.15),
            rng.uniform(-0.3, 0.3),
        ]
    )


def random_frame(rng: np.random.Generator) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = Rotation.random(random_state=rng).as_matrix()
    t[:3, 3] = rng.normal(0, 0.4, 3)
    return t
