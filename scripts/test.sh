#!/usr/bin/env bash
# The one command that runs every check of the project: formatting, clippy with warnings
# denied, the whole workspace's Rust tests and doctests, the Slurm example on a real
# single-node Slurm (scripts/slurm-test.sh, as root), and the Python wheel's pytest suite in
# a virtual environment this script creates. Installs what it needs; safe to re-run.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

step() { printf '\n==> %s (%ds)\n' "$*" "$SECONDS"; }

# Incremental compilation of the workspace crates only pays on rebuilds; a cold build (what
# CI runs) does less work without it. CARGO_INCREMENTAL=1 keeps it.
export CARGO_INCREMENTAL="${CARGO_INCREMENTAL:-0}"

step "toolchain components"
rustup component add rustfmt clippy >/dev/null 2>&1 || true
command -v cargo-nextest >/dev/null 2>&1 || cargo install --locked cargo-nextest

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy (warnings denied)"
cargo clippy --workspace --all-targets --locked -- -D warnings

step "Rust tests (nextest) and doctests"
cargo nextest run --workspace --exclude stewart-vib-py --locked --no-fail-fast
cargo test --workspace --exclude stewart-vib-py --locked --doc

step "Slurm: the example job array on a real single-node Slurm (scripts/slurm-test.sh)"
scripts/slurm-test.sh

if [ -f crates/py/pyproject.toml ]; then
  step "Python wheel and pytest"
  venv="$root/target/venv"
  [ -x "$venv/bin/python" ] || python3 -m venv "$venv"
  "$venv/bin/python" -m pip install --quiet --upgrade pip
  "$venv/bin/python" -m pip install --quiet -r crates/py/requirements-test.txt
  rm -rf target/wheels-test
  # the dev profile is opt-level 3 (see Cargo.toml): no fat LTO in the test command
  "$venv/bin/python" -m maturin build --profile dev --quiet -m crates/py/Cargo.toml -o target/wheels-test
  "$venv/bin/python" -m pip install --quiet --force-reinstall --no-deps target/wheels-test/stewart_vib-*.whl
  (cd crates/py && "$venv/bin/python" -m pytest -q tests)
fi
step "all checks passed"
