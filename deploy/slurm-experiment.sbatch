#!/usr/bin/env bash
# The paper's experiment as a Slurm job array: one shard per array task, then one merge.
#
#   sbatch --array=0-7 deploy/slurm-experiment.sbatch        # 8 shards
#   # when all 8 are done (or chain it: --dependency=afterok:<array job id>):
#   empowernav experiment merge results/shards/* --out results/paper
#
# Run from the repository's folder (the config names assets/models/...); `cargo install --path .`
# or `cargo build --release` first, so every task finds the same binary.
#SBATCH --job-name=empowernav-experiment
#SBATCH --cpus-per-task=4
#SBATCH --time=00:30:00
#SBATCH --output=results/logs/shard-%a.log
set -euo pipefail
mkdir -p results/shards results/logs
BIN="${EMPOWERNAV:-target/release/empowernav}"
# Slurm numbers array tasks from 0; --shard counts from 1.
SHARD="$((SLURM_ARRAY_TASK_ID + 1))/$SLURM_ARRAY_TASK_COUNT"
"$BIN" experiment --config assets/configs/paper.toml \
  --out "results/shards/$((SLURM_ARRAY_TASK_ID + 1))" --shard "$SHARD"
