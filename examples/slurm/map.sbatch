#!/bin/bash
# The map as a Slurm job array: each task sweeps its shard of the grid (--shard auto: task
# K of N sweeps shard K/N) into maps/shard-<task id>.parquet; no task writes anything but
# its own file, and a task that fails or is cancelled leaves none. Then summary.sbatch,
# submitted with --dependency=afterok:<this job's id>, prints the summary of all shards.
#
#   jid=$(sbatch --parsable examples/slurm/map.sbatch)
#   sbatch --dependency=afterok:$jid examples/slurm/summary.sbatch
#
# From the folder the maps should go to (the repository root will do); stewart-sweep on
# PATH, or STEWART_SWEEP=/path/to/stewart-sweep. Settings (exported to the tasks, as sbatch
# exports the submitting shell's environment): GRID, PLATFORM (a platform file; the
# embedded default platform when unset), MAPS (the folder, default maps). The array's size
# is the number of shards: --array=1-16 here, or on the command line (sbatch --array=1-64).
# Files are named by task id, so keep --array=1-N: task K is then shard K/N, and one missing
# shard K of N is rerun into its own file with (and the first submission's other options)
#   sbatch --array=K --export=ALL,SHARD=K/N examples/slurm/map.sbatch
#SBATCH --job-name=hexapod-map
#SBATCH --array=1-16
#SBATCH --cpus-per-task=8
#SBATCH --time=01:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail

sweep=${STEWART_SWEEP:-stewart-sweep}
grid=${GRID:-x=-0.15:0.15:301,y=-0.15:0.15:301,z=0.5:0.75:26,yaw=-10:10:21}
maps=${MAPS:-maps}
mkdir -p "$maps"
platform=()
if [ -n "${PLATFORM:-}" ]; then platform=(--platform "$PLATFORM"); fi

"$sweep" "${platform[@]}" --grid "$grid" --shard "${SHARD:-auto}" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet \
  --out "$maps/shard-${SLURM_ARRAY_TASK_ID}.parquet"
