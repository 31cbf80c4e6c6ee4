#!/usr/bin/env bash
# The performance benchmark of stewart-sweep against the numpy baseline (docs/PERFORMANCE.md).
#
# One run: builds the release CLI (fat LTO, what users run), makes or reuses the Python venv
# target/venv (numpy, pyarrow, threadpoolctl), then on one grid of ~10^7 poses times
#   stewart-sweep (2 threads, Parquet), the same with --compression lz4, snappy and none,
#   (1 thread, Parquet), (2 threads, CSV to a file)
#   and benches/numpy_baseline.py (vectorised numpy, compute only); then the non-proportional
#   case (unequal leg dampers) against numpy's batched eigvals of the 12×12 state matrices,
# measures peak RSS at 10^5 and 10^7 poses with /usr/bin/time -v, times the kernel alone on one
# thread (benches/kernel_loop.rs: warm, warm with all columns, cold, full analysis), times
# --columns all against the default columns (2 threads, Parquet, 2e5 poses), and
# cross-checks the numpy baseline against the CLI's Parquet on a small grid with unreachable
# poses.
# Prints a Markdown table and writes it to target/bench/report.md. Takes ~5-8 minutes on
# 2 cores. Exits non-zero if the cross-check fails.
#
# Environment (all optional):
#   BENCH_GRID          the big grid        (default x=-0.1:0.1:251,y=-0.1:0.1:251,yaw=-10:10:160, 1.008e7 poses)
#   BENCH_SMALL_GRID    the 10^5-pose grid  (default x=-0.1:0.1:50,y=-0.1:0.1:50,yaw=-10:10:40)
#   BENCH_CHECK_GRID    the cross-check grid (default x=-0.3:0.3:21,y=-0.3:0.3:21,yaw=-30:30:21)
#   BENCH_NUMPY_SUBSET=1  run numpy on a 10^6-pose subset of the big grid instead of all of it
#                       (rates are per pose either way; the default, the same grid, takes
#                       ~1-2 minutes here)
#   BENCH_NUMPY_GRID    explicit grid for numpy (overrides BENCH_NUMPY_SUBSET)
#   BENCH_THREADS       threads of the main stewart-sweep run (default 2)
#   BENCH_GENERAL_GRID  the non-proportional grid (default x=-0.1:0.1:100,y=-0.1:0.1:100,z=0.55:0.65:100)
#   BENCH_LOADED_GRID   the loaded platform's grid (default x=-0.05:0.05:40,y=-0.05:0.05:40,z=0.58:0.62:5,roll=-5:5:5)
#   BENCH_MODES_GRID    the grid of the `--columns all` run against the default columns
#                       (default x=-0.1:0.1:100,y=-0.1:0.1:100,z=0.55:0.65:20, 2e5 poses)
set -euo pipefail
cd "$(dirname "$0")/.."

out=target/bench
mkdir -p "$out"
log="$out/log.txt"
: >"$log"

grid=${BENCH_GRID:-x=-0.1:0.1:251,y=-0.1:0.1:251,yaw=-10:10:160}
small_grid=${BENCH_SMALL_GRID:-x=-0.1:0.1:50,y=-0.1:0.1:50,yaw=-10:10:40}
check_grid=${BENCH_CHECK_GRID:-x=-0.3:0.3:21,y=-0.3:0.3:21,yaw=-30:30:21}
subset_grid="x=-0.1:0.1:251,y=-0.1:0.1:251,yaw=-10:10:16"
if [ -n "${BENCH_NUMPY_GRID:-}" ]; then
  numpy_grid=$BENCH_NUMPY_GRID
elif [ "${BENCH_NUMPY_SUBSET:-0}" = 1 ]; then
  numpy_grid=$subset_grid
else
  numpy_grid=$grid
fi
threads=${BENCH_THREADS:-2}
modes_grid=${BENCH_MODES_GRID:-x=-0.1:0.1:100,y=-0.1:0.1:100,z=0.55:0.65:20}

step() { printf '==> %s\n' "$*" >&2; printf '==> %s\n' "$*" >>"$log"; }

# --- (a) build -------------------------------------------------------------------------
step "cargo build --release -p stewart-sweep"
cargo build --release --locked -p stewart-sweep 2>>"$log"
bin=target/release/stewart-sweep

step "cargo build --release -p stewart-vib-workspace --example kernel_loop"
cargo build --release --locked -p stewart-vib-workspace --example kernel_loop 2>>"$log"
kernel_bin=target/release/examples/kernel_loop

