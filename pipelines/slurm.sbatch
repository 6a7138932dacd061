#!/usr/bin/env bash
# Slurm job array over the batch job list:
#   pipelines/jobs.sh MESH_DIR OUT_DIR > jobs.txt
#   sbatch --array=1-$(wc -l < jobs.txt) pipelines/slurm.sbatch jobs.txt
#   (after all tasks) python3 scripts/batch_summary.py OUT_DIR > OUT_DIR/summary.csv
#SBATCH --job-name=fghocbf-envelope
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=00:10:00
set -euo pipefail
jobs=${1:?job list}
line=$(sed -n "${SLURM_ARRAY_TASK_ID}p" "$jobs")
eval "$line"
