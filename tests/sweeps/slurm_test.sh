#!/bin/sh
# The real Slurm test of `predyn sweep --slurm`: starts a single-node Slurm cluster on this machine
# (munged, slurmctld and slurmd of Debian's munge and slurm-wlm, as root, with a slurm.conf written
# here into a temporary folder), submits the 20-case pendulum sweep as a job array and its
# collection job, waits for them, runs the same sweep locally and checks that both cases.csv hold
# the same numbers (all columns but the timings). Tears the cluster down on any exit.
#
#   tests/sweeps/slurm_test.sh PREDYN SOURCE_DIR
#
# Exit 0 passed, 1 failed, 77 skipped (not root, Slurm or munge not installed, or the daemons
# cannot start here), with the reason on stderr.
set -u
PREDYN=$(realpath "$1")
SRC=$(realpath "$2")
SWEEP="$SRC/problems/sweeps/pendulum_duration.yaml"

skip() { echo "SKIPPED: $*" >&2; exit 77; }
fail() { echo "FAILED: $*" >&2; for f in "$T"/*.log; do echo "--- $f" >&2; tail -n 20 "$f" >&2; done; exit 1; }

[ "$(id -u)" -eq 0 ] || skip "the single-node cluster runs its daemons as root"
for p in munged slurmctld slurmd sbatch squeue sinfo scontrol; do
  command -v "$p" >/dev/null 2>&1 || skip "$p not found (scripts/setup installs slurm-wlm and munge)"
done

T=$(mktemp -d /tmp/predyn_slurm_test.XXXXXX)
cleanup() {
  for pidfile in "$T/slurmd.pid" "$T/slurmctld.pid" "$T/munged.pid"; do
    [ -s "$pidfile" ] && kill "$(cat "$pidfile")" 2>/dev/null
  done
  sleep 1
  for pidfile in "$T/slurmd.pid" "$T/slurmctld.pid" "$T/munged.pid"; do
    [ -s "$pidfile" ] && kill -9 "$(cat "$pidfile")" 2>/dev/null
  done
  rm -rf "$T"
}
trap cleanup EXIT INT TERM

HOST=$(hostname -s)
PORT=$((20000 + $$ % 20000))
mkdir -p "$T/state" "$T/spool" "$T/munge"
chmod 755 "$T/munge"

# munge: a fresh key, its own socket
dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 2>/dev/null
chmod 400 "$T/munge/munge.key"
munged --force --key-file="$T/munge/munge.key" --socket="$T/munge/munge.sock" --pid-file="$T/munged.pid" \
  --log-file="$T/munged.log" --seed-file="$T/munge/munged.seed" || skip "munged does not start here"

NODE=$(slurmd -C 2>/dev/null | head -n 1)
case "$NODE" in NodeName=*) ;; *) skip "slurmd -C gives no node description";; esac
cat > "$T/slurm.conf" <<CONF
ClusterName=predyntest
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
AuthType=auth/munge
AuthInfo=socket=$T/munge/munge.sock
CredType=cred/munge
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SlurmdParameters=config_overrides
$NODE State=UNKNOWN
PartitionName=test Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$T/slurm.conf"

slurmctld -c -i >"$T/slurmctld.out.log" 2>&1 || skip "slurmctld does not start here"
slurmd >"$T/slurmd.out.log" 2>&1 || skip "slurmd does not start here"
up=0
for i in $(seq 1 40); do
  state=$(sinfo -h -o %T 2>/dev/null | head -n 1)
  case "$state" in idle*|mixed*|alloc*) up=1; break;; esac
  sleep 0.5
done
[ "$up" -eq 1 ] || skip "the node did not come up (state '$state'; see $T/slurmd.log)"
echo "single-node Slurm up on $HOST: $(sinfo -h -o '%P %D %T %C')"

START=$(date +%s)
"$PREDYN" sweep "$SWEEP" --out "$T/on_slurm" --slurm --partition test --time 00:05:00 --no-plots || fail "submission"
# wait for the array and the collection job to leave the queue, and for cases.csv
done_=0
for i in $(seq 1 120); do
  if [ -z "$(squeue -h 2>/dev/null)" ] && [ -f "$T/on_slurm/cases.csv" ]; then done_=1; break; fi
  sleep 0.5
done
[ "$done_" -eq 1 ] || fail "the jobs did not finish in 60 s: $(squeue -h)"
echo "Slurm: 20 cases and the collection in $(( $(date +%s) - START )) s"
"$PREDYN" sweep --status "$T/on_slurm" || fail "status"

"$PREDYN" sweep "$SWEEP" --out "$T/local" --jobs 2 --no-plots --quiet >/dev/null || fail "the local sweep"

# the same numbers: every column but the timings
/usr/bin/python3 - "$T/on_slurm/cases.csv" "$T/local/cases.csv" <<'PY' || fail "the tables differ"
import csv, sys
def rows(p):
    with open(p, newline="") as f:
        return [{k: v for k, v in r.items() if k not in ("solve_time_s", "process_time_s")} for r in csv.DictReader(f)]
a, b = rows(sys.argv[1]), rows(sys.argv[2])
assert len(a) == 20 and len(b) == 20, (len(a), len(b))
for x, y in zip(a, b):
    assert x == y, (x, y)
assert all(r["status"] in ("solved", "failed") for r in a), [r["status"] for r in a]
print(f"cases.csv from Slurm and from the local run agree on {len(a)} cases x {len(a[0])} columns")
PY
echo "PASSED"