# --- (b) venv --------------------------------------------------------------------------
step "Python venv target/venv"
venv=target/venv
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
py="$venv/bin/python"
if ! "$py" -c 'import numpy, pyarrow, threadpoolctl' 2>/dev/null; then
  "$py" -m pip install --quiet numpy pyarrow threadpoolctl >>"$log" 2>&1
fi
# Some processors get OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE set machine-wide; they slow a
# current numpy's OpenBLAS, so the baseline runs with both unset.
pynum=(env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE "$py")

# --- /usr/bin/time for peak RSS --------------------------------------------------------
if [ ! -x /usr/bin/time ] && command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
  step "apt-get install time (for peak RSS)"
  { apt-get update && apt-get install -y time; } >>"$log" 2>&1 || true
fi
have_time=0
[ -x /usr/bin/time ] && have_time=1

poses() {
  "$py" -c 'import math, sys; sys.path.insert(0, "benches"); import numpy_baseline as nb
print(math.prod(len(t) for t in nb.parse_grid(sys.argv[1])))' "$1"
}

# run NAME CMD...: wall-clock seconds into $wall, peak RSS (MiB) into $rss, CPU use (% of one
# core, user + system) into $cpu; the command's output goes to the log
run() {
  local name=$1
  shift
  local tf="$out/time-$name.txt" t0 t1
  printf -- '--- %s: %s\n' "$name" "$*" >>"$log"
  t0=$(date +%s.%N)
  if [ "$have_time" = 1 ]; then
    /usr/bin/time -v -o "$tf" "$@" >>"$log" 2>&1
  else
    "$@" >>"$log" 2>&1
  fi
  t1=$(date +%s.%N)
  wall=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }')
  if [ "$have_time" = 1 ]; then
    rss=$(awk -F': ' '/Maximum resident set size/ { printf "%.0f", $2 / 1024 }' "$tf")
    cpu=$(awk -F': ' '/Percent of CPU/ { print $2 }' "$tf")
    rm -f "$tf"
  else
    rss="n/a" cpu="n/a"
  fi
  printf -- '--- %s: %s s, peak RSS %s MiB, CPU %s\n' "$name" "$wall" "$rss" "$cpu" >>"$log"
}

