#!/usr/bin/env bash
# The Slurm example, run for real: a single-node Slurm on localhost runs
# examples/slurm/map.sbatch as a job array of 4 one-CPU tasks and examples/slurm/summary.sbatch
# as its dependent job (--dependency=afterok), then this script checks that
#   - every task and the summary job completed with exit status 0,
#   - the shards' rows, in shard order, are the rows of the same sweep unsharded, cell for cell
#     (a Rust test that reads both with the parquet crate: slurm::shards_are_the_whole_sweep),
#   - the summary job printed what the unsharded sweep prints as its summary, timing line aside,
#   - with one shard lost, the summary names it (--shard 3/4, exit status 1), and the rerun the
#     README gives (sbatch --array=3 --export=ALL,SHARD=3/4 …) writes the same file again.
#
# Needs root. Installs Debian's slurmctld, slurmd, slurm-client and munge (Slurm 22.05) and
# iproute2 when missing. Everything else lives in a temporary folder: munge's key and socket,
# slurm.conf, the daemons' state, spool and logs, the jobs' files. The daemons (munged,
# slurmctld, slurmd) run in the foreground as children of this script, in a network namespace
# of their own where the kernel allows one (only a loopback interface: nothing outside this
# script can reach them, and their ports cannot clash with another Slurm), otherwise on
# 127.0.0.1 with the ports checked free. On exit, however it exits, the jobs are cancelled and
# exactly the daemons it started are stopped, by PID; it checks that nothing is left running.
#
# Usage: scripts/slurm-test.sh   (builds the binary and the tests as scripts/test.sh does, so
# after scripts/test.sh's Rust step nothing is rebuilt). SLURM_TEST_KEEP=1 keeps the folder.
set -euo pipefail
self=$(realpath "$0")
cd "$(dirname "$0")/.."
root=$(pwd)
export CARGO_INCREMENTAL="${CARGO_INCREMENTAL:-0}" # as scripts/test.sh: the same build, not a second one

