#!/usr/bin/env bash
# Slurm job array over the batch job list:
#   pipelines/jobs.sh MESH_DIR OUT_DIR > jobs.txt
#   sbatch --array=1-$(wc -l < jobs.txt) pipelines/slurm.sbatch jobs.txt
#   (after all tasks) python3 scripts/batch_summary.py OUT_DIR --timing-csv OUT_DIR/timing-summary.csv > OUT_DIR/summary.csv
# Submit from the repository root (the job lines use relative paths); BIN, SEED, SAMPLE_ARGS and
# CLUSTER_ARGS are passed on from the submitting shell (sbatch exports the environment). A task
# exits 1 when its mesh is not fully covered (verify.json kept, listed 'uncovered').
#SBATCH --job-name=fghocbf-envelope
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=00:10:00
set -euo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
jobs=${1:?job list}
line=$(sed -n "${SLURM_ARRAY_TASK_ID}p" "$jobs")
eval "$line"
