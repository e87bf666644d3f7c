#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# `phdlab sweep submit` against a real Slurm (issue 14): starts a single-node cluster on localhost from
# Debian's packages (munged as user munge, slurmctld, slurmd; proctrack/linuxproc, task/none, no
# accounting; MaxArraySize 2, so the array is split), submits a six-point sweep whose point 3 diverges,
# waits for the arrays and the afterany collect job, checks that results.csv equals a local `sweep run`
# of the same file byte for byte (the failed point aside), resubmits and checks that only the failed point ran again. The daemons run in
# the foreground in a PID namespace of this script's, on their own socket, ports and state folder; on
# exit (a trap, whatever happens) the namespace's init is killed by its PID, and every process of the
# cluster with it.
#
#   bash tests/slurm/run.sh [path/to/phdlab]        (as root; skipped with a message otherwise)
set -euo pipefail

phdlab="$(realpath "${1:-$(dirname "$0")/../../build/bin/phdlab}")"
if [ "$(id -u)" -ne 0 ]; then
  echo "tests/slurm/run.sh: SKIPPED: starting munged, slurmctld and slurmd needs root (run it as root)"
  exit 0
fi
for tool in munged slurmctld slurmd sbatch squeue scontrol setpriv; do
  command -v "$tool" >/dev/null || { echo "tests/slurm/run.sh: FAILED: $tool is missing (bash setup.sh installs slurmctld slurmd slurm-client munge)"; exit 1; }
done
[ -x "$phdlab" ] || { echo "tests/slurm/run.sh: FAILED: no phdlab at $phdlab (build it first)"; exit 1; }

