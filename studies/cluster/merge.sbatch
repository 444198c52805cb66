#!/usr/bin/env bash
# The last step of overnight.sbatch: `whipple merge OUT OUT` checks that every chunk of the study is
# in OUT exactly once (written by the shards of the same study, bike text and version), names what is
# missing or duplicated (the job then fails, exit status 2: resubmit those indices of
# overnight.sbatch with --array=3,17), and writes OUT/manifest.json (plus, for a study with the
# `files` layout, the single-file tables, byte-identical to a one-machine run).
#
# Submit it after the array job, with the same settings (WHIPPLE, OUT; see overnight.sbatch):
#
#   J=$(sbatch --parsable studies/cluster/overnight.sbatch)
#   sbatch --dependency=afterok:$J studies/cluster/merge.sbatch
#
# afterok waits for every task of the array; if one fails, the merge never starts (squeue shows
# DependencyNeverSatisfied: scancel it, resubmit the failed indices, submit the merge again).
# Log: merge-<job>.log in the folder you submit from. Then, optionally, check the result against the
# study: whipple run STUDY --out OUT --verify
#
#SBATCH --job-name=overnight-merge
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=merge-%j.log
set -euo pipefail

WHIPPLE=${WHIPPLE:-./whipple}
OUT=${OUT:-results/overnight}

echo "merge.sbatch: job ${SLURM_JOB_ID:-?} on $(hostname -s): $WHIPPLE merge $OUT $OUT" >&2
exec "$WHIPPLE" merge "$OUT" "$OUT"
