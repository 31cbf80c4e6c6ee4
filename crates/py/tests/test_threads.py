"""`evaluate` and `sweep` release the interpreter: another Python thread keeps running while
they compute. No timing thresholds: the other thread yields the interpreter after every
step (`time.sleep(0)`), so while the computing thread holds the interpreter it gets only a
step or a few at the call's edges and wherever the call runs Python code (measured: 1–11
with the release removed from the wheel); while it is released it takes tens of thousands."""

from __future__ import annotations

import threading
import time

import numpy as np

import stewart_vib as sv


def steps_during(call) -> tuple[int, object]:
    counter = [0]
    stop = threading.Event()

    def count():
        while not stop.is_set():
            counter[0] += 1
            time.sleep(0)

    t = threading.Thread(target=count)
    t.start()
    try:
        while counter[0] == 0:  # the counting thread is running
            time.sleep(0)
        before = counter[0]
        result = call()
        after = counter[0]
    finally:
        stop.set()
        t.join()
    return after - before, result


def test_evaluate_releases_the_interpreter(rng):
    p = sv.Platform.default()
    poses = np.tile([0.0, 0.0, 0.6, 0.0, 0.0, 0.0], (200_000, 1)) + rng.normal(0, 0.02, (200_000, 6))
    steps, result = steps_during(lambda: p.evaluate(poses, threads=1))
    assert len(result["pose_id"]) == 200_000
    assert steps > 1000


def test_sweep_releases_the_interpreter():
    p = sv.Platform.default()
    steps, result = steps_during(lambda: p.sweep("x=-0.1:0.1:101,y=-0.1:0.1:101,yaw=-10:10:20", threads=1))
    assert len(result["pose_id"]) == 204_020
    assert steps > 1000


def test_two_python_threads_sweep_at_once():
    p = sv.Platform.default()
    grid = "x=-0.1:0.1:41,yaw=-10:10:41"
    expected = p.sweep(grid)
    results = [None, None]

    def work(i):
        results[i] = p.sweep(grid, threads=1)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        for name in expected:
            np.testing.assert_array_equal(np.ma.getdata(r[name]), np.ma.getdata(expected[name]))
