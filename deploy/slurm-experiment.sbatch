#!/usr/bin/env bash
# The paper's experiment as a Slurm job array: one shard per array task, then one merge.
#
#   sbatch --array=0-7 deploy/slurm-experiment.sbatch       # 8 shards, run id = the array's job id
#   # when all 8 are done (or chain it: --dependency=afterok:<array job id>):
#   empowernav experiment merge results/runs/<job id>/shard-* --out results/paper
#
# Rerunning one failed task of that run (task 2 of 8): give the run and the shard count, which a
# one-task array cannot know:
#   sbatch --array=2 --export=ALL,RUN=<job id>,SHARDS=8 deploy/slurm-experiment.sbatch
#
# Run from the repository's folder (the config names assets/models/...). The binary: $EMPOWERNAV,
# else `empowernav` on the PATH (`cargo install --path .`), else target/release/empowernav
# (`cargo build --release`); every task must find the same one.
#SBATCH --job-name=empowernav-experiment
#SBATCH --cpus-per-task=4
#SBATCH --time=00:30:00
# The log is in the folder sbatch ran in: Slurm opens it before this script runs, so a folder the
# script would make does not exist yet on a fresh checkout.
#SBATCH --output=%x-%A-shard-%a.log
set -euo pipefail
CONFIG="${CONFIG:-assets/configs/paper.toml}"
BIN="${EMPOWERNAV:-$(command -v empowernav || echo target/release/empowernav)}"
# One folder per run, so slices of another run (or another N) never share a glob.
RUN="${RUN:-$SLURM_ARRAY_JOB_ID}"
# N given once: the array's size unless SHARDS says it (a rerun of one task must say it).
SHARDS="${SHARDS:-$SLURM_ARRAY_TASK_COUNT}"
mkdir -p "results/runs/$RUN"
# Slurm numbers array tasks from 0 (as the log and the folder do); --shard counts from 1.
# --threads defaults to $SLURM_CPUS_PER_TASK.
"$BIN" experiment --config "$CONFIG" \
  --out "results/runs/$RUN/shard-$SLURM_ARRAY_TASK_ID" --shard "$((SLURM_ARRAY_TASK_ID + 1))/$SHARDS"
