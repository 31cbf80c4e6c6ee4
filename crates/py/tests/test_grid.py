"""Grid values against Python's exact rationals: each value of ``start:stop:count`` is the
double nearest to the grid written in decimal, ``float(Fraction)`` of
``(start·(n − 1 − i) + stop·i) / (n − 1)`` (correctly rounded), at every exponent; the same
values in ``Grid.axes``, a sweep's pose columns and the CLI's map; values that are short
decimals print as written."""

from __future__ import annotations

import math
import re
import subprocess
import sys
from fractions import Fraction

import numpy as np
import pyarrow.parquet as pq
import pytest
from test_columns import sweep_binary

import stewart_vib as sv

MAX = repr(sys.float_info.max)


def exact(a: str, b: str, n: int) -> list[float]:
    """The decimal grid ``a:b:n``, each value rounded once (``Fraction.__float__``)."""
    fa, fb = Fraction(a), Fraction(b)
    return [float((fa * (n - 1 - i) + fb * i) / (n - 1)) for i in range(n)]


def values(a: str, b: str, n: int) -> np.ndarray:
    return sv.Grid(f"x={a}:{b}:{n}").axes["x_m"]


EDGES = [
    ("0", "1e308", 3),  # was inf at pose 2
    ("-1e308", "1e308", 5),
    (MAX, f"-{MAX}", 4),
    ("0", "5e-324", 3),
    ("5e-324", "1e-323", 5),
    ("2.2250738585072014e-308", "2.225073858507201e-308", 9),
    ("1e-300", "1e300", 7),
    ("0.30000000000000004", "1", 4),
    ("-0.3", "0.1", 5),
    ("0", "1", 4),
]


@pytest.mark.parametrize(("a", "b", "n"), EDGES)
def test_values_are_the_decimal_grid_rounded_once(a, b, n):
    assert Fraction(a) == Fraction(repr(float(a))), "written as the double prints"
    v = values(a, b, n)
    assert v.tolist() == exact(a, b, n)
    assert np.isfinite(v).all() and v[0] == float(a) and v[-1] == float(b)
    d = np.diff(v)
    assert (d >= 0).all() or (d <= 0).all()


def test_random_grids_are_the_decimal_grid_rounded_once(rng):
    for _ in range(300):
        ends = []
        for _ in range(2):
            if rng.random() < 0.5:  # any double (random bits), as it prints
                while not math.isfinite(x := float(rng.integers(0, 2**64, dtype=np.uint64).view(np.float64))):
                    pass
                ends.append(repr(x))
            else:  # a short decimal, as people write them
                ends.append(f"{int(rng.integers(-999_999, 1_000_000))}e{int(rng.integers(-9, 10))}")
        n = int(rng.integers(2, 200))
        a, b = (repr(float(e)) for e in ends)  # the double's own digits
        assert values(a, b, n).tolist() == exact(a, b, n), f"x={a}:{b}:{n}"


def test_values_print_as_written():
    shown = lambda a, b, n: [repr(x) for x in values(a, b, n).tolist()]  # noqa: E731
    assert shown("-0.1", "0.1", 5) == ["-0.1", "-0.05", "0.0", "0.05", "0.1"]
    assert shown("0", "1", 11) == ["0.0", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9", "1.0"]
    assert shown("0.55", "0.65", 3) == ["0.55", "0.6", "0.65"]
    assert shown("-0.3", "0.1", 5) == ["-0.3", "-0.2", "-0.1", "0.0", "0.1"]


def test_sweeps_and_the_cli_hold_the_grid_values(tmp_path):
    grid = "x=-0.1:0.1:5,y=-0.15:0.15:31,yaw=-10:10:3"
    g = sv.Grid(grid)
    assert g.axes["y_m"].tolist() == exact("-0.15", "0.15", 31)
    r = sv.sweep(grid)
    ix, iy, iyaw = np.unravel_index(np.asarray(r["pose_id"]), (5, 31, 3))
    assert (np.asarray(r["x_m"]) == g.axes["x_m"][ix]).all()
    assert (np.asarray(r["y_m"]) == g.axes["y_m"][iy]).all()
    assert (np.asarray(r["yaw_deg"]) == g.axes["yaw_deg"][iyaw]).all()
    out = tmp_path / "map.parquet"
    subprocess.run([str(sweep_binary()), "--grid", grid, "-q", "--out", str(out)], check=True)
    t = pq.read_table(out)
    for c in ("x_m", "y_m", "yaw_deg"):
        assert t.column(c).to_numpy().tolist() == np.asarray(r[c]).tolist(), c
    # the summary names poses as written: pose 10 of y=-0.15:0.15:31 (the Dask example's y
    # axis), the worst of the middle shard, is y=-0.05, never -0.04999999999999999
    text = str(sv.sweep("y=-0.15:0.15:31", shard="2/3").summary())
    assert "at pose 10: x=0,y=-0.05,z=0.6,roll=0,pitch=0,yaw=0" in text, text
