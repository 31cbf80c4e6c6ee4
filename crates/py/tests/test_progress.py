"""Long calls: a progress callback (or a tqdm bar), the max_poses guard, the threads cap."""

from __future__ import annotations

import numpy as np
import pytest

import stewart_vib as sv

P = sv.Platform.default()
WINDOW = 1 << 15  # poses per release of the interpreter


def test_progress_callback_counts_every_pose_in_windows():
    calls: list[tuple[int, int]] = []
    n = 2 * WINDOW + 100
    r = P.sweep(f"x=-0.1:0.1:{n}", progress=lambda done, total: calls.append((done, total)))
    assert len(r["pose_id"]) == n
    assert calls == [(WINDOW, n), (2 * WINDOW, n), (n, n)]
    calls.clear()
    poses = np.tile([0.0, 0.0, 0.6, 0.0, 0.0, 0.0], (WINDOW + 1, 1))
    sv.evaluate(poses, progress=lambda done, total: calls.append((done, total)))
    assert calls == [(WINDOW, WINDOW + 1), (WINDOW + 1, WINDOW + 1)]


def test_progress_callback_errors_stop_the_sweep():
    def fail(done: int, total: int) -> None:
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        P.sweep(f"x=-0.1:0.1:{2 * WINDOW}", progress=fail)


def test_progress_true_draws_a_tqdm_bar(capsys):
    pytest.importorskip("tqdm")
    P.sweep("x=-0.1:0.1:1000", progress=True)
    assert "1000/1000" in capsys.readouterr().err


def test_progress_of_a_wrong_type():
    with pytest.raises(TypeError, match="progress: must be None, True"):
        P.sweep("x=0", progress="yes")


def test_max_poses_guards_against_a_typo():
    with pytest.raises(sv.StewartError, match=r"grid: has more poses than max_poses=1000.*1681 poses"):
        P.sweep("x=-0.1:0.1:41,y=-0.1:0.1:41", max_poses=1000)
    assert len(P.sweep("x=-0.1:0.1:41,y=-0.1:0.1:41", shard="1/2", max_poses=1000)["pose_id"]) == 840
    with pytest.raises(sv.StewartError, match="max_poses: must be >= 1"):
        P.sweep("x=0", max_poses=0)
    with pytest.raises(TypeError, match="max_poses"):
        P.sweep("x=0", max_poses=1.5)


def test_threads_are_capped():
    with pytest.raises(sv.StewartError, match="threads: must be between 1 and 1024"):
        P.sweep("x=0", threads=1025)
    assert len(P.sweep("x=-0.1:0.1:5", threads=3)["pose_id"]) == 5
