"""The stubs match the runtime (`mypy.stubtest`), and a typed example passes mypy and
basedpyright while a misspelt frame name does not."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
PY = HERE.parent  # crates/py
EXAMPLE = HERE / "typed_example.py"


def run(*args: str, cwd: Path = PY) -> subprocess.CompletedProcess[str]:
    return subprocess.run(list(args), cwd=cwd, capture_output=True, text=True, timeout=600)


def test_stubtest_passes():
    pytest.importorskip("mypy")
    r = run(
        sys.executable, "-m", "mypy.stubtest", "stewart_vib",
        "--mypy-config-file", str(PY / "pyproject.toml"), "--allowlist", str(PY / "stubtest-allowlist.txt"),
    )  # fmt: skip
    assert r.returncode == 0, r.stdout + r.stderr


def mypy(path: Path) -> subprocess.CompletedProcess[str]:
    pytest.importorskip("mypy")
    return run(sys.executable, "-m", "mypy", "--config-file", str(PY / "pyproject.toml"), "--no-incremental", str(path))


def pyright(path: Path) -> subprocess.CompletedProcess[str]:
    exe = shutil.which("basedpyright", path=str(Path(sys.executable).parent)) or shutil.which("basedpyright")
    if exe is None:
        pytest.skip("basedpyright is not installed")
    # `standard` rules: the check is about our stubs, not numpy's own strictness
    return run(exe, "--pythonpath", sys.executable, "--level", "error", str(path))


@pytest.mark.parametrize("checker", [mypy, pyright], ids=["mypy", "basedpyright"])
def test_typed_example_passes(checker):
    r = checker(EXAMPLE)
    assert r.returncode == 0, r.stdout + r.stderr


@pytest.mark.parametrize("checker", [mypy, pyright], ids=["mypy", "basedpyright"])
def test_a_misspelt_frame_does_not_type_check(checker, tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text('import stewart_vib as sv\n\nsv.Platform.default().stiffness([0, 0, 0.6, 0, 0, 0], frame="wrold")\n')
    r = checker(bad)
    assert r.returncode != 0 and "wrold" in (r.stdout + r.stderr), r.stdout + r.stderr


@pytest.mark.parametrize("checker", [mypy, pyright], ids=["mypy", "basedpyright"])
def test_the_constant_leg_stiffness_is_optional_to_the_type_checker(checker, tmp_path):
    """`Legs.stiffness` is None for a cylinder's k(L): indexing it unchecked does not type-check."""
    bad = tmp_path / "bad.py"
    bad.write_text("import stewart_vib as sv\n\nk0 = sv.Platform.default().legs.stiffness[0]\n")
    r = checker(bad)
    assert r.returncode != 0 and "None" in (r.stdout + r.stderr), r.stdout + r.stderr
