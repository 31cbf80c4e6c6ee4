#!/usr/bin/env python3
"""numpy baseline for `stewart-sweep`: the default columns (README, *Columns*) of the
embedded default platform (README, *The platform file*; `stewart-sweep init` writes it)
over a pose grid, vectorised over poses and chunked.

It is meant to be the fastest *honest* numpy version of what the CLI computes, so the
CLI's speed can be measured against it:

- every pose of a chunk is handled at once with array operations; the eigenvalues come
  from ``np.linalg.eigvalsh`` on stacked ``(n, 6, 6)`` matrices (two calls: ``A`` for the
  frequencies, ``ξ²K − 4N`` for ``min_eig``);
- the same algebra as the CLI's kernel (wrenches in the ``com`` frame, where the inertia is
  diagonal, so ``A = D^{-1/2} K D^{-1/2}`` needs no Cholesky), nothing extra computed;
- the analysis runs only on the reachable poses of a chunk (the CLI does the same; when a
  whole chunk is reachable no compress step is paid); unreachable rows get NaN and the
  reachable mask;
- numpy uses whatever threads its BLAS/LAPACK wants. In practice the stacked 6×6 work
  (``matmul``, ``eigvalsh``) is a loop of tiny LAPACK calls in one thread: numpy does not
  parallelise over the stack.

Usage::

    python benches/numpy_baseline.py --grid "x=-0.1:0.1:101,y=-0.1:0.1:101"
    python benches/numpy_baseline.py --grid ... --out map.parquet      # or .csv (pyarrow)
    python benches/numpy_baseline.py --grid ... --check cli_map.parquet

The last line printed is machine-readable:
``numpy: N poses in T s = R poses/s`` (and, with ``--check``, a verdict line before it).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from fractions import Fraction

import numpy as np

# --- the embedded default platform (what `stewart-sweep init` writes) ---------------------

BASE_RADIUS = 0.5
PLATFORM_RADIUS = 0.3
BASE_GAP_DEG = 20.0
PLATFORM_GAP_DEG = 20.0
MASS = 50.0
COM_P = np.array([0.0, 0.0, 0.05])
INERTIA_DIAG = np.array([2.0, 2.0, 3.5])  # principal already: the com frame's axes are R
STIFFNESS = np.full(6, 2.0e7)  # N/m
DAMPING = np.full(6, 8.0e4)  # N s/m
XI = float(DAMPING[0] / STIFFNESS[0])  # proportional damping, ξ = δ/k = 0.004 s
LENGTH_MIN, LENGTH_MAX = 0.55, 0.85
HOME = (0.0, 0.0, 0.6, 0.0, 0.0, 0.0)  # x, y, z (m), roll, pitch, yaw (deg)
SINGULAR_CONDITION = 1e6  # singular iff μ_max/μ_min > this

AXES = ("x", "y", "z", "roll", "pitch", "yaw")
COLUMNS = (
    "pose_id", "x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg", "reachable",
    "singular", "f_min_hz", "f_max_hz", "zeta_min", "decay_min_per_s", "min_eig", "margin",
    "overdamped", "xi_req_s",
)
FLOAT_ANALYSIS = ("f_min_hz", "f_max_hz", "zeta_min", "decay_min_per_s", "min_eig", "margin", "xi_req_s")
BOOL_ANALYSIS = ("singular", "overdamped")


def joints() -> tuple[np.ndarray, np.ndarray]:
    """Base joints (base frame) and platform joints (platform frame), (6, 3), z = 0.

    Leg 2k: base 120k° − g_b/2 → platform 120k° − (60° − g_p/2);
    leg 2k+1: base 120k° + g_b/2 → platform 120k° + (60° − g_p/2)."""
    hb, hp = BASE_GAP_DEG / 2.0, 60.0 - PLATFORM_GAP_DEG / 2.0
    a_deg, b_deg = [], []
    for k in range(3):
        c = 120.0 * k
        a_deg += [c - hb, c + hb]
        b_deg += [c - hp, c + hp]

    def ring(r: float, deg: list[float]) -> np.ndarray:
        t = np.radians(deg)
        return np.stack([r * np.cos(t), r * np.sin(t), np.zeros(6)], axis=1)

    return ring(BASE_RADIUS, a_deg), ring(PLATFORM_RADIUS, b_deg)


# --- the grid (same syntax and order as the CLI) -----------------------------------------


def parse_grid(spec: str) -> list[np.ndarray]:
    """Per-axis value tables in x, y, z (m), roll, pitch, yaw (deg) order."""
    axes: dict[str, np.ndarray] = {}
    for part in filter(None, (p.strip() for p in spec.strip().split(","))):
        name, sep, val = part.partition("=")
        name = name.strip()
        if not sep or name not in AXES:
            raise SystemExit(f"--grid: bad axis {part!r}; write NAME=VALUE or NAME=START:STOP:COUNT "
                             f"with NAME one of {', '.join(AXES)}")
        if name in axes:
            raise SystemExit(f"--grid: axis {name!r} is given twice")
        fields = val.split(":")
        if len(fields) == 1:
            axes[name] = np.array([float(fields[0])])
        elif len(fields) == 3:
            start, stop, count = float(fields[0]), float(fields[1]), int(fields[2])
            if count < 1 or (count == 1 and start != stop):
                raise SystemExit(f"--grid: axis {name!r}: bad count in {val!r}")
            if count == 1:
                axes[name] = np.array([start])
            else:
                # by index, as the CLI: the double nearest to the decimal grid (the ends as
                # they print), start + (stop − start)·i/(count − 1) exact, rounded once
                a, b, g = Fraction(repr(start)), Fraction(repr(stop)), count - 1
                axes[name] = np.array([float((a * (g - i) + b * i) / g) for i in range(count)])
        else:
            raise SystemExit(f"--grid: axis {name!r}: {val!r} must be VALUE or START:STOP:COUNT")
    return [axes.get(n, np.array([HOME[j]])) for j, n in enumerate(AXES)]


def chunk_coordinates(tables: list[np.ndarray], start: int, stop: int) -> tuple[np.ndarray, np.ndarray]:
    """Pose ids [start, stop) and their (n, 6) coordinates, C order with yaw fastest."""
    ids = np.arange(start, stop, dtype=np.int64)
    coords = np.empty((stop - start, 6))
    rem = ids
    for j in range(5, -1, -1):
        t = tables[j]
        if len(t) == 1:
            coords[:, j] = t[0]
        else:
            rem, idx = np.divmod(rem, len(t))
            coords[:, j] = t[idx]
    return ids, coords


# --- the analysis -------------------------------------------------------------------------


class Kernel:
    """Constants of the default platform in the com frame."""

    def __init__(self) -> None:
        self.base, plat = joints()
        self.b_com = plat - COM_P  # platform joints relative to the centre of mass (principal axes)
        self.d = np.concatenate([INERTIA_DIAG, np.full(3, MASS)])  # N in the com frame
        s = 1.0 / np.sqrt(self.d)
        self.scale = np.outer(s, s)  # D^{-1/2} (·) D^{-1/2}, elementwise
        self.sqrt_k = np.sqrt(STIFFNESS)
        self.four_n = 4.0 * np.diag(self.d)
        self.damping: np.ndarray | None = None  # non-proportional δᵢ (--damping)

    def analyse_general(self, w: np.ndarray, k: np.ndarray) -> dict[str, np.ndarray]:
        """The general (non-proportional) default columns: the 12 eigenvalues of the
        first-order matrices [[0, I], [−N⁻¹K, −N⁻¹D]] by one batched ``np.linalg.eigvals``,
        Duffin's certificate by a batched ``eigvalsh`` of −Q(σ); min_eig and margin null."""
        n = len(k)
        wd = w * np.sqrt(self.damping)[None, :, None]
        d = np.swapaxes(wd, 1, 2) @ wd  # D' = Σ δ w wᵀ
        inv_n = (1.0 / self.d)[None, :, None]
        a = np.zeros((n, 12, 12))
        a[:, :6, 6:] = np.eye(6)
        a[:, 6:, :6] = -k * inv_n
        a[:, 6:, 6:] = -d * inv_n
        ev = np.linalg.eigvals(a)
        mu2 = np.linalg.eigvalsh(k * self.scale)
        mu2_min = np.maximum(mu2[:, 0], 0.0)
        mu2_max = np.maximum(mu2[:, 5], 0.0)
        mu_min, mu_max = np.sqrt(mu2_min), np.sqrt(mu2_max)
        singular = mu2_min * (SINGULAR_CONDITION * SINGULAR_CONDITION) <= mu2_max
        # the CLI's cleaning: |Im λ| ≤ 1e-7|λ| or ≤ 1e-14 max|λ| is real
        norm = np.abs(ev)
        scale = norm.max(axis=1, keepdims=True)
        real = (np.abs(ev.imag) <= 1e-7 * norm) | (np.abs(ev.imag) <= 1e-14 * scale)
        re = ev.real
        decay = np.maximum(-re.max(axis=1), 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            zeta_osc = np.where(~real & (ev.imag > 0), -re / norm, np.inf).min(axis=1)
        zeta = zeta_osc.copy()
        # real roots, paired as the CLI pairs them (the slowest slow root with the fastest
        # fast one): each row's −Re of its real roots sorted ascending (the others NaN, last)
        roots = np.sort(np.where(real, -re, np.nan), axis=1)
        half = real.sum(axis=1) // 2
        rows = np.arange(n)
        for j in range(6):
            has = j < half
            x = np.maximum(roots[rows, np.maximum(half - 1 - j, 0)], 0.0)
            y = np.maximum(roots[rows, np.minimum(half + j, 11)], 0.0)
            wn = np.sqrt(x * y)
            with np.errstate(divide="ignore", invalid="ignore"):
                z = np.where(wn > 1e-12 * scale[:, 0], (x + y) / (2.0 * wn), 0.0)
            zeta = np.where(has, np.minimum(zeta, z), zeta)
        # Duffin: all real, a gap between the 6th and 7th, −Q(σ) ≻ 0 at its midpoint
        over = real.all(axis=1)
        if over.any():
            srt = np.sort(re[over], axis=1)
            sigma = 0.5 * (srt[:, 5] + srt[:, 6])
            nd = np.diag(self.d)[None, :, :]
            q = nd * (sigma * sigma)[:, None, None] + d[over] * sigma[:, None, None] + k[over]
            ok = (srt[:, 5] < srt[:, 6]) & (np.linalg.eigvalsh(-q)[:, 0] > 0.0)
            over[np.nonzero(over)[0]] = ok
        with np.errstate(divide="ignore", invalid="ignore"):
            xi_req = np.where(~singular & (mu_min > 0.0), 2.0 / mu_min, np.nan)
        return {
            "singular": singular,
            "f_min_hz": mu_min / (2.0 * math.pi),
            "f_max_hz": mu_max / (2.0 * math.pi),
            "zeta_min": zeta,
            "decay_min_per_s": decay,
            "min_eig": np.full(n, np.nan),
            "margin": np.full(n, np.nan),
            "overdamped": over,
            "xi_req_s": xi_req,
        }

    def leg_vectors(self, coords: np.ndarray) -> np.ndarray:
        """b' − a' for each pose and leg in the com frame, (n, 6, 3): a' = Rᵀ(a − c)."""
        n = len(coords)
        r, p, y = (np.radians(coords[:, 3]), np.radians(coords[:, 4]), np.radians(coords[:, 5]))
        sr, cr, sp, cp, sy, cy = np.sin(r), np.cos(r), np.sin(p), np.cos(p), np.sin(y), np.cos(y)
        rot = np.empty((n, 3, 3))  # R = Rz(yaw)·Ry(pitch)·Rx(roll)
        rot[:, 0, 0] = cy * cp
        rot[:, 0, 1] = cy * sp * sr - sy * cr
        rot[:, 0, 2] = cy * sp * cr + sy * sr
        rot[:, 1, 0] = sy * cp
        rot[:, 1, 1] = sy * sp * sr + cy * cr
        rot[:, 1, 2] = sy * sp * cr - cy * sr
        rot[:, 2, 0] = -sp
        rot[:, 2, 1] = cp * sr
        rot[:, 2, 2] = cp * cr
        c = coords[:, :3] + rot @ COM_P  # centre of mass, base frame
        # a'_i = Rᵀ(a_i − c): rows a_i − c times R (row-vector form of Rᵀ v)
        a_com = (self.base[None, :, :] - c[:, None, :]) @ rot
        return self.b_com[None, :, :] - a_com

    def analyse(self, dv: np.ndarray) -> dict[str, np.ndarray]:
        """Default analysis columns for reachable poses given b' − a' (n, 6, 3)."""
        u = dv / np.linalg.norm(dv, axis=2, keepdims=True)
        w = np.concatenate([np.cross(self.b_com[None, :, :], u), u], axis=2)  # (n, leg, 6)
        wk = w * self.sqrt_k[None, :, None]
        k = np.swapaxes(wk, 1, 2) @ wk  # K' = Σ k w wᵀ, com frame
        if self.damping is not None:
            return self.analyse_general(w, k)
        mu2 = np.linalg.eigvalsh(k * self.scale)  # eigenvalues of D^{-1/2} K' D^{-1/2}, ascending
        mu2_min = np.maximum(mu2[:, 0], 0.0)
        mu2_max = np.maximum(mu2[:, 5], 0.0)
        min_eig = np.linalg.eigvalsh(XI * XI * k - self.four_n)[:, 0]
        mu_min, mu_max = np.sqrt(mu2_min), np.sqrt(mu2_max)
        singular = mu2_min * (SINGULAR_CONDITION * SINGULAR_CONDITION) <= mu2_max
        margin = XI * XI * mu2_min - 4.0
        with np.errstate(divide="ignore", invalid="ignore"):
            xi_req = np.where(~singular & (mu_min > 0.0), 2.0 / mu_min, np.nan)
        return {
            "singular": singular,
            "f_min_hz": mu_min / (2.0 * math.pi),
            "f_max_hz": mu_max / (2.0 * math.pi),
            "zeta_min": XI * mu_min / 2.0,
            "decay_min_per_s": np.maximum(np.minimum(decay(mu_min), decay(mu_max)), 0.0),
            "min_eig": min_eig,
            "margin": margin,
            "overdamped": margin > 0.0,
            "xi_req_s": xi_req,
        }


def decay(mu: np.ndarray) -> np.ndarray:
    """−max Re λ of a mode, λ = −μ²ξ/2 ± (μ/2)√(μ²ξ² − 4)."""
    disc = mu * mu * XI * XI - 4.0
    under = mu * mu * XI / 2.0
    with np.errstate(divide="ignore", invalid="ignore"):
        over = mu * mu / (under + mu / 2.0 * np.sqrt(np.maximum(disc, 0.0)))
    return np.where(disc < 0.0, under, np.nan_to_num(over))


def evaluate_chunk(kern: Kernel, tables: list[np.ndarray], start: int, stop: int) -> dict[str, np.ndarray]:
    """Every default column for pose ids [start, stop). Unreachable: NaN/False + mask."""
    ids, coords = chunk_coordinates(tables, start, stop)
    dv = kern.leg_vectors(coords)
    lengths = np.linalg.norm(dv, axis=2)  # |b' − a'| = |b − a|
    reachable = np.all((lengths >= LENGTH_MIN) & (lengths <= LENGTH_MAX), axis=1)
    out: dict[str, np.ndarray] = {"pose_id": ids}
    for j, name in enumerate(COLUMNS[1:7]):
        out[name] = coords[:, j]
    out["reachable"] = reachable
    if reachable.all():
        out.update(kern.analyse(dv))
        return out
    part = kern.analyse(dv[reachable]) if reachable.any() else None
    n = stop - start
    for name in FLOAT_ANALYSIS + BOOL_ANALYSIS:
        full = np.full(n, np.nan) if name in FLOAT_ANALYSIS else np.zeros(n, dtype=bool)
        if part is not None:
            full[reachable] = part[name]
        out[name] = full
    return out


# --- output and check (pyarrow) -----------------------------------------------------------


def to_arrow(cols: dict[str, np.ndarray]):
    import pyarrow as pa

    unreachable = ~cols["reachable"]
    arrays = []
    for name in COLUMNS:
        v = cols[name]
        if name == "pose_id":
            arrays.append(pa.array(v.astype(np.uint64)))
        elif name in BOOL_ANALYSIS:
            arrays.append(pa.array(v, mask=unreachable))
        elif name in FLOAT_ANALYSIS:
            arrays.append(pa.array(v, mask=np.isnan(v)))  # unreachable, or xi_req at a singular pose
        else:
            arrays.append(pa.array(v))
    return pa.RecordBatch.from_arrays(arrays, names=list(COLUMNS))


class Writer:
    def __init__(self, path: str) -> None:
        import pyarrow as pa

        self.path, self.kind, self.w = path, None, None
        if path.endswith(".parquet"):
            self.kind = "parquet"
        elif path.endswith(".csv"):
            self.kind = "csv"
        else:
            raise SystemExit(f"--out {path!r}: give a .parquet or .csv path")
        self.pa = pa

    def write(self, batch) -> None:
        if self.w is None:
            if self.kind == "parquet":
                import pyarrow.parquet as pq

                self.w = pq.ParquetWriter(self.path, batch.schema, compression="zstd")
            else:
                import pyarrow.csv as pcsv

                self.w = pcsv.CSVWriter(self.path, batch.schema)
        if self.kind == "parquet":
            self.w.write_batch(batch)
        else:
            self.w.write(batch)

    def close(self) -> None:
        if self.w is not None:
            self.w.close()


class Checker:
    """Compares each chunk with the same rows of the CLI's Parquet file."""

    RTOL = 1e-9
    # absolute floors: min_eig has mixed units at the scale of ξ²K ~ 1e3; margin is the
    # difference ξ²μ² − 4, so its rounding is absolute at the scale of 4
    ATOL = {"min_eig": 1e-9 * 1e3, "margin": 1e-9 * 4.0}

    def __init__(self, path: str, total: int) -> None:
        import pyarrow.parquet as pq

        self.file = pq.ParquetFile(path)
        rows = self.file.metadata.num_rows
        if rows != total:
            raise SystemExit(f"--check {path}: {rows} rows, the grid has {total} poses")
        names = self.file.schema_arrow.names
        missing = [c for c in COLUMNS if c not in names]
        if missing:
            raise SystemExit(f"--check {path}: missing columns {missing}")
        self.batches = self.file.iter_batches(batch_size=65536, columns=list(COLUMNS))
        self.pending = None
        self.mismatches: dict[str, int] = {}
        self.first: dict[str, str] = {}
        self.worst: dict[str, float] = {}
        self.checked = 0

    def _take(self, n: int):
        import pyarrow as pa

        parts, have = [], 0
        while have < n:
            if self.pending is None:
                self.pending = next(self.batches)
            need = n - have
            parts.append(self.pending.slice(0, need))
            have += min(need, self.pending.num_rows)
            self.pending = self.pending.slice(need) if self.pending.num_rows > need else None
        return pa.Table.from_batches(parts).combine_chunks()

    def _bad(self, name: str, mask: np.ndarray, ids: np.ndarray, ours, theirs) -> None:
        nbad = int(mask.sum())
        if nbad:
            self.mismatches[name] = self.mismatches.get(name, 0) + nbad
            if name not in self.first:
                i = int(np.argmax(mask))
                self.first[name] = f"pose {ids[i]}: numpy {ours[i]!r} vs cli {theirs[i]!r}"

    def check(self, cols: dict[str, np.ndarray]) -> None:
        n = len(cols["pose_id"])
        t = self._take(n)
        ids = cols["pose_id"]
        for name in COLUMNS:
            col = t.column(name)
            null = col.is_null().to_numpy(zero_copy_only=False)
            ours = cols[name]
            if name == "pose_id" or name == "reachable" or name in COLUMNS[1:7]:
                theirs = col.to_numpy(zero_copy_only=False)
                bad = null | (theirs != ours)
                if name in COLUMNS[1:7]:
                    bad = null | ~np.isclose(theirs, ours, rtol=self.RTOL, atol=0.0)
                self._bad(name, bad, ids, ours, theirs)
            elif name in BOOL_ANALYSIS:
                theirs = col.fill_null(False).to_numpy(zero_copy_only=False)
                ours_null = ~cols["reachable"]
                bad = (null != ours_null) | (~null & (theirs != ours))
                self._bad(name, bad, ids, np.where(ours_null, None, ours), np.where(null, None, theirs))
            else:
                theirs = col.fill_null(np.nan).to_numpy(zero_copy_only=False).astype(np.float64)
                ours_null = np.isnan(ours)
                both = ~null & ~ours_null
                atol = self.ATOL.get(name, 0.0)
                close = np.isclose(theirs, ours, rtol=self.RTOL, atol=atol)
                bad = (null != ours_null) | (both & ~close)
                self._bad(name, bad, ids, ours, theirs)
                if both.any():
                    err = np.abs(theirs[both] - ours[both]) / (atol + self.RTOL * np.abs(theirs[both]) + 1e-300)
                    self.worst[name] = max(self.worst.get(name, 0.0), float(err.max()))
        self.checked += n

    def verdict(self) -> bool:
        worst = max(self.worst.values(), default=0.0)
        if not self.mismatches:
            print(f"check: PASS: {self.checked} poses, every default column agrees with {self.file_name()} "
                  f"(booleans and nulls equal, floats rtol {self.RTOL:g}, min_eig atol {self.ATOL['min_eig']:g}, "
                  f"margin atol {self.ATOL['margin']:g}; worst float error {worst:.3g} of tolerance)")
            return True
        detail = "; ".join(f"{k}: {v} rows (first {self.first[k]})" for k, v in self.mismatches.items())
        print(f"check: FAIL: {self.checked} poses, mismatches: {detail}")
        return False

    def file_name(self) -> str:
        return "the CLI's Parquet"


# --- config report ------------------------------------------------------------------------


def blas_config() -> str:
    try:
        from threadpoolctl import threadpool_info

        info = threadpool_info()
        parts = [
            f"{i.get('internal_api')} {i.get('version')} threads={i.get('num_threads')} "
            f"arch={i.get('architecture')} threading={i.get('threading_layer')}"
            for i in info
        ]
        return "; ".join(parts) or "threadpoolctl: no BLAS/OpenMP pool loaded"
    except ImportError:
        pass
    try:
        cfg = np.show_config(mode="dicts")
        blas = cfg.get("Build Dependencies", {}).get("blas", {})
        return f"{blas.get('name')} {blas.get('version')} (numpy.show_config; threadpoolctl not installed)"
    except Exception as e:  # older numpy
        return f"unknown ({e})"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grid", required=True, help='pose grid, CLI syntax: "x=-0.1:0.1:101,yaw=-10:10:5"')
    ap.add_argument("--chunk", type=int, default=65536, help="poses per chunk (default 65536)")
    ap.add_argument("--out", help="write the columns to .parquet or .csv (needs pyarrow); default: discard")
    ap.add_argument("--check", metavar="PARQUET", help="compare with the CLI's Parquet for the same grid")
    ap.add_argument("--quiet", action="store_true", help="print only the result line(s)")
    ap.add_argument("--damping", help="six leg dampers δ, N s/m, comma-separated: the non-proportional case "
                    "(the platform file with legs.damping = [...]); default: the embedded 8e4 each")
    args = ap.parse_args(argv)
    if args.chunk < 1:
        raise SystemExit("--chunk must be >= 1")

    tables = parse_grid(args.grid)
    total = int(np.prod([len(t) for t in tables], dtype=np.int64))
    kern = Kernel()
    if args.damping:
        delta = np.array([float(x) for x in args.damping.split(",")])
        if delta.shape != (6,) or not np.all(np.isfinite(delta)) or np.any(delta < 0):
            raise SystemExit(f"--damping must be six finite dampers >= 0, got {args.damping!r}")
        kern.damping = delta
    if not args.quiet:
        print(f"numpy-config: numpy {np.__version__}, python {sys.version.split()[0]}, BLAS: {blas_config()}")
        print(f"numpy-config: chunk {args.chunk} poses; eigvalsh/matmul over a stack run in one thread")
    writer = Writer(args.out) if args.out else None
    checker = Checker(args.check, total) if args.check else None

    compute = 0.0
    t0 = time.perf_counter()
    reachable = 0
    for start in range(0, total, args.chunk):
        stop = min(start + args.chunk, total)
        c0 = time.perf_counter()
        cols = evaluate_chunk(kern, tables, start, stop)
        compute += time.perf_counter() - c0
        reachable += int(cols["reachable"].sum())
        if writer:
            writer.write(to_arrow(cols))
        if checker:
            checker.check(cols)
    if writer:
        writer.close()
    wall = time.perf_counter() - t0

    ok = checker.verdict() if checker else True
    if not args.quiet:
        print(f"numpy-info: {reachable} of {total} poses reachable; compute {compute:.3f} s of {wall:.3f} s wall")
    # the rate is of the whole run: compute plus writing (--out) or checking (--check)
    print(f"numpy: {total} poses in {wall:.3f} s = {total / wall:.0f} poses/s")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
