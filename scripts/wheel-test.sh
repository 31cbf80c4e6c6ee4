#!/usr/bin/env bash
# The distributed wheel as a user meets it (not part of scripts/test.sh: the wheel's build,
# linked by zig for manylinux2014 into a target folder of its own, takes many minutes):
#
#   1. scripts/build-wheel.sh [--release]: the abi3 manylinux2014 wheel and the sdist;
#   2. the wheel's tags, and `auditwheel show` (auditwheel from PyPI);
#   3. the wheel installed into a fresh virtual environment whose PATH has no cargo and no
#      rustc: the module imported, the README's Python example run, the quick start's
#      `stewart-sweep` run in an empty folder and its map read back (pyarrow), the Slurm
#      example's summary over shards;
#   4. the sdist built and installed into another fresh environment, the toolchain present.
#
#   scripts/wheel-test.sh [--release]
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
step() { printf '\n==> %s (%ds)\n' "$*" "$SECONDS"; }

out="$root/target/wheels-dist"
step "scripts/build-wheel.sh $*"
scripts/build-wheel.sh --out "$out" "$@"
wheel="$(ls "$out"/stewart_vib-*.whl)"
sdist="$(ls "$out"/stewart_vib-*.tar.gz)"

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

step "the wheel's tags and auditwheel show"
python3 - "$wheel" <<'PY'
import sys, zipfile
with zipfile.ZipFile(sys.argv[1]) as z:
    (wheel_meta,) = [n for n in z.namelist() if n.endswith(".dist-info/WHEEL")]
    print("".join(l for l in z.read(wheel_meta).decode().splitlines(True) if l.startswith("Tag:")), end="")
    print("scripts:", [n for n in z.namelist() if n.endswith("entry_points.txt")],
          z.read([n for n in z.namelist() if n.endswith("entry_points.txt")][0]).decode().strip())
PY
tools="$work/tools"
python3 -m venv "$tools"
"$tools/bin/python" -m pip install --quiet auditwheel
"$tools/bin/auditwheel" show "$wheel"
case "$(basename "$wheel")" in
  *-abi3-manylinux_2_17_*|*-abi3-manylinux2014_*) ;;
  *) echo "not an abi3 manylinux2014 wheel: $wheel" >&2; exit 1 ;;
esac

step "the wheel in a fresh environment, no cargo or rustc on PATH"
user="$work/user"
python3 -m venv "$user"
"$user/bin/python" -m pip install --quiet "$wheel" pyarrow pandas
# PATH: the environment, then the system's folders without cargo or rustc in them
path="$user/bin"
IFS=: read -r -a dirs <<<"$PATH"
for d in "${dirs[@]}"; do
  [ -n "$d" ] && [ ! -e "$d/cargo" ] && [ ! -e "$d/rustc" ] && path="$path:$d"
done
run() { env -u VIRTUAL_ENV -u PYTHONPATH -u CARGO_HOME -u RUSTUP_HOME PATH="$path" "$@"; }
if run sh -c 'command -v cargo || command -v rustc'; then
  echo "cargo or rustc is still on PATH" >&2
  exit 1
fi
mkdir "$work/quick"
cd "$work/quick"
# the README's Python example, as the README has it
awk '/^## Python/{p=1} p && /^```python/{f=1; next} f && /^```/{exit} f' "$root/README.md" >example.py
run python example.py
# the quick start, in an empty folder, and its map read back
run stewart-sweep --grid "x=-0.1:0.1:101,y=-0.1:0.1:101" --out map.parquet
run python -c '
import pyarrow.parquet as pq
t = pq.read_table("map.parquet")
assert t.num_rows == 101 * 101, t.num_rows
assert t.column("pose_id").to_pylist() == list(range(101 * 101))
print("map.parquet:", t.num_rows, "rows,", t.num_columns, "columns; grid",
      pq.read_metadata("map.parquet").metadata[b"stewart_vib.grid_spec"].decode())'
# the Slurm example's job scripts as its tasks run them (a 3-task array, a smaller grid),
# then its summary job
for k in 1 2 3; do
  run env SLURM_ARRAY_TASK_ID=$k SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_MAX=3 SLURM_ARRAY_TASK_STEP=1 \
    SLURM_ARRAY_TASK_COUNT=3 GRID="x=-0.1:0.1:41,y=-0.1:0.1:41,yaw=-10:10:5" bash "$root/examples/slurm/map.sbatch"
done
run bash "$root/examples/slurm/summary.sbatch"
run python -m stewart_vib --version
cd "$root"

step "the sdist built and installed (the toolchain present)"
src="$work/from-sdist"
python3 -m venv "$src"
# pip builds it with maturin (PEP 517), by default in the release profile: the dev profile
# unless --release, and the workspace's target folder, whose dependencies it reuses
case " $* " in
  *" --release "*) ;;
  *) export MATURIN_PEP517_ARGS="--profile dev" ;;
esac
CARGO_TARGET_DIR="$root/target" "$src/bin/python" -m pip install --quiet "$sdist"
(cd "$work" && "$src/bin/stewart-sweep" --version && "$src/bin/python" -c 'import stewart_vib as sv; print(sv.Platform.default().name)')

step "the wheel passed"
