#!/usr/bin/env bash
# Generated input for every parser, at length: the property tests of the core's parsers
# (tests/it/fuzz: the grid, box, shard, columns and frame specs, the Slurm array's variables,
# platform files as TOML and JSON) and of the command line's (crates/cli/src/fuzz: the typed
# arguments through clap, inspect --pose, the maps' stewart_vib.* footer keys, truncated and
# bit-flipped maps through summary and plot), 10^6 cases in all, with one seed. The test
# command runs the same tests with a few thousand cases each and seed 30.
#
# usage: scripts/fuzz.sh [SEED]        (default seed 1)
#   FUZZ_CASES=N   cases in all (default 1000000), shared among the tests as below (the
#                  slow ones, a map written or read per case, get fewer)
#
# Prints, per test, the cases that passed (as the test counts them; 0 for a test that
# failed), the time and the result, then the total; exits 1 if any test failed (its minimal failing case is in the log,
# target/fuzz/NAME.log). Build: the dev profile, as the test command.
set -euo pipefail
cd "$(dirname "$0")/.."
seed="${1:-1}"
total="${FUZZ_CASES:-1000000}"

# package, test, weight (cases per check ∝ weight; a test with two checks runs both)
tests=(
  "stewart-vib-workspace fuzz::specs::fuzz_grid_valid_specs_parse_to_their_values 80"
  "stewart-vib-workspace fuzz::specs::fuzz_grid_broken_specs_name_the_axis 60"
  "stewart-vib-workspace fuzz::specs::fuzz_grid_arbitrary_text 60"
  "stewart-vib-workspace fuzz::specs::fuzz_box_valid_specs_parse_to_their_values 60"
  "stewart-vib-workspace fuzz::specs::fuzz_box_broken_specs_name_the_axis 50"
  "stewart-vib-workspace fuzz::specs::fuzz_box_arbitrary_text 50"
  "stewart-vib-workspace fuzz::specs::fuzz_shard_specs 40"
  "stewart-vib-workspace fuzz::specs::fuzz_shards_tile_the_grid 10"
  "stewart-vib-workspace fuzz::specs::fuzz_slurm_array_variables 60"
  "stewart-vib-workspace fuzz::specs::fuzz_columns_lists 30"
  "stewart-vib-workspace fuzz::specs::fuzz_frame_names 30"
  "stewart-vib-workspace fuzz::platform::fuzz_platform_mutated_files 40"
  "stewart-vib-workspace fuzz::platform::fuzz_platform_valid_files_keep_their_values 30"
  "stewart-vib-workspace fuzz::platform::fuzz_platform_text 40"
  "stewart-sweep fuzz::args::fuzz_shard_argument 30"
  "stewart-sweep fuzz::args::fuzz_columns_argument 30"
  "stewart-sweep fuzz::args::fuzz_frame_argument 20"
  "stewart-sweep fuzz::args::fuzz_tol_argument 30"
  "stewart-sweep fuzz::args::fuzz_size_argument 30"
  "stewart-sweep fuzz::args::fuzz_plot_axis_value_and_where_arguments 40"
  "stewart-sweep fuzz::args::fuzz_pose_argument 40"
  "stewart-sweep fuzz::footer::fuzz_footer_keys 40"
  "stewart-sweep fuzz::damaged::fuzz_damaged_maps_through_summary_and_plot 40"
)

# the cases of one check of each test: its share of the total, counting its checks
checks() { case "$1" in *fuzz_shard_specs | *fuzz_columns_lists) echo 2 ;; *) echo 1 ;; esac; }
weights=0
for t in "${tests[@]}"; do
  set -- $t
  weights=$((weights + $3 * $(checks "$2")))
done

echo "==> building the tests (dev profile)"
cargo nextest run --locked -p stewart-vib-workspace -p stewart-sweep --no-run >/dev/null 2>&1 ||
  cargo nextest run --locked -p stewart-vib-workspace -p stewart-sweep --no-run

mkdir -p target/fuzz
printf '%-70s %10s %8s  %s\n' "test" "cases" "seconds" "result"
failed=0
all=0
start=$SECONDS
for t in "${tests[@]}"; do
  set -- $t
  package=$1 name=$2 weight=$3
  cases=$((total * weight / weights))
  log="target/fuzz/${name##*::}.log"
  t0=$SECONDS
  # both packages in every run, as in the build above: the same features, nothing rebuilt
  if PROPTEST_CASES=$cases PROPTEST_RNG_SEED=$seed cargo nextest run --locked -p stewart-vib-workspace -p stewart-sweep \
    -E "package($package) & test(=$name)" --success-output immediate --failure-output immediate --no-fail-fast >"$log" 2>&1; then
    result=passed
  else
    result=FAILED
    failed=1
  fi
  # the cases each check counted as it passed ("NAME: N cases passed (seed S)")
  ran=$({ grep -o '[0-9]* cases passed' "$log" || true; } | awk '{s += $1} END {print s + 0}')
  all=$((all + ran))
  printf '%-70s %10d %8d  %s\n' "$name" "$ran" "$((SECONDS - t0))" "$result"
done
echo "total: $all cases passed of $total, seed $seed, $((SECONDS - start)) s: $([ $failed = 0 ] && echo passed || echo FAILED)"
exit $failed
