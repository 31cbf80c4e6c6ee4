"""`Platform.certify`: the workspace certificate against the independent numpy/scipy model
(`scipy.linalg.eigh(K, N)` at sampled poses and at the named worst pose), and its errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

import reference as ref
import stewart_vib as sv

BOX = "x=-0.05:0.05,y=-0.05:0.05,z=0.58:0.62,roll=-5:5,pitch=-5:5,yaw=-5:5"
KEYS = ["x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg"]


def mu_min(m: ref.Model, c_deg) -> tuple[float, bool]:
    pose = [c_deg[0], c_deg[1], c_deg[2], *(math.radians(a) for a in c_deg[3:])]
    k, n = ref.stiffness_base(m, pose), ref.inertia_base(m, pose)
    mu2 = scipy.linalg.eigh(k, n, eigvals_only=True)[0]
    return math.sqrt(max(mu2, 0.0)), ref.reachable(m, pose)


def test_certificate_against_the_reference_model():
    p = sv.Platform.default()
    c = p.certify(BOX, tol=1e-3)
    for key in ["mu_lower_rad_s", "mu_upper_rad_s", "xi_req_lower_s", "xi_req_upper_s", "worst_pose", "verdict", "cells", "evaluations"]:
        assert key in c, key
    lo, hi = c["mu_lower_rad_s"], c["mu_upper_rad_s"]
    assert 0 < lo <= hi and (hi - lo) / hi <= 1e-3
    assert c["xi_req_lower_s"] == 2 / hi and c["xi_req_upper_s"] == 2 / lo
    assert c["verdict"] in {"overdamped", "not_overdamped", "undecided"}
    assert isinstance(c["cells"], int) and isinstance(c["evaluations"], int) and c["evaluations"] >= 1
    m = ref.Model.from_dict(p.to_dict())
    worst = [c["worst_pose"][k] for k in KEYS]
    mu, ok = mu_min(m, worst)
    assert ok and mu == pytest.approx(hi, rel=1e-9)
    rng = np.random.default_rng(7)
    lo_box = np.array([-0.05, -0.05, 0.58, -5.0, -5.0, -5.0])
    hi_box = np.array([0.05, 0.05, 0.62, 5.0, 5.0, 5.0])
    for _ in range(500):
        q = lo_box + rng.random(6) * (hi_box - lo_box)
        mu, ok = mu_min(m, q)
        if ok:
            assert mu >= lo, (q, mu, lo)
    xi = p.legs.proportional_xi
    assert (c["verdict"] == "overdamped") == (xi * lo > 2)


def test_certify_errors():
    p = sv.Platform.default()
    for box, word in [("q=0:1", "unknown axis"), ("x=1:0", "LO must not exceed HI"), ("", "empty"), ("z=1.2:1.3", "no reachable pose")]:
        with pytest.raises(sv.StewartError, match=word):
            p.certify(box)
    for tol in [0.0, -1.0, float("nan"), 1.0]:
        with pytest.raises(sv.StewartError, match="tol"):
            p.certify(BOX, tol=tol)
    with pytest.raises(sv.StewartError, match="max_evals"):
        p.certify(BOX, max_evals=0)
    d = p.to_dict()
    d["legs"]["damping"] = [8e4, 8e4, 9e4, 8e4, 8e4, 8e4]
    with pytest.raises(sv.StewartError, match="proportional damping only"):
        sv.Platform.from_dict(d).certify(BOX)
