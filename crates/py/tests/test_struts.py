"""Real struts and joints (`[legs.mass]`, `[legs.actuator]`, `legs.xi`, `[joints]`) through
the wheel, each against an independent numpy/scipy computation from the platform file's
numbers: the inertia of the legs' bodies (and their kinetic energy by finite differences),
the joints' stiffness and friction (and the legs' angular velocities by finite
differences), the cylinders' `k(L)`, the damping design against Duffin's certificate of
numpy's 12×12 eigenproblem, the published modes of the nano-hexapod, and the summary's
damping design against a numpy maximum over the column."""

from __future__ import annotations

import copy
import json
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
from generators import random_platform_dict, random_pose
from numpy.testing import assert_allclose, assert_array_equal
from scipy.spatial.transform import Rotation

import reference as ref
import stewart_vib as sv

if sys.version_info >= (3, 11):
    import tomllib
else:  # the wheel supports Python 3.10: the same parser, from PyPI (requirements-test.txt)
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[3]
NANO = ROOT / "examples" / "nano-hexapod.toml"
HYDRAULIC = ROOT / "examples" / "hydraulic-struts.toml"


def read_toml(path: Path) -> dict:
    with path.open("rb") as f:
        return tomllib.load(f)


def per_leg(v) -> np.ndarray:
    return np.full(6, float(v)) if np.ndim(v) == 0 else np.asarray(v, float)


# ---- an independent model of the struts and joints, from the file's numbers --------------------


