#!/bin/bash
# moorfarm workers as a Slurm job array: every array task runs one worker that uses
# the task's cores and exits when the coordinator has no unfinished case left.
#   export MOORFARM_JOIN=http://login-node:8080 MOORFARM_WORKER_TOKEN=…
#   sbatch deploy/slurm/moorfarm-workers.sbatch
# (the coordinator runs on a host the compute nodes can reach:
#  coordinator serve --listen 0.0.0.0:8080)
#SBATCH --job-name=moorfarm-workers
#SBATCH --array=0-31
#SBATCH --cpus-per-task=8
#SBATCH --mem-per-cpu=512M
#SBATCH --time=02:00:00
#SBATCH --output=moorfarm-worker-%A_%a.log
#SBATCH --signal=TERM@60
#SBATCH --export=ALL

set -euo pipefail
: "${MOORFARM_JOIN:?set MOORFARM_JOIN to the coordinator URL}"
: "${MOORFARM_WORKER_TOKEN:?set MOORFARM_WORKER_TOKEN}"
WORKER=${WORKER:-worker}
# Node-local scratch for the hydrodynamic cache and undelivered traces.
CACHE=${SLURM_TMPDIR:-${TMPDIR:-/tmp}}/moorfarm-${SLURM_ARRAY_JOB_ID}-${SLURM_ARRAY_TASK_ID}
# --signal=TERM@60 sends SIGTERM a minute before the time limit: the worker releases
# its leases, so no case waits for a lease to expire.
exec "$WORKER" --exit-when-idle --jobs "${SLURM_CPUS_PER_TASK}" \
    --name "slurm-${SLURM_ARRAY_JOB_ID}-${SLURM_ARRAY_TASK_ID}" --cache-dir "$CACHE"
