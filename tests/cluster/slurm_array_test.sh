#!/usr/bin/env bash
# The Slurm runbook for real: starts a single-node Slurm cluster on this
# machine (munged, slurmctld and slurmd in the foreground, with their own
# key, ports, state and logs under a temporary folder; no systemd), submits
# a 4-task job array of shards and the dependent finish job through
# scripts/slurm/submit.sh, waits for them (bounded), compares the result
# with a one-machine run byte for byte, and stops the daemons it started.
#
#   tests/cluster/slurm_array_test.sh LANDMESH_BINARY REPOSITORY
#
# Needs root (the daemons) and Debian's slurm-wlm and munge
# (scripts/install_deps.sh installs them). Exit 0 passed, 1 failed; 77
# skipped, only outside CI (with CI set, whatever keeps the cluster from
# coming up is a failure).
set -euo pipefail
landmesh=$(realpath "$1")
repo=$(realpath "$2")
start=$SECONDS

fail() {
  echo "slurm_array_test: FAIL: $*" >&2
  exit 1
}
skip_or_fail() {
  if [ -n "${CI:-}" ]; then fail "$*"; fi
  echo "slurm_array_test: SKIP: $*"
  exit 77
}

[ "$(id -u)" -eq 0 ] || skip_or_fail "needs root to start munged, slurmctld and slurmd"
for tool in munged mungekey slurmctld slurmd sbatch scontrol sinfo python3; do
  command -v "$tool" >/dev/null || skip_or_fail "$tool is missing (scripts/install_deps.sh installs slurm-wlm and munge)"
done

work=$(mktemp -d /tmp/landmesh-slurm.XXXXXX)
chmod 755 "$work"
daemons=()
dump_logs() {
  for f in "$work"/log/* "$work"/jobs/*.log; do
    [ -f "$f" ] || continue
    echo "---- $f (last lines)" >&2
    tail -n 15 "$f" >&2
  done
}
cleanup() {
  local rc=$?
  for pid in "${daemons[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${daemons[@]}"; do wait "$pid" 2>/dev/null || true; done
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ]; then dump_logs; fi
  rm -rf "$work"
  echo "slurm_array_test: $((SECONDS - start)) s"
}
trap cleanup EXIT

# Two free TCP ports for slurmctld and slurmd.
read -r ctld_port slurmd_port < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')

mkdir -p "$work"/{munge,state,spool,log,run}
chmod 700 "$work/munge"
mungekey --create --keyfile="$work/munge/munge.key" >/dev/null
munged --foreground --force --socket="$work/run/munge.socket" --key-file="$work/munge/munge.key" \
  --pid-file="$work/run/munged.pid" --log-file="$work/log/munged.log" --seed-file="$work/munge/munged.seed" \
  >"$work/log/munged.out" 2>&1 &
daemons+=($!)

host=$(hostname)
cat >"$work/slurm.conf" <<CONF
ClusterName=landmeshtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/run/munge.socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/run/slurmctld.pid
SlurmdPidFile=$work/run/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmdParameters=config_overrides
ReturnToService=2
MinJobAge=600
# 8 CPUs declared on a smaller machine, so that the 4 tasks (2 CPUs each) run at once.
NodeName=lmnode NodeHostname=$host NodeAddr=127.0.0.1 CPUs=8 RealMemory=8000 State=UNKNOWN
PartitionName=landmesh Nodes=lmnode Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"

for _ in $(seq 50); do [ -S "$work/run/munge.socket" ] && break; sleep 0.1; done
[ -S "$work/run/munge.socket" ] || fail "munged did not come up"
slurmctld -D -i -f "$SLURM_CONF" >"$work/log/slurmctld.out" 2>&1 &
daemons+=($!)
slurmd -D -N lmnode -f "$SLURM_CONF" >"$work/log/slurmd.out" 2>&1 &
daemons+=($!)
state=""
for _ in $(seq 100); do
  state=$(sinfo -h -n lmnode -o %T 2>/dev/null || true)
  [ "$state" = "idle" ] && break
  sleep 0.3
done
[ "$state" = "idle" ] || fail "the Slurm node did not come up (state '$state')"
echo "slurm_array_test: cluster up in $((SECONDS - start)) s"

# A synthetic scene, and its one-machine run.
"$landmesh" synth --out "$work/scene" --width 1100 --height 900 --seed 3 --holes 0.01 2>/dev/null
opts=(--dsm "$work/scene/dsm.tif" --ortho "$work/scene/ortho.tif" --tile-size 128 --overlap 4
  --formats vrml,obj,3dtiles)
"$landmesh" run "${opts[@]}" --out "$work/one/out" --quiet

# The runbook: one command submits the shards and the finish job.
mkdir -p "$work/jobs"
cd "$work/jobs"
submitted=$(LANDMESH="$landmesh" bash "$repo/scripts/slurm/submit.sh" 4 "${opts[@]}" --out "$work/cluster/out")
echo "slurm_array_test: $submitted"
array=$(sed -n 's/^shards: job \([0-9]*\).*/\1/p' <<<"$submitted")
finish=$(sed -n 's/.*finish: job \([0-9]*\)$/\1/p' <<<"$submitted")
[ -n "$array" ] && [ -n "$finish" ] || fail "submit.sh printed no job ids"

job_state() { scontrol show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -n 1; }
deadline=$((SECONDS + 180))
while :; do
  s=$(job_state "$finish")
  case "$s" in
    COMPLETED) break ;;
    FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | BOOT_FAIL | DEADLINE)
      cat "$work"/jobs/*.log >&2 || true
      fail "the finish job ended $s" ;;
  esac
  [ $SECONDS -lt $deadline ] || { squeue >&2 || true; fail "the jobs did not end within 180 s (finish: '$s')"; }
  sleep 1
done
tasks=$(scontrol show job "$array" | grep -c 'JobState=COMPLETED' || true)
[ "$tasks" -eq 4 ] || fail "$tasks of the 4 array tasks completed"

# The same bytes as one machine (report.json's run figures aside).
diff -r -q -x report.json -x .landmesh "$work/one/out" "$work/cluster/out" >&2 || fail "the cluster's files differ"
python3 - "$work/one/out/report.json" "$work/cluster/out/report.json" <<'PY' || fail "report.json differs"
import json, sys
def figures(path):
    r = json.load(open(path))
    for k in ("command", "seconds", "peak_rss_mb", "shards"):
        r.pop(k, None)
    for k in ("threads", "dense_tiles"):
        r["options"].pop(k)
    for k in ("max_waiting_for_neighbours", "max_waiting_mb", "spilled"):
        r["tiles"].pop(k)
    for level in r.get("lod_levels", []):
        level.pop("thread_seconds")
    return r
one, cluster = figures(sys.argv[1]), figures(sys.argv[2])
shards = json.load(open(sys.argv[2]))["shards"]
assert one == cluster, [k for k in one if one[k] != cluster.get(k)]
assert len(shards) == 4 and all(s["host"] and s["seconds"] > 0 for s in shards), shards
print("slurm_array_test: %d tiles, the same bytes; shards: %s" % (
    one["tiles"]["count"], ", ".join("%d on %s in %.1f s" % (s["shard"], s["host"], s["seconds"]) for s in shards)))
PY
echo "slurm_array_test: passed"