class Struts:
    """The platform file's numbers (a dict as the file has it) and the model built from them
    with numpy alone: base-frame matrices at a pose, twists (ω; v)."""

    def __init__(self, d: dict) -> None:
        self.d = d
        legs = d["legs"]
        self.m = ref.Model(
            a=np.array(d["geometry"]["base_joints"], float),
            b=np.array(d["geometry"]["platform_joints"], float),
            mass=float(d["payload"]["mass"]),
            com=np.array(d["payload"]["com"], float),
            inertia=np.array(d["payload"]["inertia"], float),
            k=per_leg(legs.get("stiffness", np.nan)),
            delta=per_leg(legs.get("damping", np.nan)),
            length_min=legs.get("length_min"),
            length_max=legs.get("length_max"),
        )
        self.xi = legs.get("xi")
        self.actuator = legs.get("actuator")
        mass = legs.get("mass")
        self.bodies = None
        if mass is not None:
            self.bodies = {
                side: {key: per_leg(mass[side][key]) for key in ("mass", "com", "inertia")} for side in ("lower", "upper")
            }
        joints = d.get("joints") or {}
        self.joints = {
            side: {key: per_leg((joints.get(side) or {}).get(key, 0.0)) for key in ("stiffness", "damping")}
            for side in ("base", "platform")
        }

    def legs(self, pose) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Platform joints b (base frame), unit vectors u and lengths L, each leg a row."""
        b = ref.platform_joints_base(self.m, pose)
        d = b - self.m.a
        lengths = np.linalg.norm(d, axis=1)
        return b, d / lengths[:, None], lengths

    def k_legs(self, pose) -> np.ndarray:
        """Each leg's k at the pose: the constant, or the cylinder's oil columns (and k_s)."""
        if self.actuator is None:
            return self.m.k
        _, _, length = self.legs(pose)
        return fluid_stiffness(self.actuator, self.m.length_min, self.m.length_max, length)

    def delta_legs(self, pose) -> np.ndarray:
        return self.xi * self.k_legs(pose) if self.xi is not None else self.m.delta

    def wrenches(self, pose) -> np.ndarray:
        return ref.leg_wrenches(self.m, pose)

    def stiffness_legs(self, pose) -> np.ndarray:
        w = self.wrenches(pose)
        return w @ np.diag(self.k_legs(pose)) @ w.T

    def damping_legs(self, pose) -> np.ndarray:
        w = self.wrenches(pose)
        return w @ np.diag(self.delta_legs(pose)) @ w.T

    def joint_maps(self, pose) -> list[tuple[np.ndarray, np.ndarray]]:
        """Per leg, (G_base, G_platform): twist → the leg's angular velocity about its base
        joint, and the platform's relative to the leg. G_base = [u]× J_b / L with
        J_b = [−[b]×, I₃]; G_platform = [I₃, 0] − G_base."""
        b, u, length = self.legs(pose)
        out = []
        for i in range(6):
            jb = np.hstack([-ref.skew(b[i]), np.eye(3)])
            g_base = ref.skew(u[i]) @ jb / length[i]
            g_platform = np.hstack([np.eye(3), np.zeros((3, 3))]) - g_base
            out.append((g_base, g_platform))
        return out

    def joint_terms(self, pose, key: str) -> np.ndarray:
        """Σ k_θ GᵀG (key "stiffness") or Σ c_θ GᵀG ("damping") over both joints of every leg."""
        total = np.zeros((6, 6))
        for i, (gb, gp) in enumerate(self.joint_maps(pose)):
            total += self.joints["base"][key][i] * gb.T @ gb + self.joints["platform"][key][i] * gp.T @ gp
        return total

    def stiffness(self, pose) -> np.ndarray:
        return self.stiffness_legs(pose) + self.joint_terms(pose, "stiffness")

    def damping_joints(self, pose) -> np.ndarray:
        return self.joint_terms(pose, "damping")

    def damping(self, pose) -> np.ndarray:
        return self.damping_legs(pose) + self.damping_joints(pose)

    def inertia_legs(self, pose) -> np.ndarray:
        """Σ J_bᵀ M_eff J_b, M_eff = m₂uuᵀ + β(I − uuᵀ), β = (m₁r₁² + I₁ + I₂)/L² + m₂(1 − r₂/L)²."""
        total = np.zeros((6, 6))
        if self.bodies is None:
            return total
        lo, up = self.bodies["lower"], self.bodies["upper"]
        b, u, length = self.legs(pose)
        for i in range(6):
            big_l = length[i]
            beta = (lo["mass"][i] * lo["com"][i] ** 2 + lo["inertia"][i] + up["inertia"][i]) / big_l**2
            beta += up["mass"][i] * (1.0 - up["com"][i] / big_l) ** 2
            uu = np.outer(u[i], u[i])
            m_eff = up["mass"][i] * uu + beta * (np.eye(3) - uu)
            jb = np.hstack([-ref.skew(b[i]), np.eye(3)])
            total += jb.T @ m_eff @ jb
        return total

    def inertia(self, pose) -> np.ndarray:
        return ref.inertia_base(self.m, pose) + self.inertia_legs(pose)


def fluid_stiffness(actuator: dict, length_min: float, length_max: float, length: np.ndarray) -> np.ndarray:
    """k(L) = β(A₁²/V₁ + A₂²/V₂), V₁ = V₁⁰ + A₁(L − L_min), V₂ = V₂⁰ + A₂(L_max − L), in series
    with k_s (1/k = 1/k_fluid + 1/k_s) if given."""
    beta = actuator["bulk_modulus"]
    a1, a2 = actuator["areas"]
    v10, v20 = actuator["dead_volumes"]
    v1 = v10 + a1 * (length - length_min)
    v2 = v20 + a2 * (length_max - length)
    k = beta * (a1**2 / v1 + a2**2 / v2)
    ks = actuator.get("series_stiffness")
    return k if ks is None else 1.0 / (1.0 / k + 1.0 / ks)


def moved(pose, s: np.ndarray) -> np.ndarray:
    """The pose after the finite base-frame displacement s = (ω; v): x → Rot(ω) x + v."""
    rot = Rotation.from_rotvec(s[:3]).as_matrix()
    r = rot @ ref.rotation(pose)
    p = rot @ np.asarray(pose[:3], float) + s[3:]
    roll, pitch, yaw = Rotation.from_matrix(r).as_euler("xyz")  # extrinsic x, y, z: R = Rz Ry Rx
    return np.array([*p, roll, pitch, yaw])


def strut_dict(rng: np.random.Generator, damping: str = "general") -> dict:
    """A random platform (generators.random_platform_dict, stroke 0.6–0.78 m) with random leg
    bodies and stiff, rubbing joints large enough to matter next to the legs."""
    d = random_platform_dict(rng, damping, stroke=True)
    six = lambda lo, hi: rng.uniform(lo, hi, 6).tolist()  # noqa: E731
    d["legs"]["mass"] = {
        "lower": {"mass": six(0.5, 5.0), "com": six(0.05, 0.5), "inertia": six(0.005, 0.08)},
        "upper": {"mass": six(0.5, 5.0), "com": six(0.05, 0.5), "inertia": six(0.005, 0.08)},
    }
    d["joints"] = {
        "base": {"stiffness": six(1e5, 3e6), "damping": six(100.0, 5e3)},
        "platform": {"stiffness": six(1e5, 3e6), "damping": six(100.0, 5e3)},
    }
    return d


def hydraulic_dict(xi: float | None = None, series: bool = True) -> dict:
    d = read_toml(HYDRAULIC)
    if xi is not None:
        del d["legs"]["damping"]
        d["legs"]["xi"] = xi
    if not series:
        del d["legs"]["actuator"]["series_stiffness"]
    return d


def reachable_poses(p: sv.Platform, rng: np.random.Generator, n: int) -> list[np.ndarray]:
    out = []
    while len(out) < n:
        pose = random_pose(rng)
        if p.reachable(pose):
            out.append(pose)
    return out


def close(a: np.ndarray, b: np.ndarray, rtol: float) -> None:
    """Entrywise to `rtol` of the matrix's largest entry (blocks of mixed units)."""
    assert np.abs(a - b).max() <= rtol * np.abs(b).max(), np.abs(a - b).max() / np.abs(b).max()


# ---- the platform file: round trips and bad values -------------------------------------------


def strut_xi_dict(rng: np.random.Generator) -> dict:
    d = strut_dict(rng)
    del d["legs"]["damping"]
    d["legs"]["xi"] = 3e-3
    return d


