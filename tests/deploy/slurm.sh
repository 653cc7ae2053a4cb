#!/usr/bin/env bash
# The Slurm job array of deploy/slurm/moorfarm-workers.sbatch, for real: a one-node
# Slurm cluster on this machine (munge, slurmctld, slurmd from Debian's slurm-wlm
# 22.05, its configuration in a temporary folder, the node declared with the cores and
# memory `slurmd -C` reads off the machine), a coordinator on loopback with a small
# campaign, and the sbatch script submitted unchanged as a two-task array.
#
#   tests/deploy/slurm.sh [COORDINATOR] [WORKER] [MOORSIM]    (default target/debug/…)
#
# Checks, each of which fails the script:
#   1. both array tasks start and lease cases;
#   2. `scancel` of task 0 mid-campaign loses nothing: its worker logs the shutdown,
#      its leases are released (or expire), and every case ends done exactly once —
#      one trace per case, each readable, each case finished by one worker;
#   3. task 1 ends by itself once nothing is left (`--exit-when-idle`): `squeue` shows
#      no job, and the job-completion log (what `sacct` reads where slurmdbd keeps
#      accounting) records task 0 CANCELLED and task 1 COMPLETED with exit code 0.
# Every daemon it started is stopped on exit. The run's files stay in $WORK_DIR when it
# is set (else a temporary folder, removed).
set -euo pipefail
cd "$(dirname "$0")/../.."
repo=$PWD
coordinator=$(realpath "${1:-target/debug/coordinator}")
worker=$(realpath "${2:-target/debug/worker}")
moorsim=$(realpath "${3:-target/debug/moorsim}")
for tool in munged mungekey slurmctld slurmd sbatch squeue scancel scontrol sinfo; do
    command -v "$tool" >/dev/null || {
        echo "slurm test: $tool not found (Debian: apt-get install slurmctld slurmd slurm-client munge)" >&2
        exit 1
    }
done

# The campaign: 3³ grid + 13 LHS cases of 600 s on the coarse hull (≈ 0.5 s each on
# one core), long enough that task 0 is cancelled with most of the campaign ahead.
GRID_LEVELS=3
LHS_CASES=13
DURATION_S=600
CASES=$((GRID_LEVELS ** 3 + LHS_CASES))
# Seconds to wait for the cluster, for the first cases, and for the whole campaign.
CLUSTER_WAIT_S=60
START_WAIT_S=120
CAMPAIGN_WAIT_S=600
# Seconds an idle worker may take to notice that nothing is left and exit.
IDLE_EXIT_WAIT_S=30
# Leases of a worker that vanished without releasing them expire after this [s].
LEASE_TTL_S=10