rate() { awk -v n="$1" -v t="$2" 'BEGIN { printf "%.0f", n / t }'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", a / b }'; }
sci() { awk -v n="$1" 'BEGIN { printf "%.3g", n }'; }
mib() { awk -v b="$(stat -c %s "$1")" 'BEGIN { printf "%.1f MiB", b / 1048576 }'; }

n_big=$(poses "$grid")
n_small=$(poses "$small_grid")
n_numpy=$(poses "$numpy_grid")
n_check=$(poses "$check_grid")
n_modes=$(poses "$modes_grid")
rows=()
# row LABEL POSES WALL RATE RSS OUTPUT (CPU from the last run)
row() { rows+=("| $1 | $2 | $3 | $4 | $5 | $cpu | $6 |"); }
load_start=$(cut -d' ' -f1-3 /proc/loadavg)

# --- (c, d, f) stewart-sweep on the big grid -------------------------------------------
sweep=("$bin" --quiet --max-poses "$((n_big + 1))")
step "stewart-sweep, $threads threads, Parquet, $(sci "$n_big") poses"
run sweep-parquet "${sweep[@]}" --grid "$grid" --threads "$threads" --out "$out/map.parquet"
r_par=$(rate "$n_big" "$wall")
row "stewart-sweep, $threads threads, Parquet" "$n_big" "$wall" "$r_par" "$rss" "$(mib "$out/map.parquet")"
rss_big=$rss
size_zstd=$(stat -c %s "$out/map.parquet")
wall_zstd=$wall
rm -f "$out/map.parquet"

# --compression: each codec on the same grid and threads, against the zstd run above
codec_rows=()
for codec in lz4 snappy none; do
  step "stewart-sweep, $threads threads, Parquet --compression $codec, $(sci "$n_big") poses"
  run "sweep-$codec" "${sweep[@]}" --grid "$grid" --threads "$threads" --compression "$codec" \
    --out "$out/map-$codec.parquet"
  row "stewart-sweep, $threads threads, Parquet --compression $codec" "$n_big" "$wall" "$(rate "$n_big" "$wall")" \
    "$rss" "$(mib "$out/map-$codec.parquet")"
  size=$(stat -c %s "$out/map-$codec.parquet")
  codec_rows+=("| --compression $codec / zstd: wall time, file size | $(ratio "$wall" "$wall_zstd") x, $(ratio "$size" "$size_zstd") x |")
  rm -f "$out/map-$codec.parquet"
done

step "stewart-sweep, 1 thread, Parquet, $(sci "$n_big") poses"
run sweep-1thread "${sweep[@]}" --grid "$grid" --threads 1 --out "$out/map1.parquet"
r_one=$(rate "$n_big" "$wall")
row "stewart-sweep, 1 thread, Parquet" "$n_big" "$wall" "$r_one" "$rss" "$(mib "$out/map1.parquet")"
rm -f "$out/map1.parquet"

step "stewart-sweep, $threads threads, CSV, $(sci "$n_big") poses"
run sweep-csv "${sweep[@]}" --grid "$grid" --threads "$threads" --out "$out/map.csv"
r_csv=$(rate "$n_big" "$wall")
row "stewart-sweep, $threads threads, CSV" "$n_big" "$wall" "$r_csv" "$rss" "$(mib "$out/map.csv")"
rm -f "$out/map.csv"

# --- (f) peak RSS at 10^5 poses (and its rate) ------------------------------------------
step "stewart-sweep, $threads threads, Parquet, $(sci "$n_small") poses"
run sweep-small "${sweep[@]}" --grid "$small_grid" --threads "$threads" --out "$out/small.parquet"
rss_small=$rss
timing="one run"
if command -v hyperfine >/dev/null 2>&1; then
  hyperfine --warmup 1 --runs 5 --export-json "$out/hyperfine-small.json" \
    "$bin --quiet --grid '$small_grid' --threads $threads --out $out/small.parquet" >>"$log" 2>&1
  wall=$("$py" -c 'import json, sys; print("%.3f" % json.load(open(sys.argv[1]))["results"][0]["mean"])' \
    "$out/hyperfine-small.json")
  timing="mean of 5, hyperfine"
fi
row "stewart-sweep, $threads threads, Parquet ($timing)" "$n_small" "$wall" "$(rate "$n_small" "$wall")" \
  "$rss_small" "$(mib "$out/small.parquet")"
rm -f "$out/small.parquet"

# --- the mode columns (all six modes on the fast kernel) against the default columns ----------
step "stewart-sweep, $threads threads, default columns and --columns all, $(sci "$n_modes") poses"
run sweep-default "${sweep[@]}" --grid "$modes_grid" --threads "$threads" --out "$out/default.parquet"
r_default=$(rate "$n_modes" "$wall")
row "stewart-sweep, $threads threads, Parquet, default columns (\`$modes_grid\`)" "$n_modes" "$wall" \
  "$r_default" "$rss" "$(mib "$out/default.parquet")"
run sweep-all "${sweep[@]}" --grid "$modes_grid" --threads "$threads" --columns all --out "$out/all.parquet"
r_all=$(rate "$n_modes" "$wall")
row "stewart-sweep, $threads threads, Parquet, \`--columns all\` (the same grid)" "$n_modes" "$wall" "$r_all" \
  "$rss" "$(mib "$out/all.parquet")"
rm -f "$out/default.parquet" "$out/all.parquet"

# --- the kernel alone, one thread: best of 3 runs of each mode ------------------------------
kernel_grid="x=-0.1:0.1:100,y=-0.1:0.1:100,yaw=-10:10:50"
# kernel MODE: the best poses/s of three runs into $kernel_rate
kernel() {
  local best=0 r i
  for i in 1 2 3; do
    r=$("$kernel_bin" "$kernel_grid" "$1" | tee -a "$log" | awk '/poses\/s/ { print $(NF - 1) }')
    best=$(awk -v a="$best" -v b="$r" 'BEGIN { print (b > a) ? b : a }')
  done
  kernel_rate=$best
}
us() { awk -v r="$1" 'BEGIN { printf "%.2f", 1e6 / r }'; }
step "kernel alone (benches/kernel_loop.rs), 1 thread, 5e5 poses"
kernel fast
k_warm=$kernel_rate
kernel modes
k_modes=$kernel_rate
kernel cold
k_cold=$kernel_rate
kernel poses
k_poses=$kernel_rate
kernel full
k_full=$kernel_rate

# --- (c) the numpy baseline ----------------------------------------------------------------
step "numpy baseline, $(sci "$n_numpy") poses"
run numpy "${pynum[@]}" benches/numpy_baseline.py --grid "$numpy_grid"
r_np=$(rate "$n_numpy" "$wall")
row "numpy baseline (compute only, results discarded)" "$n_numpy" "$wall" "$r_np" "$rss" "-"
np_config=$(grep -m1 '^numpy-config: numpy' "$log" | sed 's/^numpy-config: //')
rss_numpy=$rss

# --- (h) non-proportional damping: the general path against numpy's batched eigvals -------
# the embedded platform with unequal leg dampers (every default column from the 12 damped
# eigenvalues; min_eig and margin null); numpy: one batched np.linalg.eigvals of the 12×12
# first-order matrices per chunk, on the same grid
general_grid=${BENCH_GENERAL_GRID:-x=-0.1:0.1:100,y=-0.1:0.1:100,z=0.55:0.65:100}
dampers="8e4,9e4,8e4,9e4,8e4,9e4"
n_general=$(poses "$general_grid")
"$bin" init --out "$out/unequal.toml" 2>>"$log"
sed -i "s/^damping = .*/damping = [$dampers]/" "$out/unequal.toml"
grep -q "^damping = \[$dampers\]" "$out/unequal.toml"
step "stewart-sweep, non-proportional damping, $threads threads, Parquet, $(sci "$n_general") poses"
run sweep-general "${sweep[@]}" --platform "$out/unequal.toml" --grid "$general_grid" --threads "$threads" \
  --out "$out/general.parquet"
r_gen=$(rate "$n_general" "$wall")
row "stewart-sweep, non-proportional damping, $threads threads, Parquet" "$n_general" "$wall" "$r_gen" "$rss" \
  "$(mib "$out/general.parquet")"
rm -f "$out/general.parquet"
step "numpy baseline, non-proportional damping (batched eigvals), $(sci "$n_general") poses"
run numpy-general "${pynum[@]}" benches/numpy_baseline.py --grid "$general_grid" --damping "$dampers"
r_np_gen=$(rate "$n_general" "$wall")
row "numpy baseline, non-proportional damping (compute only)" "$n_general" "$wall" "$r_np_gen" "$rss" "-"
"$bin" --quiet --platform "$out/unequal.toml" --grid "$check_grid" --threads "$threads" \
  --out "$out/check-general.parquet" 2>>"$log"
general_ok=1
"${pynum[@]}" benches/numpy_baseline.py --grid "$check_grid" --damping "$dampers" \
  --check "$out/check-general.parquet" >"$out/check-general.txt" 2>&1 || general_ok=0
cat "$out/check-general.txt" >>"$log"
general_line=$(grep -m1 '^check:' "$out/check-general.txt" || echo "check: did not run (see $log)")
rm -f "$out/check-general.parquet"

# --- the loaded platform: examples/machine-tool.toml with its [load] against the same file
# without it (proportional damping: the closed form), on one grid
loaded_grid=${BENCH_LOADED_GRID:-x=-0.05:0.05:40,y=-0.05:0.05:40,z=0.58:0.62:5,roll=-5:5:5}
n_loaded=$(poses "$loaded_grid")
sed '/^\[load\]/,$d' examples/machine-tool.toml >"$out/machine-tool-unloaded.toml"
if grep -q '^\[load\]' "$out/machine-tool-unloaded.toml"; then echo "the [load] was not removed" >&2; exit 1; fi
step "stewart-sweep, examples/machine-tool.toml without its [load], $threads threads, $(sci "$n_loaded") poses"
run sweep-unloaded "${sweep[@]}" --platform "$out/machine-tool-unloaded.toml" --grid "$loaded_grid" \
  --threads "$threads" --out "$out/unloaded.parquet"
r_unloaded=$(rate "$n_loaded" "$wall")
row "stewart-sweep, machine-tool.toml without its \`[load]\`, $threads threads, Parquet" "$n_loaded" "$wall" \
  "$r_unloaded" "$rss" "$(mib "$out/unloaded.parquet")"
step "stewart-sweep, examples/machine-tool.toml with its [load], $threads threads, $(sci "$n_loaded") poses"
run sweep-loaded "${sweep[@]}" --platform examples/machine-tool.toml --grid "$loaded_grid" --threads "$threads" \
  --out "$out/loaded.parquet"
r_loaded=$(rate "$n_loaded" "$wall")
row "stewart-sweep, machine-tool.toml with its \`[load]\` (the load group too), $threads threads, Parquet" \
  "$n_loaded" "$wall" "$r_loaded" "$rss" "$(mib "$out/loaded.parquet")"
rm -f "$out/unloaded.parquet" "$out/loaded.parquet"

# --- (g) cross-check ---------------------------------------------------------------------
step "cross-check on $(sci "$n_check") poses"
"$bin" --quiet --grid "$check_grid" --threads "$threads" --out "$out/check.parquet" 2>>"$log"
check_ok=1
"${pynum[@]}" benches/numpy_baseline.py --grid "$check_grid" --check "$out/check.parquet" >"$out/check.txt" 2>&1 ||
  check_ok=0
cat "$out/check.txt" >>"$log"
check_line=$(grep -m1 '^check:' "$out/check.txt" || echo "check: did not run (see $log)")
rm -f "$out/check.parquet"
load_end=$(cut -d' ' -f1-3 /proc/loadavg)

# --- report --------------------------------------------------------------------------------
# the kernel's lane code must be inlined where pulp enables AVX2: an intrinsic left as a
# call means a closure or helper was compiled out of line (slow, and easy to miss)
if ! grep -qw avx2 /proc/cpuinfo; then
  simd="no AVX2 on this CPU: the scalar instance of the kernel"
elif ! command -v objdump >/dev/null; then
  simd="AVX2 (objdump not installed: inlining not checked)"
elif objdump -d --no-show-raw-insn "$bin" | grep -q 'call.*core_arch.*x86.*avx'; then
  simd="AVX2, but WARNING: AVX intrinsics are called out of line in $bin (the lane code is not inlined)"
else
  simd="AVX2, 4 lanes (intrinsics inlined: checked with objdump)"
fi
cpu=$(lscpu | awk -F': +' '/^Model name/ { print $2; exit }')
{
  echo "# stewart-sweep benchmark"
  echo
  echo "$(date -u '+%Y-%m-%d %H:%M UTC'), $(git rev-parse --short HEAD 2>/dev/null || echo '?')$(git diff --quiet 2>/dev/null || echo ' (dirty tree)')"
  echo
  echo "- CPU: $cpu, $(nproc) cores available; load average $load_start at start, $load_end at end"
  echo "- $(rustc --version); release profile (fat LTO, 1 codegen unit)"
  echo "- SIMD: $simd"
  echo "- $np_config; OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE unset for numpy"
  echo "- big grid \`$grid\`; numpy grid \`$numpy_grid\`"
  echo
  echo "| run | poses | wall s | poses/s | peak RSS MiB | CPU | output |"
  echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: |"
  printf '%s\n' "${rows[@]}"
  echo
  echo "| derived | value |"
  echo "| --- | ---: |"
  echo "| stewart-sweep ($threads threads, writing Parquet) / numpy (computing only) | $(ratio "$r_par" "$r_np") x |"
  echo "| stewart-sweep (1 thread) / numpy (one thread in practice) | $(ratio "$r_one" "$r_np") x |"
  echo "| stewart-sweep speed-up, $threads threads / 1 thread | $(ratio "$r_par" "$r_one") x |"
  echo "| CSV rate / Parquet rate | $(ratio "$r_csv" "$r_par") |"
  echo "| non-proportional: stewart-sweep ($threads threads, Parquet) / numpy batched eigvals | $(ratio "$r_gen" "$r_np_gen") x |"
  echo "| non-proportional rate / proportional rate, stewart-sweep | $(ratio "$r_gen" "$r_par") |"
  echo "| loaded rate / the same platform unloaded (machine-tool.toml, $(sci "$n_loaded") poses) | $(ratio "$r_loaded" "$r_unloaded") |"
  echo "| \`--columns all\` rate / default columns rate ($threads threads, $(sci "$n_modes") poses) | $(ratio "$r_all" "$r_default") |"
  printf '%s\n' "${codec_rows[@]}"
  echo "| kernel alone, 1 thread, warm-started along the grid (\`kernel_loop ... fast\`, best of 3) | $(us "$k_warm") µs/pose |"
  echo "| kernel alone, 1 thread, warm-started, all columns (all six modes too: \`kernel_loop ... modes\`, best of 3) | $(us "$k_modes") µs/pose |"
  echo "| kernel alone, 1 thread, each pose cold (\`kernel_loop ... cold\`, best of 3) | $(us "$k_cold") µs/pose |"
  echo "| the same poses cold, four at a time in SIMD lanes (\`kernel_loop ... poses\`, Python's \`evaluate\`, best of 3) | $(us "$k_poses") µs/pose |"
  echo "| full analysis, 1 thread (\`kernel_loop ... full\`, best of 3) | $(us "$k_full") µs/pose |"
  echo "| peak RSS, $(sci "$n_small") -> $(sci "$n_big") poses | $rss_small -> $rss_big MiB |"
  echo "| numpy peak RSS ($(sci "$n_numpy") poses, 65536-pose chunks) | $rss_numpy MiB |"
  echo
  echo "Cross-check ($(sci "$n_check") poses, \`$check_grid\`): $check_line"
  echo
  echo "Cross-check, non-proportional damping (δ = $dampers): $general_line"
} | tee "$out/report.md"
echo "(details: $log)" >&2

[ "$check_ok" = 1 ] && [[ $check_line == "check: PASS"* ]] && [ "$general_ok" = 1 ] &&
  [[ $general_line == "check: PASS"* ]]