VARIANTS = {
    "actuator+xi": lambda rng: hydraulic_dict(xi=2e-3),
    "actuator+damping": lambda rng: hydraulic_dict(),
    "actuator without series": lambda rng: hydraulic_dict(series=False),
    "mass+joints, stiffness+damping": strut_dict,
    "mass+joints, stiffness+xi": strut_xi_dict,
}


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_a_strut_platform_round_trips_and_shows_its_file(rng, tmp_path, variant):
    d = VARIANTS[variant](rng)
    p = sv.Platform.from_dict(d)
    legs, want = p.legs, d["legs"]
    # the getters are the file's numbers
    if "actuator" in want:
        a = want["actuator"]
        assert legs.stiffness is None and legs.fluid and legs.actuator is not None
        assert legs.actuator.bulk_modulus == a["bulk_modulus"]
        assert legs.actuator.areas == tuple(a["areas"]) and legs.actuator.dead_volumes == tuple(a["dead_volumes"])
        assert legs.actuator.series_stiffness == a.get("series_stiffness")
    else:
        assert_array_equal(legs.stiffness, per_leg(want["stiffness"]))
        assert not legs.fluid and legs.actuator is None
    if "xi" in want:
        assert legs.damping is None and legs.xi == want["xi"] and legs.proportional_xi == want["xi"]
    else:
        assert_array_equal(legs.damping, per_leg(want["damping"]))
        assert legs.xi is None
    assert legs.massive and legs.mass is not None and not legs.is_ideal and not p.is_ideal
    for side in ("lower", "upper"):
        body = getattr(legs.mass, side)
        for key in ("mass", "com", "inertia"):
            assert_array_equal(getattr(body, key), per_leg(want["mass"][side][key]), err_msg=f"{side}.{key}")
    for side in ("base", "platform"):
        joint = getattr(p.joints, side)
        for key in ("stiffness", "damping"):
            assert_array_equal(getattr(joint, key), per_leg(d["joints"][side].get(key, 0.0)), err_msg=f"{side}.{key}")
    assert not p.joints.is_free
    # the normalised file carries all of it back, by dict, JSON, pickle, and a file
    assert sv.Platform.from_dict(p.to_dict()) == p
    assert sv.Platform.from_json(p.to_json()) == p
    assert pickle.loads(pickle.dumps(p)) == p
    path = tmp_path / "p.json"
    path.write_text(p.to_json())
    assert sv.Platform.from_file(path) == p
    back = p.to_dict()["legs"]
    assert ("actuator" in back) == ("actuator" in want) and ("xi" in back) == ("xi" in want)
    assert ("stiffness" in back) != ("actuator" in back) and ("damping" in back) != ("xi" in back)
    # and a platform that differs only in the struts is another platform
    other = copy.deepcopy(d)
    other["legs"]["mass"]["upper"]["inertia"] = 2 * np.asarray(per_leg(other["legs"]["mass"]["upper"]["inertia"]))
    assert sv.Platform.from_dict(other) != p


def test_the_example_files_read_as_their_toml_says():
    p = sv.Platform.from_file(HYDRAULIC)
    assert p == sv.Platform.from_dict(read_toml(HYDRAULIC))
    assert p.legs.stiffness is None and p.legs.proportional_xi is None and p.proportional_xi is None
    assert_array_equal(p.joints.base.damping, np.full(6, 50.0))
    assert_array_equal(p.joints.platform.stiffness, np.zeros(6))
    n = sv.Platform.from_file(NANO)
    assert n.legs.proportional_xi == pytest.approx(100.0 / 2e7, rel=1e-15) and n.proportional_xi == n.legs.proportional_xi
    assert n.joints.is_free and n.legs.massive and not n.is_ideal
    assert sv.Platform.default().is_ideal and sv.Platform.default().joints.is_free
    assert sv.Platform.default().legs.mass is None and sv.Platform.default().legs.actuator is None


def _set(path: str, value):
    def edit(d: dict) -> None:
        keys = path.split(".")
        node = d
        for k in keys[:-1]:
            node = node.setdefault(k, {})
        if value is _DELETE:
            del node[keys[-1]]
        else:
            node[keys[-1]] = value

    return edit


_DELETE = object()


def _both(*edits):
    def edit(d: dict) -> None:
        for e in edits:
            e(d)

    return edit