export SLURM_TEST_STARTED="${SLURM_TEST_STARTED:-$EPOCHREALTIME}"
started=$SLURM_TEST_STARTED
elapsed() { awk -v a="$started" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.1f s", b - a }'; }
say() { printf 'slurm-test: %s (%s)\n' "$*" "$(elapsed)"; }
die() { printf 'slurm-test: FAILED: %s\n' "$*" >&2; exit 1; }

[ "$(id -u)" = 0 ] || die "needs root (it installs and starts Slurm's daemons)"

# --- install (before entering the namespace: apt needs the network) -----------------------
if [ -z "${SLURM_TEST_NETNS:-}" ]; then
  # Debian's postinst scripts would start the daemons; policy-rc.d tells them not to
  [ -e /usr/sbin/policy-rc.d ] || { printf '#!/bin/sh\nexit 101\n' >/usr/sbin/policy-rc.d; chmod +x /usr/sbin/policy-rc.d; }
  missing=()
  for tool in slurmctld:slurmctld slurmd:slurmd sbatch:slurm-client munged:munge ip:iproute2; do
    command -v "${tool%%:*}" >/dev/null || missing+=("${tool#*:}")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    say "installing ${missing[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
  # the binary and the test that compares the rows, built before the network goes away
  say "building (cargo nextest --no-run, as scripts/test.sh's Rust step)"
  build_log=$(mktemp)
  cargo nextest run --workspace --exclude stewart-vib-py --exclude stewart-vib-x86-v4-check --locked --no-run >"$build_log" 2>&1 \
    || { cat "$build_log" >&2; rm -f "$build_log"; die "the build failed"; }
  rm -f "$build_log"
  if unshare --net true 2>/dev/null; then
    exec env SLURM_TEST_NETNS=1 unshare --net -- bash "$self" "$@"
  fi
  SLURM_TEST_NETNS=0
  say "no network namespace here (unshare --net failed): the daemons use this machine's network"
fi
if [ "$SLURM_TEST_NETNS" = 1 ]; then
  # The namespace has a loopback interface only, and it starts down. Slurm looks up the
  # address it listens on with AI_ADDRCONFIG, which glibc answers only when the machine has
  # an IPv4 address other than 127.0.0.1: a second loopback address is one.
  ip link set lo up
  ip addr add 127.0.0.2/8 dev lo
fi

bin="${CARGO_TARGET_DIR:-$root/target}/debug/stewart-sweep"
[ -x "$bin" ] || die "no $bin after the build"

# --- the folder and the daemons ------------------------------------------------------------
work=$(mktemp -d "${TMPDIR:-/tmp}/slurm-test.XXXXXX")
chmod 755 "$work" # munged runs as user munge: every folder above its own must be traversable
export SLURM_CONF="$work/slurm.conf" # every Slurm command reads it (sbatch, squeue, scontrol)
ctld_port=6817
d_port=6818
pids=() # "name:pid" of each daemon started, in start order

# state PID: the process's state letter (R, S, Z, …), empty when there is no such process
state() { sed 's/.*) //' "/proc/$1/stat" 2>/dev/null | cut -c1; }
# running PID NAME: PID is a live process (not a zombie) whose command is NAME
running() { [ "$(cat "/proc/$1/comm" 2>/dev/null)" = "$2" ] && [ "$(state "$1")" != Z ]; }
gone() { ! running "$@"; }
# queue_empty [JOB]: squeue answers and lists no job (of JOB)
queue_empty() {
  local out
  out=$(squeue -h ${1:+-j "$1"} -o %i) && [ -z "$out" ]
}
no_step_sockets() { ! compgen -G "$work/spool/localhost_*" >/dev/null; }
# wait_for SECONDS CMD...: poll CMD every 0.2 s until it succeeds (output discarded)
wait_for() {
  local end=$((SECONDS + $1))
  shift
  until "$@" >/dev/null 2>&1; do
    [ "$SECONDS" -lt "$end" ] || return 1
    sleep 0.2
  done
}
port_busy() { (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
logs() { tail -n 20 "$work"/log/*.log "$work"/run/*.out 2>/dev/null >&2 || true; }

stop() {
  local status=$? entry name pid ids
  trap - EXIT INT TERM
  set +e
  # a job still running when slurmd stops leaves its slurmstepd behind: cancel every job
  # first and wait for the queue to empty and the step sockets to go
  if [ ${#pids[@]} -ge 2 ] && running "${pids[1]#*:}" slurmctld; then
    ids=$(squeue -h -o %A 2>/dev/null | sort -u | tr '\n' ' ')
    if [ -n "${ids// /}" ]; then
      scancel $ids 2>/dev/null
      wait_for 30 queue_empty || echo "slurm-test: jobs still listed: $ids" >&2
    fi
    wait_for 15 no_step_sockets || echo "slurm-test: a slurmstepd socket is still in $work/spool" >&2
  fi
  # the daemons, last started first, by the PIDs recorded (and their names, so that a reused
  # PID is never hit)
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    name=${pids[i]%%:*} pid=${pids[i]#*:}
    if running "$pid" "$name"; then
      kill -TERM "$pid"
      wait_for 10 gone "$pid" "$name" || kill -KILL "$pid"
    fi
    wait "$pid" 2>/dev/null
  done
  # nothing of ours left: in our own network namespace, no process but this shell and its
  # subshells; otherwise no live slurm or munge process
  if [ "$SLURM_TEST_NETNS" = 1 ]; then
    local ours p comm left=""
    ours=$(readlink /proc/$$/ns/net)
    for p in /proc/[0-9]*; do
      p=${p#/proc/}
      # (the command substitutions here are gone before their PIDs could be looked at)
      [ "$p" != $$ ] && [ "$(readlink "/proc/$p/ns/net" 2>/dev/null)" = "$ours" ] || continue
      comm=$(cat "/proc/$p/comm" 2>/dev/null) && [ "$(state "$p")" != Z ] && left+=" $p ($comm)"
    done
    [ -z "$left" ] || { echo "slurm-test: still running in its network namespace:$left" >&2; status=1; }
  else
    for entry in "${pids[@]}"; do
      running "${entry#*:}" "${entry%%:*}" && { echo "slurm-test: ${entry%%:*} (PID ${entry#*:}) still running" >&2; status=1; }
    done
  fi
  if [ "$status" = 0 ] && [ -z "${SLURM_TEST_KEEP:-}" ]; then
    rm -rf "$work"
  else
    echo "slurm-test: files kept in $work" >&2
  fi
  exit "$status"
}
trap stop EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

if [ "$SLURM_TEST_NETNS" = 0 ]; then
  for p in $ctld_port $d_port; do
    port_busy "$p" && die "port $p is in use (another Slurm?)"
  done
fi
mkdir -p "$work"/{state,spool,log,run}

# munged of its own: its key and socket in the folder (it refuses a socket folder that is
# not mode 0755 and owned by munge)
m="$work/munge"
install -d -o munge -g munge -m 0755 "$m"
setpriv --reuid=munge --regid=munge --init-groups mungekey --create --keyfile="$m/munge.key"
# -F: in the foreground, so $! is munged itself (setpriv execs it)
setpriv --reuid=munge --regid=munge --init-groups /usr/sbin/munged -F \
  --socket="$m/munge.sock" --key-file="$m/munge.key" --pid-file="$m/munged.pid" \
  --seed-file="$m/munged.seed" --log-file="$work/log/munged.log" >/dev/null 2>&1 &
pids+=("munged:$!")
wait_for 20 sh -c "munge -S '$m/munge.sock' -n | unmunge -S '$m/munge.sock'" || { logs; die "munged did not start"; }

# one node, localhost, with the CPUs slurmd finds
node=$(slurmd -C | head -n1 | sed 's/^NodeName=[^ ]*/NodeName=localhost NodeAddr=127.0.0.1/')
cat >"$SLURM_CONF" <<EOF
ClusterName=stewart-test
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$m/munge.sock
MpiDefault=none
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
# a wave of tasks in about 1 s instead of 3
SchedulerParameters=batch_sched_delay=0
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
# finished jobs stay listed (scontrol show job) for 10 minutes: there is no accounting
MinJobAge=600
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
$node
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
# -D: in the foreground, so $! is the daemon; -c: a clean state
/usr/sbin/slurmctld -D -c >/dev/null 2>&1 &
pids+=("slurmctld:$!")
wait_for 30 scontrol ping || { logs; die "slurmctld does not answer scontrol ping"; }
/usr/sbin/slurmd -D -N localhost >/dev/null 2>&1 &
pids+=("slurmd:$!")
wait_for 60 sh -c '[ "$(sinfo -h -n localhost -o %T)" = idle ]' || { logs; die "node localhost is not idle: $(sinfo -h -o '%T %E')"; }
for entry in "${pids[@]}"; do
  running "${entry#*:}" "${entry%%:*}" || { logs; die "${entry%%:*} died"; }
done
say "Slurm $(sinfo -V | cut -d' ' -f2) up on localhost ($(sinfo -h -o %c) CPUs)"

# --- the example's two jobs, as the README submits them ------------------------------------
# a small grid with unreachable poses (z = 0.9 m is beyond the stroke), a platform file
export GRID="x=-0.1:0.1:21,y=-0.1:0.1:21,z=0.55:0.9:4"
export PLATFORM="$root/examples/hydraulic-6-6.toml"
export MAPS=maps
unset STEWART_SWEEP SHARD # the scripts' other settings: their defaults
export PATH="$(dirname "$bin"):$PATH" # stewart-sweep on PATH, as the scripts expect
cd "$work/run"
array=$(sbatch --parsable --array=1-4 --cpus-per-task=1 "$root/examples/slurm/map.sbatch")
summary=$(sbatch --parsable --dependency=afterok:"$array" "$root/examples/slurm/summary.sbatch")
say "submitted the array job $array (4 tasks) and the summary job $summary after it"

# wait_done JOB: until squeue lists no task of JOB (and answers: a failed query is not "done")
wait_done() { wait_for 120 queue_empty "$1" || { squeue >&2; logs; die "job $1 not done after 120 s"; }; }
# ok_count JOB: its tasks that completed with exit status 0
ok_count() { scontrol -o show job "$1" | grep -c 'JobState=COMPLETED .*ExitCode=0:0' || true; }
wait_done "$array"
[ "$(ok_count "$array")" = 4 ] || { scontrol -o show job "$array" >&2; logs; die "not every task of $array completed with exit status 0"; }
wait_done "$summary"
say "both jobs done"
[ "$(ok_count "$summary")" = 1 ] || { scontrol -o show job "$summary" >&2; logs; die "the summary job $summary did not complete with exit status 0"; }
for k in 1 2 3 4; do
  [ -s "maps/shard-$k.parquet" ] || die "no maps/shard-$k.parquet"
  [ ! -s "slurm-${array}_$k.out" ] || { cat "slurm-${array}_$k.out" >&2; die "task $k printed something"; }
done

# --- the same sweep unsharded, here --------------------------------------------------------
stewart-sweep --platform "$PLATFORM" --grid "$GRID" --threads 1 --out whole.parquet 2>whole.err
tail -n 2 whole.err | head -n 1 | grep -q ' poses/s$' || die "no timing line where expected in $(cat whole.err)"
head -n -2 whole.err >want.txt
[ -s want.txt ] || die "the unsharded sweep printed no summary"
diff -u want.txt "summary-$summary.out" >&2 || die "the summary job's output is not the unsharded sweep's summary"
say "the summary job printed the unsharded sweep's summary ($(wc -l <want.txt) lines)"
# before it, the maps verified: one ok line per shard and one for the grid's coverage
[ "$(grep -c '^ok ' "verify-$summary.txt")" = 5 ] || { cat "verify-$summary.txt" >&2; die "the summary job did not verify the 4 shards"; }

# the rows, cell for cell, read by a Rust test (it knows where from these variables)
cd "$root"
STEWART_SLURM_MAPS="$work/run/maps" STEWART_SLURM_WHOLE="$work/run/whole.parquet" \
  cargo nextest run --workspace --exclude stewart-vib-py --exclude stewart-vib-x86-v4-check --locked --no-fail-fast --run-ignored only \
  -E 'test(=slurm::shards_are_the_whole_sweep)' >"$work/rows.log" 2>&1 \
  || { cat "$work/rows.log" >&2; die "the shards' rows are not the unsharded sweep's rows"; }
grep -q '1 test run: 1 passed' "$work/rows.log" || { cat "$work/rows.log" >&2; die "the rows' test did not run"; }
say "the 4 shards' rows are the unsharded sweep's rows"

# --- a lost shard: the summary names it, the README's rerun brings it back ---------------
cd "$work/run"
mv maps/shard-3.parquet lost-shard-3.parquet
if stewart-sweep summary maps >/dev/null 2>report.txt; then die "the summary of 3 of 4 shards succeeded"; fi
grep -q 'missing shard 3/4 (pose ids [0-9]*\.\.[0-9]*); rerun it with --shard 3/4$' report.txt \
  || { cat report.txt >&2; die "the summary did not name the missing shard 3/4"; }
rerun=$(sbatch --parsable --array=3 --cpus-per-task=1 --export=ALL,SHARD=3/4 "$root/examples/slurm/map.sbatch")
again=$(sbatch --parsable --dependency=afterok:"$rerun" "$root/examples/slurm/summary.sbatch")
wait_done "$rerun"
[ "$(ok_count "$rerun")" = 1 ] || { scontrol -o show job "$rerun" >&2; logs; die "the rerun of shard 3/4 failed"; }
wait_done "$again"
[ "$(ok_count "$again")" = 1 ] || { scontrol -o show job "$again" >&2; logs; die "the summary after the rerun failed"; }
cmp -s lost-shard-3.parquet maps/shard-3.parquet || die "the rerun shard 3/4 differs from the array's"
diff -u want.txt "summary-$again.out" >&2 || die "the summary after the rerun is not the unsharded sweep's"
say "a lost shard is named (--shard 3/4), and rerun as the README says it is the same file"
say "passed"
