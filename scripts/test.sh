#!/usr/bin/env bash
# The one command that runs every check of the project: formatting, clippy with warnings
# denied (in every build, see below), the whole workspace's Rust tests and doctests, the
# Slurm example on a real single-node Slurm (scripts/slurm-test.sh, as root), the core crate
# as published, and the Python wheel's pytest suite in a virtual environment this script
# creates. Installs what it needs; safe to re-run.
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

# `man` renders the manual page in a test of the CLI (crates/cli/tests/cli/shell.rs)
if ! command -v man >/dev/null 2>&1 && command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
  step "apt-get install man-db (the manual page's test)"
  { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends man-db; } >/dev/null
fi

step "cargo fmt --check"
cargo fmt --all -- --check

# Clippy without a second build: the workspace's crates are compiled by clippy's driver
# (scripts/clippy-rustc: its lints, the workspace's [lints], warnings denied), so every build
# below is also the lint of what it compiles. `cargo clippy` would first check every
# dependency again, in a build of its own (a third of this command's time). Fingerprints
# include the wrapper: a plain `cargo test` afterwards rebuilds the workspace's crates.
STEWART_CLIPPY_DRIVER="$(rustup which clippy-driver 2>/dev/null || command -v clippy-driver)"
export STEWART_CLIPPY_DRIVER
export RUSTC_WORKSPACE_WRAPPER="$root/scripts/clippy-rustc"

# The check that a build with pulp's x86-v4 (AVX-512) enabled compiles and gives the default
# build's bits builds faer, nalgebra and the core a second time (minutes of one core): that
# build runs in the background from here on, in a target folder of its own (so that it takes
# no lock of the other builds), filling the core the other builds leave idle (a crate's
# front end runs on one) and the steps that wait on the network or run on one core; its test
# runs last.
mkdir -p "$root/target" # a fresh clone has none yet
x86_v4_log="$root/target/x86-v4-build.log"
x86_v4_pid=
trap '[ -n "$x86_v4_pid" ] && kill "$x86_v4_pid" 2>/dev/null; true' EXIT
CARGO_TARGET_DIR="$root/target/x86-v4" cargo nextest run -p stewart-vib-x86-v4-check --locked --no-run \
  >"$x86_v4_log" 2>&1 &
x86_v4_pid=$! # cargo's own PID (a simple command in the background)

step "build every target, linted (clippy, warnings denied)"
# stewart-vib-x86-v4-check enables pulp's x86-v4: in a workspace build it would switch every
# crate to it (feature unification), so it is built on its own (above); the wheel by maturin
cargo build --workspace --exclude stewart-vib-py --exclude stewart-vib-x86-v4-check --all-targets --locked

step "Rust tests (nextest) and doctests"
cargo nextest run --workspace --exclude stewart-vib-py --exclude stewart-vib-x86-v4-check --locked --no-fail-fast
cargo test --workspace --exclude stewart-vib-py --exclude stewart-vib-x86-v4-check --locked --doc
cp "$root/target/debug/stewart-sweep" "$root/target/stewart-sweep-default"

step "Slurm: the example job array on a real single-node Slurm (scripts/slurm-test.sh)"
scripts/slurm-test.sh

step "Python: virtual environment and the test requirements (uv)"
venv="$root/target/venv"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
# uv resolves and downloads in parallel: about 10 times pip's speed on a fresh machine
"$venv/bin/python" -m pip install --quiet --upgrade uv
"$venv/bin/uv" pip install --quiet --python "$venv/bin/python" -r crates/py/requirements-test.txt

step "the core crate as published: cargo publish --dry-run, doctests of the unpacked crate"
# The packaged crate is its own workspace, without our profiles: give it the same dev
# profile (Cargo.toml's) so that what resolves as in the workspace build is reused. Its
# dependencies' features are its own, as in a user's build (not unified with the CLI's and
# the wheel's): faer, nalgebra and pulp are built again for it, on purpose.
same_profile=(--config 'profile.dev.opt-level=3' --config 'profile.dev.debug="line-tables-only"'
  --config 'profile.dev.package."*".debug=false' --config 'profile.dev.build-override.opt-level=0')
# --no-verify: the doctests' build below compiles the unpacked crate (the same check, once)
cargo publish -p stewart-vib --dry-run --allow-dirty --locked --no-verify "${same_profile[@]}"
cargo package -p stewart-vib --allow-dirty --locked --no-verify "${same_profile[@]}"
version="$(sed -n 's/^version = "\(.*\)"/\1/p' Cargo.toml | head -n1)"
rm -rf "target/package/stewart-vib-$version"
tar -xzf "target/package/stewart-vib-$version.crate" -C target/package
# Not linted again (RUSTC_WORKSPACE_WRAPPER unset): the unpacked copy is a workspace member
# of its own, but the same source was linted by the workspace build
env -u RUSTC_WORKSPACE_WRAPPER CARGO_TARGET_DIR="$root/target" cargo test --doc --locked "${same_profile[@]}" \
  --manifest-path "target/package/stewart-vib-$version/Cargo.toml"

step "Python wheel and pytest"
rm -rf target/wheels-test
# the dev profile is opt-level 3 (see Cargo.toml): no fat LTO in the test command. The wheel
# alone resolves the features the workspace build did (the root's dev-dependencies and
# crates/py's request each other's), so faer, nalgebra, pulp and gemm are reused here
"$venv/bin/python" -m maturin build --profile dev --quiet -m crates/py/Cargo.toml -o target/wheels-test
"$venv/bin/uv" pip install --quiet --python "$venv/bin/python" --reinstall --no-deps target/wheels-test/stewart_vib-*.whl
# the wheel itself too: test_cli_entry.py installs it into a fresh environment without Rust
wheel="$(ls "$root"/target/wheels-test/stewart_vib-*.whl)"
(cd crates/py && STEWART_TEST_NO_SKIPS=1 STEWART_SWEEP_BIN="$root/target/stewart-sweep-default" STEWART_VIB_WHEEL="$wheel" \
  "$venv/bin/python" -m pytest -q tests)

step "a build with pulp's x86-v4 enabled: compiles, and the default build's bits"
if ! wait "$x86_v4_pid"; then
  x86_v4_pid=
  cat "$x86_v4_log"
  exit 1
fi
x86_v4_pid=
STEWART_SWEEP_BIN="$root/target/stewart-sweep-default" CARGO_TARGET_DIR="$root/target/x86-v4" \
  cargo nextest run -p stewart-vib-x86-v4-check --locked --no-fail-fast --success-output final

step "all checks passed"