BAD = [
    ("negative leg mass", _set("legs.mass.lower.mass", -0.1), r"legs\.mass\.lower\.mass\[0\]: must be >= 0 kg \(got -0\.1\)"),
    ("negative inertia, one leg", _set("legs.mass.upper.inertia", [0.1, 0.1, 0.1, -1e-3, 0.1, 0.1]), r"legs\.mass\.upper\.inertia\[3\]: must be >= 0"),
    ("NaN com", _set("legs.mass.lower.com", float("nan")), r"legs\.mass\.lower\.com: must be a finite number \(got NaN\)"),
    ("com beyond the stroke", _set("legs.mass.upper.com", 0.6), r"legs\.mass\.upper\.com\[0\].*legs\.length_min 0\.55"),
    ("five masses", _set("legs.mass.lower.mass", [1.0] * 5), r"legs\.mass\.lower\.mass: must be one number or exactly 6 \(got 5 values\)"),
    ("actuator without a stroke", _set("legs.length_min", _DELETE), r"legs\.actuator: needs both legs\.length_min and legs\.length_max"),
    ("stiffness and actuator", _set("legs.stiffness", 2e7), r"legs\.stiffness: give the stiffness either as legs\.stiffness or from .*not both"),
    ("damping and xi", _set("legs.xi", 1e-3), r"legs\.xi: give the damping either as legs\.damping .* or as legs\.xi .*not both \(got 0\.001 with legs\.damping\)"),
    ("neither stiffness nor actuator", _set("legs.actuator", _DELETE), r"legs\.stiffness: give legs\.stiffness \(N/m\) or \[legs\.actuator\] \(got missing\)"),
    ("neither damping nor xi", _set("legs.damping", _DELETE), r"legs\.damping: give legs\.damping \(N s/m\) or legs\.xi \(s\) \(got missing\)"),
    ("negative xi", _both(_set("legs.damping", _DELETE), _set("legs.xi", -1e-3)), r"legs\.xi: must be >= 0 s \(got -0\.001\)"),
    ("zero bulk modulus", _set("legs.actuator.bulk_modulus", 0.0), r"legs\.actuator\.bulk_modulus: must be > 0 Pa \(got 0\)"),
    ("negative area", _set("legs.actuator.areas", [2e-3, -1e-3]), r"legs\.actuator\.areas\[1\]: must be > 0"),
    ("zero dead volume", _set("legs.actuator.dead_volumes", [0.0, 2e-5]), r"legs\.actuator\.dead_volumes\[0\]: must be > 0"),
    ("negative series stiffness", _set("legs.actuator.series_stiffness", -1.0), r"legs\.actuator\.series_stiffness: must be > 0 N/m"),
    ("one area", _set("legs.actuator.areas", [2e-3]), r"platform dict: .*invalid length 1"),
    ("negative joint friction", _set("joints.base.damping", [50.0, 50.0, -5.0, 50.0, 50.0, 50.0]), r"joints\.base\.damping\[2\]: must be >= 0 N m s/rad \(got -5\)"),
    ("infinite joint stiffness", _set("joints.platform.stiffness", float("inf")), r"joints\.platform\.stiffness: must be a finite number \(got inf\)"),
    ("unknown joint key", _set("joints.base.friction", 1.0), r"platform dict: .*unknown field `friction`"),
]  # fmt: skip


@pytest.mark.parametrize(("edit", "match"), [(e, m) for _, e, m in BAD], ids=[n for n, _, _ in BAD])
def test_bad_strut_values_raise_naming_the_field(edit, match):
    d = hydraulic_dict()
    edit(d)
    with pytest.raises(ValueError, match=match) as e:
        sv.Platform.from_dict(d)
    assert isinstance(e.value, sv.StewartError)


def test_a_bad_strut_file_names_the_field(tmp_path):
    text = HYDRAULIC.read_text().replace("lower = { mass = 8.0,", "lower = { mass = -8.0,")
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ValueError, match=r"legs\.mass\.lower\.mass\[0\]: must be >= 0 kg \(got -8\)"):
        sv.Platform.from_file(path)


# ---- K, D and N against numpy -------------------------------------------------------------------


def test_the_nano_hexapod_has_numpys_matrices_and_its_published_modes():
    d = read_toml(NANO)
    p = sv.Platform.from_file(NANO)
    model = Struts(d)
    home = np.array([*d["home"]["position"], *np.radians(d["home"]["rpy_deg"])])
    k, n = p.stiffness(home, "base"), p.inertia(home, "base")
    close(k, model.stiffness(home), 1e-13)
    close(n, model.inertia(home), 1e-13)
    # the legs' bodies are there: without them N is the payload's alone, and far from it
    assert np.abs(n - ref.inertia_base(model.m, home)).max() > 0.1 * model.inertia_legs(home).max()
    # in the com frame as well: Xᵀ N X
    t = ref.frame_at(model.m, home, "com")
    close(p.inertia(home), ref.in_frame(model.inertia(home), t), 1e-12)
    close(p.stiffness(home), ref.in_frame(model.stiffness(home), t), 1e-12)
    # the frequencies are scipy's of the wheel's own matrices, and of numpy's
    f = p.modes(home).frequencies_hz
    assert_allclose(f, np.sqrt(scipy.linalg.eigh(k, n, eigvals_only=True)) / (2 * np.pi), rtol=1e-10)
    ours = np.sqrt(scipy.linalg.eigh(model.stiffness(home), model.inertia(home), eigvals_only=True)) / (2 * np.pi)
    assert_allclose(f, ours, rtol=1e-10)
    # Dehaeze's published modal table of the nano-hexapod, to 0.1 %
    published = np.array([780.6, 780.6, 903.9, 1061.4, 1061.4, 1269.6])
    assert_allclose(ours, published, rtol=1e-3)
    assert_allclose(f, published, rtol=1e-3)
    # and without the struts' mass the paper's model is far off
    massless = copy.deepcopy(d)
    del massless["legs"]["mass"]
    f0 = sv.Platform.from_dict(massless).modes(home).frequencies_hz
    assert f0[5] > 1.3 * published[5]


