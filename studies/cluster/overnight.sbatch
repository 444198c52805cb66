#!/usr/bin/env bash
# studies/overnight.toml as a Slurm array job: task K of N runs `whipple run --shard K/N` (K = the array
# index, N = SHARDS) and writes its parts and shards/shard-K-of-N.json into the shared folder OUT;
# merge.sbatch then checks that every chunk is there once and writes OUT/manifest.json.
#
# Submit from the folder on the shared disk that holds the binary, studies/ and bikes/:
#
#   J=$(sbatch --parsable studies/cluster/overnight.sbatch)
#   sbatch --dependency=afterok:$J studies/cluster/merge.sbatch
#
# Settings (environment variables at submission; sbatch passes the environment on, or name them with
# --export=ALL,SHARDS=16,...):
#   WHIPPLE  the binary                      (default ./whipple)
#   STUDY    the study file                  (default studies/overnight.toml)
#   OUT      the shared output folder        (default results/overnight)
#   SHARDS   the number of shards N          (default 60: keep it equal to the --array size; a
#            divisor of the study's part count, which `whipple check` prints (120 for
#            overnight.toml), gives every shard as many parts)
# Options on the sbatch command line override the #SBATCH lines below, e.g. 16 shards of 8 CPUs:
#   SHARDS=16 sbatch --parsable --array=0-15 --cpus-per-task=8 studies/cluster/overnight.sbatch
# whipple takes its thread count from SLURM_CPUS_PER_TASK. Add --mem, --partition or --account as
# your site asks.
#
# Logs: overnight-<array job>_<index>.log in the folder you submit from; a `progress:` line every
# minute (designs done, rate, ETA) and a summary at the end. Watch with `squeue -u $USER` and
# `tail -f overnight-*.log`.
#
# Resubmit failed or killed indices with the same settings (a rerun shard keeps the parts it had
# finished; parts never collide), then submit the merge again:
#   J=$(sbatch --parsable --array=3,17 studies/cluster/overnight.sbatch)
#   sbatch --dependency=afterok:$J studies/cluster/merge.sbatch
#
#SBATCH --job-name=overnight
#SBATCH --array=0-59
#SBATCH --cpus-per-task=16
#SBATCH --time=02:00:00
#SBATCH --output=overnight-%A_%a.log
set -euo pipefail

WHIPPLE=${WHIPPLE:-./whipple}
STUDY=${STUDY:-studies/overnight.toml}
OUT=${OUT:-results/overnight}
SHARDS=${SHARDS:-60}

echo "overnight.sbatch: task ${SLURM_ARRAY_TASK_ID:-?} of array job ${SLURM_ARRAY_JOB_ID:-?} on $(hostname -s): $WHIPPLE run $STUDY --shard auto --shard-count $SHARDS --out $OUT" >&2
exec "$WHIPPLE" run "$STUDY" --shard auto --shard-count "$SHARDS" --out "$OUT"