work="$(mktemp -d /tmp/phdlab-slurm.XXXXXX)"
chmod 755 "$work"
pids=()
cleanup() {
  local status=$?
  if [ -n "${SLURM_CONF:-}" ] && [ -f "$SLURM_CONF" ] && ((${#pids[@]})); then
    scancel --quiet --full --user=root 2>/dev/null || true
  fi
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill "${pids[i]}" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  if [ "$status" -ne 0 ]; then
    echo "tests/slurm/run.sh: FAILED (logs kept in $work)" >&2
    tail -n 20 "$work"/log/*.log >&2 2>/dev/null || true
  else
    rm -rf "$work"
  fi
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM HUP
fail() { echo "tests/slurm/run.sh: FAILED: $*" >&2; exit 1; }

# munged: its own key, socket and files, as user munge.
mkdir -p "$work/munge" "$work/log" "$work/state/ctld" "$work/state/d" "$work/etc"
mungekey --create --keyfile="$work/munge/munge.key" 2>/dev/null || dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chown -R munge:munge "$work/munge"
chmod 755 "$work/munge"
chmod 600 "$work/munge/munge.key"
export SLURM_CONF="$work/etc/slurm.conf"
cat >"$SLURM_CONF" <<EOF
ClusterName=phdlabtest
SlurmctldHost=localhost
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$work/state/ctld
SlurmdSpoolDir=$work/state/d
SlurmctldPidFile=$work/state/slurmctld.pid
SlurmdPidFile=$work/state/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MaxArraySize=2
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
# The daemons run in a PID namespace of their own: when the script ends, its init is killed (by PID, through
# unshare --kill-child) and with it every process of the cluster, slurmstepd and job steps included (they
# leave slurmd's process tree, so a kill of the daemons alone would let them outlive the script).
export work
unshare --pid --fork --mount-proc --kill-child=SIGKILL -- bash -c '
  setpriv --reuid=munge --regid=munge --clear-groups -- munged --foreground --force \
    --socket="$work/munge/munge.socket" --key-file="$work/munge/munge.key" --pid-file="$work/munge/munged.pid" \
    --seed-file="$work/munge/munged.seed" --log-file="$work/munge/munged.log" >"$work/log/munged.out" 2>&1 &
  for _ in $(seq 50); do [ -S "$work/munge/munge.socket" ] && break; sleep 0.1; done
  slurmctld -D -f "$SLURM_CONF" >"$work/log/slurmctld.out" 2>&1 &
  slurmd -D -N localhost -f "$SLURM_CONF" >"$work/log/slurmd.out" 2>&1 &
  wait' &
pids+=($!)
for _ in $(seq 150); do
  sinfo -h -o %t 2>/dev/null | grep -qx idle && break
  sleep 0.2
done
sinfo -h -o %t 2>/dev/null | grep -qx idle || fail "the node did not come up idle: $(sinfo 2>&1 | tail -1)"

# The sweep: six short rod points, point 3 diverges (k = 1e9).
cd "$work"
cat >sweep.toml <<'EOF'
kind = "sweep"
base = "rod_chirp"
[set.sim]
duration_s = 10.0
[set.robot]
tip_masses_kg = [0.66]
[set.controller.pd]
b = 0.4
[[axis]]
key = "controller.phd.k"
values = [10.0, 15.0, 20.0, 1e9, 30.0, 40.0]
EOF
set +e
"$phdlab" sweep run sweep.toml --out local --quiet >/dev/null 2>local.err
local_status=$?
set -e
[ "$local_status" -eq 3 ] || fail "local sweep: expected exit 3 (one failed point), got $local_status: $(cat local.err)"

# Waits until none of the given jobs is pending or running.
wait_jobs() {
  for _ in $(seq 450); do
    [ -z "$(squeue -h -j "$1" -o %i 2>/dev/null)" ] && return 0
    sleep 0.2
  done
  fail "jobs $1 still queued after 90 s: $(squeue 2>&1)"
}
submit() {
  "$phdlab" sweep submit sweep.toml --out cluster --runs-per-task 2 --max-parallel 2 --partition debug --time 5 >"$1" 2>&1 ||
    fail "sweep submit: $(cat "$1")"
  local ids
  ids="$(sed -n 's/^submitted \(array\|collect\) job \([0-9]*\).*/\2/p' "$1" | paste -sd,)"
  [ -n "$ids" ] || fail "no job ids in: $(cat "$1")"
  wait_jobs "$ids"
}

submit submit1.out
# MaxArraySize = 2 (task ids 0 and 1): the three tasks go in two arrays, the second with offset 2.
grep -q "submitted array job .* (tasks 0-1, offset 0)" submit1.out || fail "first submission: $(cat submit1.out)"
grep -q "submitted array job .* (tasks 0, offset 2)" submit1.out || fail "no split above MaxArraySize: $(cat submit1.out)"
[ -f cluster/results.csv ] || fail "the collect job wrote no results.csv: $(cat cluster/slurm/logs/collect-*.out 2>&1)"
ls cluster/slurm/logs/*_0.out cluster/slurm/logs/*_1.out >/dev/null || fail "no %A_%a logs in cluster/slurm/logs"
grep -q '^3,[0-9a-f]*,1e+09,failed,' cluster/results.csv || fail "point 3 not recorded as failed"
diff <(grep -v '^3,' local/results.csv) <(grep -v '^3,' cluster/results.csv) >/dev/null ||
  fail "results.csv of the cluster differs from the local sweep's"

# Submitting again runs only the task of the failed point, and in it only that point.
status_of() { cat cluster/runs/"$1"-*/status.json; }
before2="$(status_of 2)"
before4="$(status_of 4)"
before3="$(status_of 3)"
submit submit2.out
grep -q "1 of 6 points to run in 1 array tasks" submit2.out || fail "resubmission: $(cat submit2.out)"
grep -q "submitted array job .* (tasks 1, offset 0)" submit2.out || fail "resubmission: $(cat submit2.out)"
[ "$(status_of 2)" = "$before2" ] || fail "point 2 (complete, same task as 3) ran again"
[ "$(status_of 4)" = "$before4" ] || fail "point 4 ran again"
[ "$(status_of 3)" != "$before3" ] || fail "the failed point 3 did not run again"
diff <(grep -v '^3,' local/results.csv) <(grep -v '^3,' cluster/results.csv) >/dev/null ||
  fail "results.csv changed by the resubmission"
echo "tests/slurm/run.sh: OK (3 tasks x 2 points split over two arrays at MaxArraySize 2, afterany collect, results.csv = local sweep's, resubmission ran only point 3)"