def leg_kinetic_energy(model: Struts, pose, s: np.ndarray, h: float = 1e-6) -> float:
    """The kinetic energy of the legs' bodies under the twist s (base frame), from their
    positions and the legs' directions at pose ± h·s (central differences): the lower body at
    a + r₁u, the upper at b − r₂u, both turning with the leg at Ω = u × u̇ (no spin)."""
    plus, minus = moved(pose, h * s), moved(pose, -h * s)
    (bp, up, _), (bm, um, _), (_, u0, _) = model.legs(plus), model.legs(minus), model.legs(pose)
    lo, hi = model.bodies["lower"], model.bodies["upper"]
    a = model.m.a
    v1 = ((a + lo["com"][:, None] * up) - (a + lo["com"][:, None] * um)) / (2 * h)
    v2 = ((bp - hi["com"][:, None] * up) - (bm - hi["com"][:, None] * um)) / (2 * h)
    omega = np.cross(u0, (up - um) / (2 * h))
    return float(
        0.5 * np.sum(lo["mass"] * np.sum(v1**2, axis=1))
        + 0.5 * np.sum(hi["mass"] * np.sum(v2**2, axis=1))
        + 0.5 * np.sum((lo["inertia"] + hi["inertia"]) * np.sum(omega**2, axis=1))
    )


def test_the_legs_bodies_add_their_kinetic_energy_to_n(rng):
    for _ in range(4):
        d = strut_dict(rng)
        p, model = sv.Platform.from_dict(d), Struts(d)
        for pose in reachable_poses(p, rng, 2):
            n = p.inertia(pose, "base")
            close(n, model.inertia(pose), 1e-12)
            n_legs = n - ref.inertia_base(model.m, pose)
            for _ in range(4):
                s = rng.uniform(-1, 1, 6)
                t = leg_kinetic_energy(model, pose, s)
                assert 0.5 * s @ n_legs @ s == pytest.approx(t, rel=1e-6)


@pytest.mark.parametrize("damping", ["proportional", "general"])
def test_joint_stiffness_and_friction_add_g_transpose_g_to_k_and_d(rng, damping):
    for _ in range(4):
        d = strut_dict(rng, damping)
        p, model = sv.Platform.from_dict(d), Struts(d)
        for pose in reachable_poses(p, rng, 3):
            k, dd = p.stiffness(pose, "base"), p.damping(pose, "base")
            close(k, model.stiffness_legs(pose) + model.joint_terms(pose, "stiffness"), 1e-12)
            close(dd, model.damping_legs(pose) + model.joint_terms(pose, "damping"), 1e-12)
            # the joints' terms are resolved: the legs' alone are far off
            assert np.abs(k - model.stiffness_legs(pose)).max() > 1e-6 * np.abs(k).max()
            assert np.abs(dd - model.damping_legs(pose)).max() > 1e-4 * np.abs(dd).max()
            # the analysis splits D into the legs' and the joints' parts, in any frame
            a = p.analyze(pose, "platform")
            t = ref.frame_at(model.m, pose, "platform")
            close(a.damping_legs, ref.in_frame(model.damping_legs(pose), t), 1e-12)
            close(a.damping - a.damping_legs, ref.in_frame(model.damping_joints(pose), t), 1e-9)
            assert_array_equal(a.leg_stiffness, model.k_legs(pose))
            assert_array_equal(a.leg_damping, model.delta_legs(pose))
            assert_array_equal(p.leg_stiffness(pose), model.k_legs(pose))
        # joint friction is not proportional to the joints' stiffness: D ≠ ξK as a whole
        assert p.proportional_xi is None
        assert (p.legs.proportional_xi is not None) == (damping == "proportional")


def test_the_joint_maps_are_the_legs_angular_velocities(rng):
    """G_base s is the leg's angular velocity u × u̇ and G_platform s the platform's relative to
    the leg, ω − Ω: both by finite differences of the legs' directions along the twist."""
    d = strut_dict(rng)
    p, model = sv.Platform.from_dict(d), Struts(d)
    h = 1e-6
    for pose in reachable_poses(p, rng, 3):
        s = rng.uniform(-1, 1, 6)
        (_, up, _), (_, um, _), (_, u0, _) = model.legs(moved(pose, h * s)), model.legs(moved(pose, -h * s)), model.legs(pose)
        omega_leg = np.cross(u0, (up - um) / (2 * h))
        for i, (gb, gp) in enumerate(model.joint_maps(pose)):
            assert_allclose(gb @ s, omega_leg[i], rtol=1e-6, atol=1e-8)
            assert_allclose(gp @ s, s[:3] - omega_leg[i], rtol=1e-6, atol=1e-8)


