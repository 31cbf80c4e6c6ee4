#!/usr/bin/env bash
# The Python package for distribution: an abi3 wheel (one wheel for CPython 3.10 and later)
# tagged manylinux2014 (glibc 2.17 and later), which maturin's compliance check accepts, and
# the sdist. Where the system's glibc is newer than 2.17, the extension is linked by zig
# (`ziglang` from PyPI) against glibc 2.17's symbols. The wheel carries the `stewart-sweep`
# command (its console script runs the command inside the extension).
#
#   scripts/build-wheel.sh [--release] [--out DIR]
#
# Without --release the dev profile (opt-level 3, no LTO: quicker, the same tags and
# compliance); --release is the profile users get (fat LTO, one codegen unit). The wheel and
# the sdist go to DIR (default target/wheels-dist). maturin and ziglang are installed into
# a virtual environment of their own, target/build-wheel-venv.
set -euo pipefail
cd "$(dirname "$0")/.."

profile=dev
out=target/wheels-dist
while [ $# -gt 0 ]; do
  case "$1" in
    --release) profile=release ;;
    --out) out="$2"; shift ;;
    *) echo "usage: scripts/build-wheel.sh [--release] [--out DIR]" >&2; exit 2 ;;
  esac
  shift
done

venv="$(pwd)/target/build-wheel-venv"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip 'maturin>=1.8,<2' ziglang
# maturin finds zig as `python3 -m ziglang` on PATH: the environment's python first
export PATH="$venv/bin:$PATH"

# manylinux2014 is glibc 2.17: a newer system glibc gives newer symbol versions, so link
# with zig against 2.17 (maturin's --zig) unless the system's glibc is 2.17 itself
zig=()
glibc="$(ldd --version 2>/dev/null | head -n1 | grep -oE '[0-9]+\.[0-9]+$' || true)"
if [ "$(uname -s)" = Linux ] && [ "$glibc" != 2.17 ]; then
  zig=(--zig)
fi

rm -rf "$out"
mkdir -p "$out"
"$venv/bin/maturin" build -m crates/py/Cargo.toml --profile "$profile" --compatibility manylinux2014 \
  "${zig[@]}" --strip --locked -o "$out"
"$venv/bin/maturin" sdist -m crates/py/Cargo.toml -o "$out"
ls -l "$out"
