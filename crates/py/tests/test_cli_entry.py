"""The wheel's `stewart-sweep`: the console script the wheel puts on the environment's PATH
and `python -m stewart_vib` run the command of the cargo-built binary, byte for byte (a map,
CSV on stdout, `inspect --json`, `summary`, the help of every command, an input error); a
real SIGTERM, SIGINT or SIGHUP stops a sweep run from either and leaves no file; and the wheel
installed into a fresh virtual environment whose PATH has no cargo or rustc runs the quick
start."""

from __future__ import annotations

import importlib.metadata
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from test_columns import sweep_binary

ROOT = Path(__file__).resolve().parents[3]
BIN_DIR = Path(sys.executable).parent
SCRIPT = BIN_DIR / ("stewart-sweep.exe" if os.name == "nt" else "stewart-sweep")
ENTRY_POINTS = {"console script": [str(SCRIPT)], "python -m": [sys.executable, "-m", "stewart_vib"]}
SUBCOMMANDS = ["summary", "inspect", "init", "plot", "certify", "verify", "completions", "man"]
GRID = "x=-0.1:0.1:7,y=-0.1:0.1:5,z=0.55:0.9:3,yaw=-10:10:3"  # some poses out of stroke
# 10^7 poses: many seconds of work, so that a signal arrives mid-sweep
BIG = "x=-0.1:0.1:1000,y=-0.1:0.1:1000,yaw=-5:5:10"