def test_proportional_joints_keep_the_platform_proportional(rng):
    """Joints with c_θ = ξ·k_θ and legs with δ = ξ·k: D = ξK as a whole, the closed forms apply
    (margin, min_eig), and the margin is numpy's ξ²μ_min² − 4."""
    d = strut_dict(rng, "proportional")
    xi = d["legs"]["damping"][0] / d["legs"]["stiffness"][0]
    for side in ("base", "platform"):
        d["joints"][side]["damping"] = (xi * np.array(d["joints"][side]["stiffness"])).tolist()
    p, model = sv.Platform.from_dict(d), Struts(d)
    assert p.proportional_xi == pytest.approx(xi, rel=1e-12) and p.legs.proportional_xi == p.proportional_xi
    for pose in reachable_poses(p, rng, 3):
        close(p.damping(pose, "base"), xi * model.stiffness(pose), 1e-12)
        mu2 = scipy.linalg.eigh(model.stiffness(pose), model.inertia(pose), eigvals_only=True)
        o = p.overdamping(pose)
        assert o.margin == pytest.approx(xi**2 * mu2[0] - 4.0, rel=1e-9, abs=1e-9)
        assert o.xi_req_s == pytest.approx(2 / np.sqrt(mu2[0]), rel=1e-10)


# ---- k(L) -------------------------------------------------------------------------------------


@pytest.mark.parametrize(("xi", "series"), [(None, True), (None, False), (4e-3, True)])
def test_the_k_columns_are_the_cylinders_oil_columns(rng, xi, series):
    d = hydraulic_dict(xi=xi, series=series)
    p, model = sv.Platform.from_dict(d), Struts(d)
    lo, hi, act = d["legs"]["length_min"], d["legs"]["length_max"], d["legs"]["actuator"]
    kcols = [f"k{i}_n_per_m" for i in range(1, 7)]
    lcols = [f"l{i}_m" for i in range(1, 7)]
    r = p.sweep("x=-0.2:0.2:5,z=0.5:0.8:4,yaw=-10:10:3", columns="default,legs")
    reach = np.asarray(r["reachable"])
    assert 0 < reach.sum() < len(reach), "the grid must leave the stroke somewhere"
    lengths = np.column_stack([r[c] for c in lcols])
    want = fluid_stiffness(act, lo, hi, lengths)
    for i, c in enumerate(kcols):
        assert_array_equal(np.ma.getmaskarray(r[c]), ~reach, err_msg=f"{c}: null where unreachable")
        assert_allclose(np.ma.getdata(r[c])[reach], want[reach, i], rtol=1e-13, err_msg=c)
    # the leg lengths are numpy's too
    poses = np.column_stack([r["x_m"], r["y_m"], r["z_m"], *(np.radians(r[c]) for c in ("roll_deg", "pitch_deg", "yaw_deg"))])
    assert_allclose(lengths, [ref.leg_lengths(model.m, q) for q in poses], rtol=1e-14)
    # k varies with the length: lowest near mid-stroke, towards the ends far higher
    kk = want[reach]
    assert kk.max() > 1.5 * kk.min()
    # evaluate at random poses, the per-pose methods, and K = Σ k(L) wwᵀ (+ joints' terms)
    poses = np.array(reachable_poses(p, rng, 12) + [np.array([0.0, 0.0, 0.95, 0.0, 0.0, 0.0])])
    e = p.evaluate(poses, columns=kcols + ["reachable"])
    for j, pose in enumerate(poses[:-1]):
        k = fluid_stiffness(act, lo, hi, ref.leg_lengths(model.m, pose))
        assert_allclose([e[c][j] for c in kcols], k, rtol=1e-13)
        assert_allclose(p.leg_stiffness(pose), k, rtol=1e-13)
        delta = xi * k if xi is not None else np.full(6, d["legs"]["damping"])
        assert_allclose(p.leg_damping(pose), delta, rtol=1e-13)
        close(p.stiffness(pose, "base"), model.stiffness(pose), 1e-13)
        close(p.damping(pose, "base"), model.damping(pose), 1e-12)
        close(p.inertia(pose, "base"), model.inertia(pose), 1e-13)
    assert all(np.ma.getmaskarray(e[c])[-1] for c in kcols) and not e["reachable"][-1]
    # outside the stroke k(L) is not defined: the per-pose methods refuse even with check_stroke=False
    with pytest.raises(sv.StewartError, match=r"pose: is unreachable"):
        p.leg_stiffness(poses[-1])
    with pytest.raises(sv.StewartError, match=r"legs\.actuator: .*k\(L\) of a cylinder is defined inside its stroke"):
        p.leg_stiffness(poses[-1], check_stroke=False)


# ---- the damping design ------------------------------------------------------------------------


def first_order_eigenvalues(k: np.ndarray, d: np.ndarray, n: np.ndarray) -> np.ndarray:
    a = np.block([[np.zeros((6, 6)), np.eye(6)], [-np.linalg.solve(n, k), -np.linalg.solve(n, d)]])
    return scipy.linalg.eigvals(a)


