#!/usr/bin/env bash
# A real Slurm on this one machine: tests/slurm/small.toml split over a 4-task array job
# (studies/cluster/overnight.sbatch, the script users submit), merged by studies/cluster/merge.sbatch
# (submitted with --dependency=afterok), and the merged tables compared byte for byte (SHA-256) with a
# one-machine run of the same study.
#
#   tests/slurm/run.sh [WHIPPLE]     (default: target/debug/whipple, built first; needs root)
#
# It installs slurmctld, slurmd, slurm-client and munge from Debian when sbatch is missing, starts
# munged, slurmctld and slurmd by hand on loopback (no systemd) with every file (config, sockets, pid
# files, logs, state, spool) in a temporary folder, and stops them by their PIDs on exit. Steps and
# measurements: ../shared/notes/slurm-single-node.md.
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
say() { echo "tests/slurm: $*" >&2; }
fail() { say "FAILED: $*"; exit 1; }
start=$SECONDS

[ "$(id -u)" = 0 ] || fail "needs root (it installs Debian packages and starts munged, slurmctld and slurmd)"

# --- the binary -------------------------------------------------------------------------------------
if [ $# -ge 1 ]; then
  whipple=$1
else
  whipple=$root/target/debug/whipple
  (cd "$root" && cargo build --locked --quiet) || fail "cargo build failed"
fi
[ -x "$whipple" ] || fail "no whipple binary at $whipple"
whipple=$(realpath "$whipple")

# --- Slurm and munge from Debian ---------------------------------------------------------------------
if ! command -v sbatch >/dev/null; then
  command -v apt-get >/dev/null || fail "sbatch is missing and there is no apt-get to install it"
  say "installing slurmctld slurmd slurm-client munge"
  log=$(apt-get update -qq 2>&1) || fail "apt-get update failed: $log"
  log=$(DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    slurmctld slurmd slurm-client munge 2>&1) || fail "apt-get install failed: $log"
fi
for c in munged munge unmunge slurmctld slurmd sbatch squeue sinfo scontrol scancel; do
  command -v "$c" >/dev/null || fail "$c is missing after installing Slurm"
done
[ -r /etc/munge/munge.key ] || fail "/etc/munge/munge.key is missing (the munge package makes it)"

# --- a temporary folder for everything ---------------------------------------------------------------
tmp=$(mktemp -d /tmp/whipple-slurm.XXXXXX) # not $TMPDIR: munged (user munge) must reach it
chmod 755 "$tmp" # munged runs as the user munge and must reach its folder below
s=$tmp/slurm
mkdir -p "$s/state" "$s/spool" "$s/log" "$tmp/munge" "$tmp/submit"
chown munge:munge "$tmp/munge"
chmod 755 "$tmp/munge" # munged wants its socket folder open to all (as /run/munge)
socket=$tmp/munge/munge.socket

pid_of() { [ -s "$1" ] && cat "$1" || true; }
stop() {
  local rc=$? pid f
  set +e
  trap '' PIPE # stderr may be a closed pipe: the daemons must still be stopped
  if [ -n "${SLURM_CONF:-}" ] && [ -s "$s/slurmctld.pid" ]; then
    # No job may outlive the test: cancel them and wait until the node has none.
    scancel --full --quiet --user=root 2>/dev/null
    for _ in $(seq 1 100); do
      [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.1
    done
  fi
  for f in "$s/slurmd.pid" "$s/slurmctld.pid" "$tmp/munge/munged.pid"; do
    pid=$(pid_of "$f")
    [ -n "$pid" ] || continue
    kill -TERM "$pid" 2>/dev/null
    for _ in $(seq 1 100); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
    if kill -0 "$pid" 2>/dev/null; then
      say "$(basename "$f" .pid) (pid $pid) did not stop on SIGTERM: killing it"
      kill -KILL "$pid" 2>/dev/null
      rc=1
    fi
  done
  rm -rf "$tmp"
  say "$([ "$rc" = 0 ] && echo passed || echo "failed (status $rc)") in $((SECONDS - start)) s"
  exit "$rc"
}
trap stop EXIT
trap 'exit 130' INT TERM HUP
trap 'exit 141' PIPE

logs() {
  local f
  for f in "$tmp"/submit/*.log "$s"/log/*.log; do
    [ -f "$f" ] || continue
    echo "----- $f" >&2
    tail -n 60 "$f" >&2
  done
}
die() {
  say "FAILED: $*"
  logs
  exit 1
}

# --- munged ------------------------------------------------------------------------------------------
runuser -u munge -- munged --socket="$socket" --pid-file="$tmp/munge/munged.pid" \
  --log-file="$tmp/munge/munged.log" --seed-file="$tmp/munge/munged.seed" ||
  die "munged did not start: $(cat "$tmp/munge/munged.log" 2>/dev/null)"
munge -S "$socket" -n | unmunge -S "$socket" >/dev/null || die "munge cannot make and check a credential"

# --- slurm.conf for this machine ---------------------------------------------------------------------
host=$(hostname -s)
node=$(slurmd -C | head -n 1) # NodeName=HOST CPUs=… Boards=… … RealMemory=…
[[ $node == "NodeName=$host "* ]] || die "slurmd -C printed '$node', not a NodeName line for $host"
cpus=$(sed -n 's/.* CPUs=\([0-9]*\).*/\1/p' <<<"$node")
# Two free TCP ports (a second copy of this test on the machine must not collide with this one).
ports=()
for p in $(shuf -i 20000-60000 -n 50); do
  ss -Htln "sport = :$p" | grep -q . || ports+=("$p")
  [ ${#ports[@]} = 2 ] && break
done
[ ${#ports[@]} = 2 ] || die "found no free TCP ports"
export SLURM_CONF=$s/slurm.conf
cat >"$SLURM_CONF" <<EOF
ClusterName=whipple-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SchedulerParameters=kill_invalid_depend,sched_min_interval=100000
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
SlurmctldPort=${ports[0]}
SlurmdPort=${ports[1]}
StateSaveLocation=$s/state
SlurmdSpoolDir=$s/spool
SlurmctldPidFile=$s/slurmctld.pid
SlurmdPidFile=$s/slurmd.pid
SlurmctldLogFile=$s/log/slurmctld.log
SlurmdLogFile=$s/log/slurmd.log
$node State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF

# --- slurmctld, slurmd -------------------------------------------------------------------------------
slurmctld -f "$SLURM_CONF" || die "slurmctld did not start"
slurmd -f "$SLURM_CONF" || die "slurmd did not start"
for i in $(seq 1 300); do
  state=$(sinfo -h -N -n "$host" -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  [ "$i" = 300 ] && die "the node is not idle after 30 s (sinfo: '$state')"
  sleep 0.1
done
say "Slurm $(sinfo -V | cut -d' ' -f2) up: node $host idle, $cpus CPUs ($((SECONDS - start)) s)"

# --- the array job and the merge, as users submit them -------------------------------------------------
study=$root/tests/slurm/small.toml
out=$tmp/cluster
t0=$SECONDS
cd "$tmp/submit" # the job logs land here, as in the folder users submit from
job=$(WHIPPLE=$whipple STUDY=$study OUT=$out SHARDS=4 sbatch --parsable \
  --array=0-3 --cpus-per-task=1 --time=00:05:00 "$root/studies/cluster/overnight.sbatch") ||
  die "sbatch of overnight.sbatch failed"
job=${job%%;*}
say "array job $job submitted (4 shards)"
merge=$(WHIPPLE=$whipple OUT=$out sbatch --parsable --dependency="afterok:$job" \
  --cpus-per-task=1 --time=00:05:00 "$root/studies/cluster/merge.sbatch") ||
  die "sbatch of merge.sbatch failed"
# One line per job: its id, state and exit code (scontrol keeps finished jobs for MinJobAge, 300 s).
jobs_state() {
  scontrol -o show job "$1" | awk '{
    for (i = 1; i <= NF; i++) { k = $i; sub(/=.*/, "", k); v[k] = substr($i, length(k) + 2) }
    print (v["ArrayTaskId"] != "" ? v["ArrayJobId"] "_" v["ArrayTaskId"] : v["JobId"]), v["JobState"], v["ExitCode"]
    delete v
  }'
}
for i in $(seq 1 1500); do # 5 minutes
  queue=$(squeue -h -j "$job,$merge" -o '%i %T %r' 2>/dev/null || true)
  [ -z "$queue" ] && break
  grep -q DependencyNeverSatisfied <<<"$queue" && die "an array task failed, the merge cannot start:
$(jobs_state "$job")"
  [ "$i" = 1500 ] && die "the jobs did not finish in 5 minutes:
$queue"
  sleep 0.2
done
states=$(jobs_state "$job"; jobs_state "$merge")
[ "$(grep -c ' COMPLETED 0:0$' <<<"$states")" = 5 ] || die "not every job completed with status 0:
$states"
cd "$root"
say "array job $job and merge job $merge done in $((SECONDS - t0)) s"
n=$(ls "$tmp"/submit/overnight-"$job"_*.log 2>/dev/null | wc -l)
[ "$n" = 4 ] || die "expected 4 array-task logs, found $n"
[ -f "$out/manifest.json" ] || die "the merge wrote no $out/manifest.json"

# --- one machine, and the comparison -----------------------------------------------------------------
"$whipple" run "$study" --out "$tmp/one" --quiet || die "the one-machine run failed"
tables=()
for f in "$tmp"/one/designs.* "$tmp"/one/eigenvalues.*; do
  [ -f "$f" ] && tables+=("$(basename "$f")")
done
[ ${#tables[@]} = 3 ] || die "expected designs.arrow, .csv and .parquet from the one-machine run, got: ${tables[*]}"
bad=0
for t in "${tables[@]}"; do
  one=$(sha256sum <"$tmp/one/$t" | cut -d' ' -f1)
  [ -f "$out/$t" ] || { say "merged folder has no $t"; bad=1; continue; }
  merged=$(sha256sum <"$out/$t" | cut -d' ' -f1)
  if [ "$one" = "$merged" ]; then
    say "$t: $one, identical"
  else
    say "$t differs: one machine $one, merged $merged"
    bad=1
  fi
done
for f in "$out"/designs.* "$out"/eigenvalues.*; do
  [ -f "$f" ] && ! [ -f "$tmp/one/$(basename "$f")" ] && { say "merged folder has $(basename "$f"), one machine has not"; bad=1; }
done
[ "$bad" = 0 ] || die "the merged tables differ from the one-machine run"
