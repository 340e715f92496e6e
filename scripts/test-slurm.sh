#!/usr/bin/env bash
# The study through a real Slurm: installs Debian's slurm-wlm and munge if
# missing (their system services are not enabled or started), starts a private
# one-node cluster on localhost (its own slurm.conf, munge key and socket,
# state directories and free ports), runs the smoke study through
# `lookat study --slurm`, sends one array task USR1 mid-training, and checks
# that the task was requeued and that every summary equals a local run of the
# same study (wall times aside). Stops the daemons it started.
# Usage: scripts/test-slurm.sh [path/to/lookat]   (default: build/lookat)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
lookat="$(realpath "${1:-${LOOKAT_BUILD_DIR:-$root/build}/lookat}")"
[ -x "$lookat" ] || { echo "test-slurm: no lookat binary at $lookat; build first (scripts/build.sh)" >&2; exit 2; }

as_root=()
[ "$(id -u)" -eq 0 ] || as_root=(sudo)
missing=()
for pkg in slurm-wlm munge; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "test-slurm: installing ${missing[*]} (services left off)"
  # policy-rc.d 101: the packages' scripts may not start their services.
  printf '#!/bin/sh\nexit 101\n' | "${as_root[@]}" tee /usr/sbin/policy-rc.d >/dev/null
  "${as_root[@]}" chmod +x /usr/sbin/policy-rc.d
  trap '"${as_root[@]}" rm -f /usr/sbin/policy-rc.d' EXIT
  "${as_root[@]}" apt-get update -qq
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
  "${as_root[@]}" rm -f /usr/sbin/policy-rc.d
  trap - EXIT
fi

work="$(mktemp -d /tmp/lookat-slurm.XXXXXX)"
chmod 755 "$work"
mkdir -p "$work"/{state,spool,log}
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  sleep 1
  [ "${LOOKAT_KEEP_SLURM_DIR:-0}" = 1 ] || rm -rf "$work"
}
trap cleanup EXIT
fail() {
  echo "test-slurm: FAILED: $*" >&2
  tail -n 30 "$work"/log/*.log "$work"/slurm-study/slurm/logs/*.log 2>/dev/null >&2 || true
  exit 1
}

free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
user="$(id -un)"
dd if=/dev/urandom of="$work/munge.key" bs=1024 count=1 status=none
chmod 600 "$work/munge.key"
munged --force --socket="$work/munge.sock" --key-file="$work/munge.key" --log-file="$work/log/munged.log" \
  --pid-file="$work/munged.pid" --seed-file="$work/munged.seed"
pids+=("$(cat "$work/munged.pid")")
memory_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2 ))
cat > "$work/slurm.conf" <<CONF
ClusterName=lookat-test
SlurmctldHost=localhost
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
AuthInfo=socket=$work/munge.sock
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
ReturnToService=2
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmdSpoolDir=$work/spool
StateSaveLocation=$work/state
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
JobRequeue=1
MinJobAge=3600
NodeName=localhost CPUs=$(nproc) RealMemory=$memory_mb State=UNKNOWN
PartitionName=lookat Nodes=localhost Default=YES MaxTime=INFINITE State=UP OverSubscribe=YES
CONF
export SLURM_CONF="$work/slurm.conf"
slurmctld -c
for _ in $(seq 50); do [ -s "$work/slurmctld.pid" ] && break; sleep 0.2; done
pids+=("$(cat "$work/slurmctld.pid")")
slurmd -N localhost  # the node of slurm.conf, whatever this host is called
for _ in $(seq 50); do [ -s "$work/slurmd.pid" ] && break; sleep 0.2; done
pids+=("$(cat "$work/slurmd.pid")")
for _ in $(seq 60); do sinfo -h -o %t 2>/dev/null | grep -q idle && break; sleep 1; done
sinfo -h -o %t | grep -q idle || fail "the private cluster did not come up"
echo "test-slurm: private cluster up ($SLURM_CONF)"

# Training long enough (8 epochs of 150 steps) to be caught mid-way.
settings=(epochs=8 eval_every=8 "overrides=[obs=privileged,steps_per_epoch=150]")
local_out="$work/local-study" slurm_out="$work/slurm-study"
"$lookat" study --config smoke --out "$local_out" "${settings[@]}" > "$work/log/local.log" 2>&1 \
  || fail "the local study failed (see $work/log/local.log)"
echo "test-slurm: local study done"

"$lookat" study --config smoke --out "$slurm_out" "${settings[@]}" --slurm --cpus-per-cell 1 --max-parallel 2 \
  --time 00:30:00 > "$work/log/submit.log" 2>&1 || { cat "$work/log/submit.log"; fail "submission failed"; }
cells_job=$(awk '/^cells/ {print $2}' "$slurm_out/slurm/jobs.txt")
report_job=$(awk '/^report/ {print $2}' "$slurm_out/slurm/jobs.txt")
echo "test-slurm: submitted cells job $cells_job, report job $report_job"

# Array task 1 gets the time limit's warning once its training has an epoch.
metrics="$slurm_out/runs/pick_place_C/metrics.jsonl"
for _ in $(seq 600); do
  [ -s "$metrics" ] && break
  sleep 0.5
done
[ -s "$metrics" ] || fail "array task 1 did not start training"
scancel --signal=USR1 "${cells_job}_1"
echo "test-slurm: sent USR1 to array task ${cells_job}_1 after $(wc -l < "$metrics") epoch(s)"
requeued=0
for _ in $(seq 120); do
  restarts=$(scontrol show job "${cells_job}_1" 2>/dev/null | grep -o 'Restarts=[0-9]*' | cut -d= -f2 || true)
  if [ "${restarts:-0}" -ge 1 ]; then requeued=1; break; fi
  sleep 0.5
done
[ "$requeued" = 1 ] || fail "array task 1 was not requeued after USR1"
echo "test-slurm: array task 1 requeued (Slurm starts a requeued job after about two minutes)"

for _ in $(seq 1800); do
  [ -z "$(squeue -h -j "$cells_job,$report_job" 2>/dev/null)" ] && break
  sleep 1
done
[ -z "$(squeue -h -j "$cells_job,$report_job")" ] || fail "the jobs did not finish in 30 minutes"
state=$(scontrol show job "$report_job" | grep -o 'JobState=[A-Z]*' | cut -d= -f2)
[ "$state" = COMPLETED ] || fail "the report job ended $state"
grep -q "kept in .*interrupted.pt" "$slurm_out/logs/pick_place_C_train.log" \
  || fail "the signalled task's training did not keep its epoch in progress"

python3 - "$local_out" "$slurm_out" <<'PY' || fail "the Slurm study differs from the local one"
import json, pathlib, sys
local, slurm = map(pathlib.Path, sys.argv[1:])
timing = {"wall_s", "seconds", "rollouts_per_s", "elapsed_s", "commit"}
def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if k not in timing and not k.endswith("_s") and "path" not in k}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
files = sorted(p.relative_to(local) for p in local.glob("runs/*/eval/*/summary.json"))
assert files, "the local study has no summaries"
for f in files:
    a, b = strip(json.loads((local / f).read_text())), strip(json.loads((slurm / f).read_text()))
    assert a == b, f"{f}: {a} != {b}"
report = (slurm / "REPORT.md").read_text()
assert "Partial report" not in report, "the report job wrote a partial report"
print(f"test-slurm: {len(files)} summaries equal the local run's")
PY
restarts=$(scontrol show job "${cells_job}_1" | grep -o 'Restarts=[0-9]*' | cut -d= -f2)
echo "test-slurm: passed (array task 1 restarted $restarts time(s); report job COMPLETED)"