def duffin_certified(k: np.ndarray, d: np.ndarray, n: np.ndarray) -> bool:
    """All 12 eigenvalues real, and −(σ²N + σD + K) positive definite (Cholesky) at σ midway
    between the 6th and 7th."""
    lam = first_order_eigenvalues(k, d, n)
    if np.any(np.abs(lam.imag) > 1e-12 * np.abs(lam)):
        return False
    r = np.sort(lam.real)
    sigma = 0.5 * (r[5] + r[6])
    try:
        np.linalg.cholesky(-(sigma**2 * n + sigma * d + k))
    except np.linalg.LinAlgError:
        return False
    return True


def design_cases(rng: np.random.Generator) -> list[tuple[dict, np.ndarray]]:
    """Non-proportional poses: the hydraulic example (joint friction, constant δ with k(L)),
    random struts with rubbing joints, and a random general platform."""
    cases = []
    for d in [hydraulic_dict(), strut_dict(rng), strut_dict(rng, "proportional"), random_platform_dict(rng, "general", True)]:
        p = sv.Platform.from_dict(d)
        cases += [(d, pose) for pose in reachable_poses(p, rng, 3)]
    return cases


def test_damping_scale_req_is_the_threshold_of_duffins_certificate(rng):
    for d, pose in design_cases(rng):
        p, model = sv.Platform.from_dict(d), Struts(d)
        assert p.proportional_xi is None
        o = p.overdamping(pose)
        s = o.damping_scale_req
        assert s is not None and s > 0
        assert p.analyze(pose).damping_scale_req == s
        k, n = model.stiffness(pose), model.inertia(pose)
        d_legs, d_joints = model.damping_legs(pose), model.damping_joints(pose)
        above = duffin_certified(k, s * (1 + 1e-6) * d_legs + d_joints, n)
        below = duffin_certified(k, s * (1 - 1e-6) * d_legs + d_joints, n)
        assert above and not below, (d["name"], pose, s)
        # and the verdict at s = 1 is the platform's own
        assert o.overdamped == (s < 1.0) == duffin_certified(k, d_legs + d_joints, n)


def test_the_design_column_is_the_per_pose_value(rng):
    d = hydraulic_dict()
    p = sv.Platform.from_dict(d)
    poses = np.array(reachable_poses(p, rng, 6) + [np.array([0.0, 0.0, 0.95, 0.0, 0.0, 0.0])])
    e = p.evaluate(poses, columns="default,design")
    col = e["damping_scale_req"]
    assert np.ma.getmaskarray(col).tolist() == [False] * 6 + [True]
    for j, pose in enumerate(poses[:-1]):
        assert col[j] == pytest.approx(p.overdamping(pose).damping_scale_req, rel=1e-12)


def test_damping_scale_req_at_proportional_damping_is_xi_req_over_xi(rng):
    """Proportional platforms, ideal (the sweep's fast kernel serves the column, in closed form)
    or with k(L) and ξ: the factor is 2/(ξ μ_min), μ_min from scipy's eigh(K, N) of numpy's
    matrices."""
    ideal = random_platform_dict(rng, "proportional", stroke=True)
    fluid = hydraulic_dict(xi=2e-3)
    del fluid["joints"]  # their friction is not proportional to their (zero) stiffness
    for d in [ideal, fluid]:
        p, model = sv.Platform.from_dict(d), Struts(d)
        xi = p.proportional_xi
        assert xi is not None
        poses = np.array(reachable_poses(p, rng, 6))
        e = p.evaluate(poses, columns="default,design")
        for j, pose in enumerate(poses):
            mu_min = np.sqrt(scipy.linalg.eigh(model.stiffness(pose), model.inertia(pose), eigvals_only=True)[0])
            want = 2.0 / (xi * mu_min)
            o = p.overdamping(pose)
            assert o.damping_scale_req == pytest.approx(want, rel=1e-8)
            assert o.damping_scale_req == pytest.approx(o.xi_req_s / xi, rel=1e-8)
            assert e["damping_scale_req"][j] == pytest.approx(want, rel=1e-8)


# ---- the summary's damping design ----------------------------------------------------------------


def rust_e(x: float, digits: int) -> str:
    """`format!("{x:.digits$e}")`: Rust's exponent has no sign for positive powers and no
    leading zero (3.9e-3)."""
    mantissa, exponent = f"{x:.{digits}e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def numpy_design(r: sv.Result) -> tuple[int, float, list[float]]:
    """The largest damping_scale_req over the reachable rows (ties: the lowest pose id)."""
    reach = np.asarray(r["reachable"])
    col = np.ma.filled(r["damping_scale_req"], -np.inf)
    i = int(np.argmax(np.where(reach, col, -np.inf)))
    coords = [float(r[c][i]) for c in ("x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg")]
    return int(r["pose_id"][i]), float(col[i]), coords


