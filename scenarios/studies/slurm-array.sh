#!/bin/bash
# A covalid design study on a Slurm job array: each array task evaluates its shard of the
# designs (covalid reads SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT) and writes
# OUT_DIR/part-I-of-N.parquet; a shard whose part is already there is skipped, so a
# resubmitted array redoes only the tasks that failed. When every task has finished:
#
#   sbatch --array=0-3 scenarios/studies/slurm-array.sh scenarios/studies/a3-sections.toml logs/a3-sections-shards
#   covalid study merge logs/a3-sections-shards
#
# The array's ids must run 0..N-1 (--array=0-3 for four shards). COVALID names the binary
# (default: covalid on PATH, e.g. target/release/covalid); OUT_DIR must be a folder every
# node sees (a shared file system).
#SBATCH --job-name=covalid-study
#SBATCH --cpus-per-task=2
#SBATCH --output=covalid-study-%A_%a.out
set -euo pipefail
study=${1:?usage: sbatch --array=0-N1 slurm-array.sh STUDY.toml OUT_DIR}
out=${2:?usage: sbatch --array=0-N1 slurm-array.sh STUDY.toml OUT_DIR}
covalid=${COVALID:-covalid}
exec "$covalid" study "$study" --out "$out" --threads "${SLURM_CPUS_PER_TASK:-1}"
