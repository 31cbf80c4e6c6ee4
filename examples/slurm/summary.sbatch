#!/bin/bash
# The summary of the shards that map.sbatch wrote, once every task has finished well:
#
#   jid=$(sbatch --parsable examples/slurm/map.sbatch)
#   sbatch --dependency=afterok:$jid examples/slurm/summary.sbatch
#
# It first verifies the maps (`stewart-sweep verify`: every page's checksum, the footers, and
# that the shards cover the grid once; one line per file into verify-<job id>.txt): a damaged
# or truncated file stops the job (exit status 1) with those lines, naming the file and the
# column. Then it prints what a single sweep of the whole grid prints as its summary (without
# the timing line) into summary-<job id>.out (`stewart-sweep summary --json` gives it as JSON).
# Missing shards (a task that failed, when submitted with afterany instead of afterok),
# overlapping ones, or a file of another sweep in the folder: exit status 1 and a message
# naming the shards to rerun (--shard K/N) or the file. Settings: MAPS (default maps),
# STEWART_SWEEP (default stewart-sweep on PATH).
#SBATCH --job-name=hexapod-summary
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=summary-%j.out
set -euo pipefail

sweep=${STEWART_SWEEP:-stewart-sweep}
maps=${MAPS:-maps}
report="verify-${SLURM_JOB_ID:-local}.txt"
if ! "$sweep" verify "$maps" >"$report"; then
  cat "$report" >&2
  exit 1
fi
"$sweep" summary "$maps"