@pytest.mark.parametrize("xi", [None, 3e-3])
def test_the_summary_designs_the_legs_damping_from_the_column(xi):
    d = hydraulic_dict(xi=xi)
    p = sv.Platform.from_dict(d)
    grid = "x=-0.15:0.15:5,y=-0.1:0.1:3,z=0.5:0.75:3,yaw=-10:10:3"
    r = p.sweep(grid, columns="default,design")
    reach = np.asarray(r["reachable"])
    assert 0 < reach.sum() < len(reach)
    s = r.summary()
    pose_id, value, coords = numpy_design(r)
    assert s.damping_scale_req == value
    j = s.to_dict()
    assert (j["max_damping_scale_req"]["pose_id"], j["max_damping_scale_req"]["value"]) == (pose_id, value)
    assert j["max_damping_scale_req"]["coordinates"] == coords
    if xi is None:
        assert_array_equal(s.designed_leg_damping_n_s_per_m, value * np.full(6, d["legs"]["damping"]))
        assert j["designed_leg_damping_n_s_per_m"] == (value * np.full(6, d["legs"]["damping"])).tolist()
        assert s.designed_leg_xi_s is None and j["designed_leg_xi_s"] is None
        assert "i.e. leg damping delta = [" in str(s).splitlines()[-1]
    else:
        assert s.designed_leg_xi_s == value * xi and j["designed_leg_xi_s"] == value * xi
        assert s.designed_leg_damping_n_s_per_m is None and j["designed_leg_damping_n_s_per_m"] is None
        assert f"i.e. legs.xi = {rust_e(value * xi, 6)} s" in str(s)
    assert f"damping design: {value:.6f} x the legs' damping over-damps every reachable pose (worst at pose {pose_id}:" in str(s)
    # k is not constant: no δ = ξ·k advice
    assert s.leg_damping_n_s_per_m is None and j["leg_damping_n_s_per_m"] is None
    # shards merge, pickles keep it, and without the column there is no design
    parts = [p.sweep(grid, columns="default,design", shard=(k, 4)).summary() for k in range(1, 5)]
    merged = parts[0]
    for part in parts[1:]:
        merged = merged.merge(part)
    assert merged == s and merged.to_dict() == j
    assert pickle.loads(pickle.dumps(s)) == s and pickle.loads(pickle.dumps(s)).damping_scale_req == value
    plain = p.sweep(grid).summary()
    assert plain.damping_scale_req is None and "damping design" not in str(plain)
    assert plain.to_dict()["max_damping_scale_req"] is None


def test_a_tie_in_the_design_names_the_lowest_pose_id(rng):
    p = sv.Platform.from_dict(hydraulic_dict())
    poses = reachable_poses(p, rng, 4)
    values = [p.overdamping(q).damping_scale_req for q in poses]
    worst = poses[int(np.argmax(values))]
    rows = np.array([poses[0], worst, poses[1], worst, poses[2]])
    s = p.evaluate(rows, columns="default,design").summary()
    assert s.to_dict()["max_damping_scale_req"]["pose_id"] == 1
    assert s.damping_scale_req == max(values)


def test_the_summary_of_a_proportional_map_designs_xi_req_over_xi():
    """The default platform (the fast kernel): the design is the largest ξ_req over ξ, and
    the designed δ that many times the legs' 8e4 N s/m."""
    p = sv.Platform.default()
    s = p.sweep("x=-0.1:0.1:5,yaw=-10:10:3", columns="default,design").summary()
    assert s.damping_scale_req == pytest.approx(s.xi_req_s / p.proportional_xi, rel=1e-12)
    assert_array_equal(s.designed_leg_damping_n_s_per_m, s.damping_scale_req * np.full(6, 8e4))
    assert_allclose(s.designed_leg_damping_n_s_per_m, s.leg_damping_n_s_per_m, rtol=1e-12)


def test_the_cli_prints_the_design_of_a_strut_map(tmp_path):
    from test_columns import sweep_binary

    grid = "x=-0.15:0.15:5,z=0.5:0.75:3,yaw=-10:10:3"
    out = tmp_path / "map.parquet"
    run = subprocess.run(
        [str(sweep_binary()), "--platform", str(HYDRAULIC), "--grid", grid, "--columns", "design", "--out", str(out)],
        check=True,
        capture_output=True,
        text=True,
    )
    lines = run.stderr.splitlines()
    timing = next(i for i, line in enumerate(lines) if line.endswith("poses/s"))
    summary = sv.Platform.from_file(HYDRAULIC).sweep(grid, columns="default,design").summary()
    assert str(summary).splitlines() == lines[:timing]
    assert any(line.startswith("damping design: ") for line in lines[:timing])
    assert sv.read_map(out).summary() == summary
    run = subprocess.run([str(sweep_binary()), "summary", str(out), "--json"], check=True, capture_output=True, text=True)
    cli = json.loads(run.stdout)
    assert {key: cli[key] for key in summary.to_dict()} == summary.to_dict()
    run = subprocess.run([str(sweep_binary()), "summary", str(out)], check=True, capture_output=True, text=True)
    assert run.stdout == str(summary)
