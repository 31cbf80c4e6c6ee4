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
# stewart-vib-x86-v4-check enables pulp's x86-v4: in a workspace run it would switch every
# crate to it (feature unification), so it runs on its own below
cargo nextest run --workspace --exclude stewart-vib-py --exclude stewart-vib-x86-v4-check --locked --no-fail-fast
cargo test --workspace --exclude stewart-vib-py --exclude stewart-vib-x86-v4-check --locked --doc

step "Slurm: the example job array on a real single-node Slurm (scripts/slurm-test.sh)"
scripts/slurm-test.sh

step "the core crate as published: cargo publish --dry-run, doctests of the unpacked crate"
# The packaged crate is its own workspace, without our profiles: give it the same dev
# profile so that the dependencies already built are reused.
same_profile=(--config 'profile.dev.opt-level=3' --config 'profile.dev.debug="line-tables-only"'
  --config 'profile.dev.package."*".opt-level=3' --config 'profile.dev.package."*".debug=false')
cargo publish -p stewart-vib --dry-run --allow-dirty --locked "${same_profile[@]}"
CARGO_TARGET_DIR="$root/target" cargo test --doc --locked "${same_profile[@]}" \
  --manifest-path target/package/stewart-vib-"$(sed -n 's/^version = "\(.*\)"/\1/p' Cargo.toml | head -n1)"/Cargo.toml

# The check that a build with pulp's x86-v4 (AVX-512) enabled compiles and gives the default
# build's bits builds faer and nalgebra a second time (several minutes of one core): that
# build runs in the background while pytest (mostly one core) runs, its test after.
cp "$root/target/debug/stewart-sweep" "$root/target/stewart-sweep-default"
x86_v4_log="$root/target/x86-v4-build.log"
x86_v4_pid=
trap '[ -n "$x86_v4_pid" ] && kill "$x86_v4_pid" 2>/dev/null; true' EXIT

step "Python wheel and pytest"
venv="$root/target/venv"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet -r crates/py/requirements-test.txt
rm -rf target/wheels-test
# the dev profile is opt-level 3 (see Cargo.toml): no fat LTO in the test command
"$venv/bin/python" -m maturin build --profile dev --quiet -m crates/py/Cargo.toml -o target/wheels-test
cargo nextest run -p stewart-vib-x86-v4-check --locked --no-run >"$x86_v4_log" 2>&1 &
x86_v4_pid=$! # cargo's own PID (a simple command in the background)
"$venv/bin/python" -m pip install --quiet --force-reinstall --no-deps target/wheels-test/stewart_vib-*.whl
(cd crates/py && STEWART_SWEEP_BIN="$root/target/stewart-sweep-default" "$venv/bin/python" -m pytest -q tests)

step "a build with pulp's x86-v4 enabled: compiles, and the default build's bits"
if ! wait "$x86_v4_pid"; then
  x86_v4_pid=
  cat "$x86_v4_log"
  exit 1
fi
x86_v4_pid=
STEWART_SWEEP_BIN="$root/target/stewart-sweep-default" \
  cargo nextest run -p stewart-vib-x86-v4-check --locked --no-fail-fast --success-output final

step "all checks passed"