@pytest.fixture(scope="module")
def binary(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The cargo-built binary under the name `stewart-sweep` (a symlink), so that clap's
    usage lines, which name the program as invoked, are the same as the wheel's."""
    link = tmp_path_factory.mktemp("bin") / "stewart-sweep"
    link.symlink_to(sweep_binary().resolve())
    return link


def run(cmd: list[str], *args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[bytes]:
    return subprocess.run([*cmd, *args], capture_output=True, cwd=cwd, timeout=300)


def test_the_wheel_puts_stewart_sweep_on_the_environments_path() -> None:
    assert shutil.which("stewart-sweep", path=str(BIN_DIR)) == str(SCRIPT)
    (entry,) = importlib.metadata.entry_points(group="console_scripts", name="stewart-sweep")
    assert entry.value == "stewart_vib._cli:main"
    assert entry.dist is not None and entry.dist.name == "stewart-vib"


@pytest.mark.parametrize("how", ENTRY_POINTS)
def test_the_same_bytes_as_the_binary(how: str, binary: Path, tmp_path: Path) -> None:
    wheel = ENTRY_POINTS[how]
    cases: list[tuple[str, ...]] = [
        ("--version",),
        ("--help",),
        *((sub, "--help") for sub in SUBCOMMANDS),
        ("--grid", GRID, "--columns", "all", "--quiet", "--out", "-"),
        ("inspect", "--pose", "x=0.05,y=-0.02,z=0.62,roll=5,pitch=-3,yaw=10", "--json"),
        ("inspect", "--pose", "x=0.05,yaw=10", "--frame", "base"),
        ("init", "--symmetric"),
        ("--grid", "q=1", "--out", "-"),  # bad input: one line on stderr, status 2
    ]
    for args in cases:
        want, got = run([str(binary)], *args), run(wheel, *args)
        assert got.returncode == want.returncode, (args, got.stderr)
        assert got.stdout == want.stdout, args
        assert got.stderr == want.stderr, args
    assert want.returncode == 2 and want.stderr.count(b"\n") == 1
    # a Parquet map, its summary (text and JSON) and the map's bytes
    for name, cmd in [("binary", [str(binary)]), ("wheel", wheel)]:
        out = run(cmd, "--grid", GRID, "--columns", "all", "--quiet", "--out", str(tmp_path / f"{name}.parquet"))
        assert out.returncode == 0 and out.stdout == out.stderr == b"", out.stderr
    assert (tmp_path / "wheel.parquet").read_bytes() == (tmp_path / "binary.parquet").read_bytes()
    assert pq.read_table(tmp_path / "wheel.parquet").num_rows == 7 * 5 * 3 * 3
    for args in [("summary", "wheel.parquet"), ("summary", "--json", "wheel.parquet")]:
        want, got = run([str(binary)], *args, cwd=tmp_path), run(wheel, *args, cwd=tmp_path)
        assert got.returncode == want.returncode == 0, got.stderr
        assert got.stdout == want.stdout and got.stderr == want.stderr and want.stdout, args


def output_is_open(pid: int, folder: Path) -> bool:
    """Whether process `pid` holds a file in `folder` open: the sweep has set its signal
    handlers and opened its output (an unnamed file on Linux)."""
    try:
        fds = os.listdir(f"/proc/{pid}/fd")
    except FileNotFoundError:
        return False
    for fd in fds:
        try:
            if os.readlink(f"/proc/{pid}/fd/{fd}").startswith(str(folder) + os.sep):
                return True
        except OSError:
            continue
    return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="/proc and O_TMPFILE: Linux")
@pytest.mark.parametrize("how", ENTRY_POINTS)
@pytest.mark.parametrize(
    ("sig", "name", "status"),
    [(signal.SIGTERM, "SIGTERM", 143), (signal.SIGINT, "SIGINT", 130), (signal.SIGHUP, "SIGHUP", 129)],
)
def test_a_signal_stops_the_sweep_and_leaves_nothing(
    how: str, sig: signal.Signals, name: str, status: int, tmp_path: Path
) -> None:
    out_dir = tmp_path / "maps"
    out_dir.mkdir()
    child = subprocess.Popen(
        [*ENTRY_POINTS[how], "--grid", BIG, "--quiet", "--out", str(out_dir / "big.parquet")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 120
    while not output_is_open(child.pid, out_dir):
        assert child.poll() is None, child.communicate()
        assert time.monotonic() < deadline, "the sweep never opened its output"
        time.sleep(0.05)
    assert os.listdir(out_dir) == [], "visible while running"
    os.kill(child.pid, sig)
    stdout, stderr = child.communicate(timeout=120)
    text = stderr.decode()
    # an exit status, not death by the signal (which Popen reports as -signal)
    assert child.returncode == status, text
    assert text == f"Error: interrupted by {name}; no output was written\n"
    assert stdout == b""
    assert os.listdir(out_dir) == [], "left a file"


def wheel_file() -> Path:
    env = os.environ.get("STEWART_VIB_WHEEL")
    if env:
        return Path(env)
    found = sorted((ROOT / "target" / "wheels-test").glob("stewart_vib-*.whl"))
    if not found:
        pytest.skip("no wheel: set STEWART_VIB_WHEEL or build one into target/wheels-test")
    return found[-1]


def test_a_fresh_environment_without_rust_runs_the_wheels_command(tmp_path: Path) -> None:
    wheel = wheel_file()
    uv = shutil.which("uv", path=str(BIN_DIR))
    assert uv, "uv in the test environment (scripts/test.sh installs it)"
    env_dir = tmp_path / "fresh"
    subprocess.run([uv, "venv", "--quiet", "--python", sys.executable, str(env_dir)], check=True)
    fresh_python = env_dir / "bin" / "python"
    subprocess.run([uv, "pip", "install", "--quiet", "--python", str(fresh_python), str(wheel)], check=True)
    # PATH: the fresh environment, then every folder of ours without cargo or rustc
    folders = [str(env_dir / "bin")]
    for d in os.environ.get("PATH", "").split(os.pathsep):
        if d and not any(os.path.exists(os.path.join(d, t)) for t in ["cargo", "rustc"]) and Path(d) != BIN_DIR:
            folders.append(d)
    path = os.pathsep.join(folders)
    assert shutil.which("cargo", path=path) is None and shutil.which("rustc", path=path) is None
    env = {k: v for k, v in os.environ.items() if k not in {"VIRTUAL_ENV", "PYTHONPATH"}} | {"PATH": path}
    work = tmp_path / "work"
    work.mkdir()
    assert shutil.which("stewart-sweep", path=path) == str(env_dir / "bin" / "stewart-sweep")
    # the README's quick start
    quick = subprocess.run(
        ["stewart-sweep", "--grid", "x=-0.1:0.1:101,y=-0.1:0.1:101", "--out", "map.parquet"],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert quick.returncode == 0, quick.stderr
    assert quick.stderr.startswith("10201 poses: 10201 reachable (100.0 %)"), quick.stderr
    assert quick.stderr.endswith("wrote map.parquet\n"), quick.stderr
    table = pq.read_table(work / "map.parquet")
    assert table.num_rows == 101 * 101
    assert table.column("pose_id").to_pylist() == list(range(101 * 101))
    # and the module, in the same environment
    imported = subprocess.run(
        [str(fresh_python), "-c", "import stewart_vib as sv; print(sv.Platform.default().name)"],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert imported.returncode == 0 and imported.stdout == "default-6-6\n", imported.stderr
