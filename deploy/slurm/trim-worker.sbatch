#!/bin/bash
# One rotortrim solver worker as a Slurm job: its tasks are the MPI ranks of
# one trim-worker (launched by srun with PMIx); rank 0 dials the coordinator,
# so compute nodes need no inbound port. docs/deployment.md.
#
#   sbatch --export=ALL,TRIMD=head-node:50051 deploy/slurm/trim-worker.sbatch
#   sbatch --array=1-8 --ntasks=16 --export=ALL,TRIMD=head-node:50051 deploy/slurm/trim-worker.sbatch
#
# Environment: TRIMD (required) the coordinator's HOST:PORT, or TRIMD_FILE a
# file holding it (what deploy/slurm/trimd.sbatch writes); ROTORTRIM_BIN the
# directory of trim-worker (default: build/bin under the submit directory);
# ROTORTRIM_SRUN_MPI srun's --mpi plugin (default pmix); ROTORTRIM_TOKEN_FILE
# the access token file of a trimd that requires one, ROTORTRIM_TLS_CA the CA
# certificates of a trimd serving TLS (both read by trim-worker).
#
# External flow solvers (docs/external_solvers.md): ROTORTRIM_EXTERNAL holds
# NAME=COMMAND, one per line. The worker then runs as one process in the
# batch shell instead of as an srun step, so that COMMAND can start the
# solver on the whole allocation itself (e.g. `srun hmb3 run.nml`):
#   export ROTORTRIM_EXTERNAL="hmb3=$HOME/hmb3/trim-wrapper.sh"
#   sbatch --nodes=4 --export=ALL,TRIMD=head-node:50051 deploy/slurm/trim-worker.sbatch
# Its evaluation directories go to ROTORTRIM_EXTERNAL_DIR (default:
# external-JOBID under the submit directory).
#
# At the time limit Slurm sends TERM 120 s early (--signal below); the worker
# then drains: it finishes its evaluation, takes no new one and exits 0
# (ROTORTRIM_DRAIN_HAND_BACK=1: it hands the evaluation back to trimd at once
# instead). `scancel --signal=TERM JOBID` drains it by hand. ROTORTRIM_IDLE_EXIT
# (seconds) ends a worker that has had no assignment for that long, releasing
# the allocation. Resubmit (or use an array) to keep the pool at strength.
#SBATCH --job-name=trim-worker
#SBATCH --ntasks=4
#SBATCH --time=12:00:00
#SBATCH --signal=B:TERM@120
#SBATCH --output=trim-worker-%j.out
set -euo pipefail

if [ -z "${TRIMD:-}" ] && [ -n "${TRIMD_FILE:-}" ]; then
  for _ in $(seq 1 120); do
    [ -s "$TRIMD_FILE" ] && break
    sleep 1
  done
  TRIMD=$(cat "$TRIMD_FILE")
fi
: "${TRIMD:?set TRIMD=HOST:PORT (or TRIMD_FILE) of the trimd to serve: sbatch --export=ALL,TRIMD=...}"
BIN=${ROTORTRIM_BIN:-${SLURM_SUBMIT_DIR:-$PWD}/build/bin}
NAME="slurm-${SLURM_JOB_ID:-local}${SLURM_ARRAY_TASK_ID:+-$SLURM_ARRAY_TASK_ID}"
flags=()
if [ -n "${ROTORTRIM_IDLE_EXIT:-}" ]; then flags+=(--idle-exit "$ROTORTRIM_IDLE_EXIT"); fi
if [ "${ROTORTRIM_DRAIN_HAND_BACK:-0}" = 1 ]; then flags+=(--drain-hand-back); fi

if [ -n "${ROTORTRIM_EXTERNAL:-}" ]; then
  args=()
  while IFS= read -r solver; do
    [ -n "$solver" ] && args+=(--external "$solver")
  done <<< "$ROTORTRIM_EXTERNAL"
  "$BIN/trim-worker" --coordinator "$TRIMD" --name "$NAME" "${args[@]}" ${flags[@]+"${flags[@]}"} \
    --external-dir "${ROTORTRIM_EXTERNAL_DIR:-${SLURM_SUBMIT_DIR:-$PWD}/external-${SLURM_JOB_ID:-local}}" &
else
  srun --mpi="${ROTORTRIM_SRUN_MPI:-pmix}" --kill-on-bad-exit=1 \
    "$BIN/trim-worker" --coordinator "$TRIMD" --name "$NAME" ${flags[@]+"${flags[@]}"} &
fi
step=$!
# TERM at the time limit reaches this shell: pass it to the job step, whose
# rank 0 drains the worker (`scancel --signal=TERM` signals the step itself).
trap 'kill -TERM "$step" 2>/dev/null || true' TERM INT
wait "$step" || wait "$step"
