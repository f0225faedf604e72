#!/bin/bash
# demcal workers as a Slurm job array: each array task is one worker on one node, which claims
# runs from the demcal server over HTTP until the queue has been empty for 5 minutes, then exits
# and gives its node back.
#
#   mkdir -p logs                                   # Slurm does not create the output folder
#   export DEMCAL_SERVER=http://demcal.example.org:8080
#   sbatch deploy/slurm/demcal-workers.sbatch       # or: sbatch --array=0-63%32 ... to resize
#
# The token: put a `worker` token (`demcal token create --role worker --label slurm` on the
# server's machine) in a file only you can read, on a filesystem the compute nodes see:
#
#   install -d -m 700 ~/.config/demcal
#   (umask 077; printf '%s\n' 'TOKEN' > ~/.config/demcal/worker.token)
#
# The script reads it on the compute node, so the token is never on a command line (visible in
# `ps`) nor in the environment sbatch records with the job. `DEMCAL_TOKEN_FILE` names another
# file; a `DEMCAL_TOKEN` already in the environment is used when there is no file.
#
# Stopping and preemption. `--signal=TERM@120` has Slurm send SIGTERM to the worker 120 s before
# the time limit (Slurm may send it up to a minute earlier). The worker then stops claiming,
# lets a running trial finish for up to `--grace` seconds, and otherwise cancels it and gives the
# run back to the server, which queues it again at once; it exits 0. To drain the array by hand
# the same way, signal the steps rather than cancelling outright:
#
#   scancel --state=PENDING JOBID                   # the tasks not started yet, then
#   scancel --signal=TERM JOBID                     # graceful: each worker releases its run
#   scancel JOBID                                   # abrupt: SIGKILL after the site's KillWait
#
# A worker killed without warning (SIGKILL, node failure, preemption without a grace time)
# loses nothing either: its lease runs out (60 s by default) and the server queues the run for
# another worker, refusing anything the lost one might still send. That is why Slurm's
# `--requeue` is not needed; a requeued task would only be a new worker anyway.

#SBATCH --job-name=demcal-worker
# 16 tasks, at most 16 running at once; the %N throttle is the knob to leave room for others.
#SBATCH --array=0-15%16
# One worker per node with all the cores it asks for: a trial runs on every thread it is given.
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=32
# Memory for the preset you run (`paper` runs need far more than `quick` ones): measure one trial
# first (`demcal trial ... --preset paper` or `demcal bench`) and size from that.
#SBATCH --mem=32G
# Longer than the longest single run, so a task does not spend its allocation on runs it will
# have to give back; the worker exits earlier on its own once the queue is empty.
#SBATCH --time=08:00:00
#SBATCH --signal=TERM@120
#SBATCH --no-requeue
#SBATCH --output=logs/%A_%a.out
# Site-specific, as needed:
##SBATCH --partition=compute
##SBATCH --account=myproject

set -euo pipefail

# `demcal` must be on the PATH of the compute nodes (a shared install, a module, or e.g.
# `export PATH="$HOME/.local/bin:$PATH"` here). RUST_LOG=debug makes the log more talkative.

: "${DEMCAL_SERVER:?set DEMCAL_SERVER to the server URL, e.g. http://demcal.example.org:8080}"

token_file="${DEMCAL_TOKEN_FILE:-$HOME/.config/demcal/worker.token}"
if [[ -r "$token_file" ]]; then
    DEMCAL_TOKEN="$(<"$token_file")"
    DEMCAL_TOKEN="${DEMCAL_TOKEN//[[:space:]]/}"
fi
: "${DEMCAL_TOKEN:?no worker token: create $token_file (mode 600) or set DEMCAL_TOKEN}"
export DEMCAL_TOKEN

# Node-local scratch for the trials' outputs; each run's folder is deleted once uploaded.
work_dir="${TMPDIR:-/tmp}/demcal-$SLURM_JOB_ID"
trap 'rm -rf -- "$work_dir"' EXIT

# Seconds a running trial may go on after SIGTERM before it is given back. Keep
# grace + ~20 s (cancel, release) below the 120 s of --signal above, and below the partition's
# preemption GraceTime where there is one.
grace=90

echo "demcal worker: array task ${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID} on $(hostname)," \
     "${SLURM_CPUS_PER_TASK} threads, server $DEMCAL_SERVER"

# srun makes the worker a job step, which is what --signal signals. --cpus-per-task is passed
# explicitly because recent Slurm versions do not hand sbatch's value down to srun.
srun --ntasks=1 --cpus-per-task="$SLURM_CPUS_PER_TASK" \
    demcal worker \
    --server "$DEMCAL_SERVER" \
    --threads "$SLURM_CPUS_PER_TASK" \
    --name "slurm-${SLURM_ARRAY_JOB_ID}-${SLURM_ARRAY_TASK_ID}" \
    --work-dir "$work_dir" \
    --exit-when-idle 300 \
    --grace "$grace"
