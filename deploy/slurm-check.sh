#!/usr/bin/env bash
# The Slurm sample, run as written on a real (one-node) Slurm: CI's Slurm stage, and a lab's smoke
# test of its own install. Starts munge, slurmctld and slurmd on this machine (root; Debian's
# slurm-wlm and munge), submits deploy/slurm-experiment.sbatch as a 4-task array on a tiny config
# from a fresh copy of the checkout, merges the slices, and checks the merge equals one run of the
# same config byte for byte (all but timings.json, wall-clock seconds). Then it cancels one task of a second array and checks merge refuses
# the incomplete run, naming the missing shard.
#
#   deploy/slurm-check.sh [BINARY]     # BINARY: the empowernav to run (default: on the PATH)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$(realpath "${1:-$(command -v empowernav)}")
[ -x "$bin" ] || { echo "slurm-check: no empowernav binary (give its path)" >&2; exit 2; }
for c in slurmctld slurmd munged sbatch; do
  command -v "$c" >/dev/null || { echo "slurm-check: $c is missing (apt install slurm-wlm munge)" >&2; exit 2; }
done

work=$(mktemp -d -t empowernav-slurm.XXXXXX)
state=$work/state
mkdir -p "$state/spool" "$state/ctld"
host=$(hostname -s)
cpus=$(nproc)
# One node, no cgroups (containers rarely allow them), no accounting: what a small lab starts with.
conf=$work/slurm.conf
cat > "$conf" <<EOF
ClusterName=empowernav-check
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/spool
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
SlurmctldPort=${SLURM_CHECK_PORT:-16817}
SlurmdPort=$((${SLURM_CHECK_PORT:-16817} + 1))
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=check Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$conf

pids=()
cleanup() {
  scancel --quiet --user=root 2>/dev/null || true
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  [ -n "${munge_pid:-}" ] && kill "$munge_pid" 2>/dev/null || true
}
trap cleanup EXIT
# munge: the key Debian's package made, else a new one; its own socket, so a running munged is left be.
[ -s /etc/munge/munge.key ] || { mkdir -p /etc/munge; dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 2>/dev/null; chmod 400 /etc/munge/munge.key; }
sock=$work/munge.socket
mkdir -p "$work/munge"
munged --force --socket="$sock" --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" \
  --seed-file="$work/munge/munged.seed"
munge_pid=$(cat "$work/munge/munged.pid")
# Slurm's daemons and commands find that socket through their AuthInfo.
echo "AuthInfo=socket=$sock" >> "$conf"
slurmctld -D -f "$conf" > "$state/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$conf" > "$state/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 60); do
  sinfo -h -o %T 2>/dev/null | grep -qE "^(idle|mixed|allocated)" && break
  sleep 1
done
sinfo -h -o %T | grep -qE "^(idle|mixed|allocated)" || {
  echo "slurm-check: the node did not come up" >&2; cat "$state"/*.log "$state"/*.out >&2; exit 1; }

# A fresh copy of the checkout (the tracked files), as a user's clone: nothing of results/ there.
clone=$work/checkout
git worktree add --detach -q "$clone" HEAD 2>/dev/null || { mkdir -p "$clone"; git archive HEAD | tar -x -C "$clone"; }
cleanup_clone() { git worktree remove --force "$clone" 2>/dev/null || true; rm -rf "$work"; cleanup; }
trap cleanup_clone EXIT
cat > "$clone/tiny.toml" <<'EOF'
policies = ["orca", "linear", "sarl"]
episodes = 8
crowd_sizes = [5]
crowd_size_episodes = 2
example_case = 1
bootstrap_resamples = 200
EOF

# Waits for job $1 to leave the queue.
wait_job() {
  for _ in $(seq 900); do
    [ -z "$(squeue -h -j "$1" 2>/dev/null)" ] && return 0
    sleep 1
  done
  echo "slurm-check: job $1 did not finish in 15 minutes" >&2; squeue >&2; return 1
}

cd "$clone"
job=$(sbatch --parsable --array=0-3 --cpus-per-task=1 --export=ALL,CONFIG=tiny.toml,EMPOWERNAV="$bin" \
  deploy/slurm-experiment.sbatch)
wait_job "$job"
slices=(results/runs/"$job"/shard-*)
[ ${#slices[@]} -eq 4 ] || { echo "slurm-check: ${#slices[@]} slices, not 4" >&2; cat empowernav-experiment-*.log >&2; exit 1; }
"$bin" experiment merge "${slices[@]}" --out results/merged > /dev/null
"$bin" experiment --config tiny.toml --out results/single > /dev/null
diff -r -x timings.json results/single results/merged > /dev/null || {
  echo "slurm-check: the merge of 4 array tasks differs from one run:" >&2; diff -rq -x timings.json results/single results/merged >&2; exit 1; }
echo "slurm-check: 4 array tasks (job $job) merged equal one run, byte for byte"

# A cancelled task: merge must refuse the run, naming what is missing.
job=$(sbatch --parsable --array=0-3 --cpus-per-task=1 --hold --export=ALL,CONFIG=tiny.toml,EMPOWERNAV="$bin" \
  deploy/slurm-experiment.sbatch)
scancel "${job}_2"
scontrol release "$job"
wait_job "$job"
if out=$("$bin" experiment merge results/runs/"$job"/shard-* --out results/partial 2>&1); then
  echo "slurm-check: merge accepted a run with a cancelled task" >&2; exit 1
fi
echo "$out" | grep -q "shard 3/4 missing" || { echo "slurm-check: merge's refusal does not name the shard: $out" >&2; exit 1; }
echo "slurm-check: a cancelled task (${job}_2) is refused by merge: $(echo "$out" | head -n 1)"
