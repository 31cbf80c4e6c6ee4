"""`evaluate` and `sweep` release the interpreter: another Python thread keeps running while
they compute. No timing thresholds: the other thread yields the interpreter after every
step (`time.sleep(0)`), so while the computing thread holds the interpreter it gets only a
step or a few at the call's edges and wherever the call runs Python code (measured: 1–11
with the release removed from the wheel); while it is released it takes tens of thousands."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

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


def test_ctrl_c_interrupts_a_long_sweep():
    """The sweep checks for signals between windows of poses: Ctrl-C (here
    `_thread.interrupt_main`, sent every 50 ms while the sweep runs) stops it with
    KeyboardInterrupt within a window or two (32768 poses each), long before the ten million
    poses (a minute or more on one thread) are done; without the check the interrupt would
    only be seen once the call returns, after about a thousand sends."""
    import _thread
    import signal

    p = sv.Platform.default()
    done = threading.Event()
    raised = []
    sent = [0]

    def once(signum, frame):  # the first interrupt stops the sweep; later ones are ignored
        if not raised:
            raised.append(signum)
            raise KeyboardInterrupt

    def interrupt():
        time.sleep(0.05)
        while not done.is_set():  # until the interrupt is seen, whenever the sweep started
            _thread.interrupt_main()
            sent[0] += 1
            done.wait(0.05)

    previous = signal.signal(signal.SIGINT, once)
    t = threading.Thread(target=interrupt)
    t.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            p.sweep("x=-0.1:0.1:10000,y=-0.1:0.1:1000", threads=1)
    finally:
        done.set()
        t.join()
        for _ in range(3):
            time.sleep(0)  # let any interrupt still pending reach `once`
        signal.signal(signal.SIGINT, previous)
    assert raised == [signal.SIGINT]
    assert sent[0] < 100