work=${WORK_DIR:-$(mktemp -d)}
mkdir -p "$work"/{munge,state,spool,log,jobs}
pids=()
cleanup() {
    local rc=$?
    # The job first (its steps report to slurmctld as they end), then the daemons:
    # each gets SIGTERM and 20 s before SIGKILL; a step left behind is killed too.
    if [ -n "${job:-}" ]; then
        SLURM_CONF=$work/slurm.conf scancel --quiet --full "$job" 2>/dev/null || true
        for _ in $(seq 1 40); do
            [ -z "$(SLURM_CONF=$work/slurm.conf squeue -h -j "$job" -o %i 2>/dev/null)" ] && break
            sleep 1
        done
    fi
    for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
    for pid in "${pids[@]}"; do
        for _ in $(seq 1 20); do kill -0 "$pid" 2>/dev/null || break; sleep 1; done
        kill -KILL "$pid" 2>/dev/null || true
        wait "$pid" 2>/dev/null || true
    done
    pkill -KILL -f "slurmstepd: \[${job:-none}\." 2>/dev/null || true
    if [ -f "$work/munge/pid" ]; then kill -TERM "$(cat "$work/munge/pid")" 2>/dev/null || true; fi
    if [ "$rc" != 0 ]; then
        echo "--- slurm test failed; logs:" >&2
        tail -n 20 "$work"/log/*.log "$work"/jobs/*.log >&2 2>/dev/null || true
    fi
    [ -n "${WORK_DIR:-}" ] || rm -rf "$work"
}
trap cleanup EXIT
free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
json() { python3 -c "import json, sys; d = json.load(sys.stdin); print($1)"; }

# --- munge: its own key and socket.
mungekey --create --keyfile="$work/munge/munge.key" --force
munged --force --key-file="$work/munge/munge.key" --socket="$work/munge/socket" \
    --pid-file="$work/munge/pid" --log-file="$work/log/munged.log" --seed-file="$work/munge/seed"

# --- slurm.conf: one node, this machine as `slurmd -C` reads it.
node=$(slurmd -C | head -n 1)
host=$(hostname -s)
cat >"$work/slurm.conf" <<EOF
ClusterName=moorfarm-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=$(id -un)
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$work/munge/socket
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$work/log/jobcomp.txt
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
KillWait=30
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$work/slurm.conf
slurmctld -D -f "$SLURM_CONF" >"$work/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >"$work/log/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 1 "$CLUSTER_WAIT_S"); do
    [ "$(sinfo -h -o %T 2>/dev/null)" = idle ] && break
    sleep 1
done
[ "$(sinfo -h -o %T)" = idle ] || { echo "the node never came up: $(sinfo 2>&1)" >&2; exit 1; }
echo "slurm: node $(echo "$node" | cut -d' ' -f1-2) idle"

# --- the coordinator on loopback, and the campaign.
port=$(free_port)
url=http://127.0.0.1:$port
MOORFARM_WORKER_TOKEN=$(python3 -c 'import secrets; print(secrets.token_hex(24))')
MOORFARM_ADMIN_TOKEN=$(python3 -c 'import secrets; print(secrets.token_hex(24))')
export MOORFARM_WORKER_TOKEN MOORFARM_ADMIN_TOKEN
"$coordinator" serve --db "$work/farm.db" --data-dir "$work/data" --listen "127.0.0.1:$port" \
    --lease-ttl-s "$LEASE_TTL_S" >"$work/log/coordinator.log" 2>&1 &
pids+=($!)
for _ in $(seq 1 60); do curl -sf "$url/healthz" >/dev/null && break; sleep 1; done
curl -sf "$url/healthz" >/dev/null || { echo "the coordinator did not start" >&2; exit 1; }
# The built-in model as a user edits it: the coarse 8 m hull, 20 frequencies.
"$moorsim" model --write "$work/model.toml" >/dev/null
python3 - "$work/model.toml" "$GRID_LEVELS" "$LHS_CASES" "$DURATION_S" >"$work/campaign.json" <<'EOF'
import json, sys, tomllib
model = tomllib.load(open(sys.argv[1], "rb"))
model["hull"]["panel_size_m"] = 8.0
model["omega_step_rad_s"] = 0.1
model["omega_count"] = 20
print(json.dumps({
    "name": "slurm test",
    "model": model,
    "settings": {"duration_s": float(sys.argv[4]), "dt_s": 0.05, "segments": 10},
    "design": {"grid_levels": int(sys.argv[2]), "lhs_cases": int(sys.argv[3]), "lhs_seed": 5},
}))
EOF
campaign=$(curl -sf -X POST -H "Authorization: Bearer $MOORFARM_ADMIN_TOKEN" \
    -H 'Content-Type: application/json' --data @"$work/campaign.json" "$url/v1/campaigns" | json 'd["id"]')
echo "coordinator: $url, campaign $campaign of $CASES cases"
progress() { curl -sf -H "Authorization: Bearer $MOORFARM_WORKER_TOKEN" "$url/v1/campaigns/$campaign"; }

# --- the job array: the committed script, resources sized for this machine.
# The script keeps each task's cache under $TMPDIR: here, inside the test's folder.
mkdir -p "$work/tmp"
job=$(cd "$work/jobs" && TMPDIR=$work/tmp WORKER=$worker MOORFARM_JOIN=$url sbatch --parsable \
    --array=0-1 --cpus-per-task=1 --mem-per-cpu=1G --time=00:15:00 \
    --output="$work/jobs/worker-%A_%a.log" "$repo/deploy/slurm/moorfarm-workers.sbatch")
echo "sbatch: job array $job"
# Both tasks running, the campaign under way, and task 0 holding a lease.
log0=$work/jobs/worker-${job}_0.log
log1=$work/jobs/worker-${job}_1.log
worker_id() { [ ! -f "$1" ] || sed -n 's/.*registered worker=\([^ ]*\).*/\1/p' "$1" | head -n 1; }
held_by() {
    curl -sf -H "Authorization: Bearer $MOORFARM_WORKER_TOKEN" \
        "$url/v1/cases?campaign=$campaign&status=leased&limit=1000" |
        python3 -c "import json, sys; print(' '.join(f\"{c['kind']}-{c['index']:04}\" for c in json.load(sys.stdin)['cases'] if c['worker'] == sys.argv[1]))" "$1"
}
held=""
for _ in $(seq 1 $((2 * START_WAIT_S))); do
    running=$(squeue -h -j "$job" -t RUNNING -o %i | wc -l)
    [ -n "$(squeue -h -j "$job" -o %i)" ] || { echo "the job array ended at once" >&2; exit 1; }
    done_now=$(progress | json 'd["counts"]["done"]')
    id0=$(worker_id "$log0")
    if [ "$running" = 2 ] && [ -n "$id0" ] && [ "$done_now" -ge 4 ]; then
        held=$(held_by "$id0")
        [ -n "$held" ] && break
    fi
    sleep 0.2
done
[ "$running" = 2 ] || { echo "the array's tasks did not both start" >&2; exit 1; }
[ -n "$held" ] || { echo "task 0 never held a lease with cases done" >&2; exit 1; }
scancel "${job}_0"
[ "$done_now" -lt "$CASES" ] || { echo "the campaign ended before the cancellation" >&2; exit 1; }
echo "campaign under way: $done_now/$CASES done, task 0 holding $held; scancel ${job}_0"

# --- the rest of the campaign on task 1, which then exits by itself.
for _ in $(seq 1 "$CAMPAIGN_WAIT_S"); do
    [ "$(progress | json 'd["counts"]["done"]')" = "$CASES" ] && break
    sleep 1
done
[ "$(progress | json 'd["counts"]["done"]')" = "$CASES" ] || {
    echo "the campaign did not finish: $(progress)" >&2
    exit 1
}
echo "campaign done"
for _ in $(seq 1 "$IDLE_EXIT_WAIT_S"); do
    [ -z "$(squeue -h -j "$job" -o %i)" ] && break
    sleep 1
done
[ -z "$(squeue -h -j "$job" -o %i)" ] || {
    echo "the job array did not end by itself ${IDLE_EXIT_WAIT_S} s after the campaign: $(squeue -j "$job")" >&2
    exit 1
}
echo "squeue: job array $job finished"

# --- what the cluster recorded.
record() { grep "ArrayJobId=$job ArrayTaskId=$1 " "$work/log/jobcomp.txt" || true; }
record 0 | grep -q "JobState=CANCELLED" || { echo "task 0: $(record 0)" >&2; exit 1; }
record 1 | grep -q "JobState=COMPLETED .*ExitCode=0:0" || { echo "task 1: $(record 1)" >&2; exit 1; }
echo "job completion log: task 0 CANCELLED, task 1 COMPLETED (exit 0)"

# --- what the workers said.
grep -q "shutdown requested: releasing leases in flight" "$log0" || {
    echo "task 0's worker did not shut down on SIGTERM" >&2
    exit 1
}
grep -q "no work left: exiting" "$log1" || { echo "task 1's worker did not exit when idle" >&2; exit 1; }
# The case task 0 held when it was cancelled: released by its shutdown — unless its
# trace was accepted in the moment between the look and the signal.
for case in $held; do
    grep -q "lease released case=$case " "$log0" || grep -q "trace accepted case=$case " "$log0" || {
        echo "task 0 held $case when cancelled and neither released it nor delivered it" >&2
        exit 1
    }
done
released=$(grep -c "lease released" "$log0" || true)
echo "task 0: shut down on SIGTERM, $released lease(s) released; task 1: exited when idle"

# --- nothing lost: every case done once, by one of the two tasks; the cases task 0
# released finished by task 1.
curl -sf -H "Authorization: Bearer $MOORFARM_WORKER_TOKEN" \
    "$url/v1/cases?campaign=$campaign&limit=1000" >"$work/cases.json"
python3 - "$work/cases.json" "$CASES" "$log0" "$log1" <<'EOF'
import json, re, sys
page = json.load(open(sys.argv[1]))
cases, expected = page["cases"], int(sys.argv[2])
logs = [open(f).read() for f in sys.argv[3:5]]
ids = [re.search(r"registered worker=(\S+)", log).group(1) for log in logs]
released = re.findall(r"lease released case=(\S+)", logs[0])
assert page.get("next_after") is None, "more than one page"
assert len(cases) == expected, f"{len(cases)} cases, expected {expected}"
not_done = [c["id"] for c in cases if c["status"] != "done"]
assert not not_done, f"cases not done: {not_done}"
assert all(not c["failures"] for c in cases), [c["failures"] for c in cases if c["failures"]]
by = [sum(c["worker"] == w for c in cases) for w in ids]
assert sum(by) == expected, f"finished by {set(c['worker'] for c in cases)}, not only {ids}"
assert all(n > 0 for n in by), f"a task finished nothing: {by}"
label = {f"{c['kind']}-{c['index']:04}": c for c in cases}
for name in released:
    assert label[name]["worker"] == ids[1], f"{name}, released by task 0, finished by {label[name]['worker']}"
# Each accepted trace was simulated once: the workers logged one acceptance per case.
accepted = [m for log in logs for m in re.findall(r"trace accepted case=(\S+)", log)]
assert sorted(accepted) == sorted(label), f"{len(accepted)} acceptances for {expected} cases"
walls = sorted(c["sim_wall_s"] for c in cases)
print(f"cases: {expected} done, {by[0]} by task 0, {by[1]} by task 1 "
      f"(median simulation {walls[len(walls) // 2]:.2f} s); "
      f"released by task 0 and finished by task 1: {', '.join(released) or 'none'}")
EOF
for id in $(python3 -c 'import json, sys; print(" ".join(str(c["id"]) for c in json.load(open(sys.argv[1]))["cases"]))' "$work/cases.json"); do
    curl -sf -o /dev/null -H "Authorization: Bearer $MOORFARM_WORKER_TOKEN" "$url/v1/cases/$id/trace" || {
        echo "case $id: no trace" >&2
        exit 1
    }
done
echo "traces: all $CASES readable"
echo "slurm test passed"
