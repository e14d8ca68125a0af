#!/bin/bash
# The emitted Slurm script on a real Slurm (a single-node cluster: slurmctld
# and slurmd on this machine, as Debian's slurm-wlm sets them up): submits a
# tiny one-job array, sends the batch shell Slurm's pre-timeout SIGUSR1
# (`scancel --signal=USR1 --batch`), and checks that the task checkpointed,
# requeued itself, resumed and finished with the records of a run never
# stopped; then the afterok tables job. Not part of CI (it needs a running
# Slurm); prints what it saw.
#   tests/slurm/verify.sh [GAITLAB]
set -euo pipefail
bin=$(readlink -f "${1:-./target/release/gaitlab}")
command -v sbatch >/dev/null || { echo "verify.sh: needs Slurm (sbatch)" >&2; exit 2; }
d=$(mktemp -d /tmp/gaitlab-slurm-XXXX)
cat >"$d/tiny.yaml" <<YAML
name: tiny
results: $d/results
algorithms: [eeppo]
seeds: [3]
total_steps: 8192
num_envs: 2
eval_every: 1024
checkpoint_every: 512
env: {episode_steps: 100}
ppo: {hidden: [32, 32], num_steps: 64, minibatch_size: 64, update_epochs: 2}
es: {population: 3, episode_steps: 50}
es_schedule: {every_steps: 1024, iterations: 1}
evaluation: {episodes: 3}
YAML
sed "s/^name: tiny/name: straight/" "$d/tiny.yaml" >"$d/straight.yaml"
"$bin" experiment "$d/straight.yaml" --threads 1 >/dev/null 2>&1
"$bin" experiment "$d/tiny.yaml" --emit slurm
run="$d/results/tiny"
grep '^#SBATCH' "$run/tiny.slurm"
jid=$(GAITLAB="$bin" sbatch --parsable "$run/tiny.slurm")
echo "submitted array $jid"
tables=$(GAITLAB="$bin" sbatch --parsable --dependency=afterok:"$jid" "$run/tiny.tables.slurm")
echo "submitted tables $tables (afterok:$jid)"
job="$run/eeppo/seed3"
for _ in $(seq 600); do [ -f "$job/train.csv" ] || [ -f "$job/checkpoint/state.json" ] && break; sleep 0.1; done
squeue -h -o '%i %T' | sed 's/^/queue: /'
scancel --signal=USR1 --batch "${jid}_0"
echo "sent SIGUSR1 to the batch shell of ${jid}_0"
for _ in $(seq 1200); do
  state=$(sacct -n -X -j "$tables" -o State 2>/dev/null | head -1 | tr -d ' ' || true)
  [ -z "$state" ] && state=$(squeue -h -j "$tables" -o %T 2>/dev/null || true)
  [ -f "$run/tables/heldout.md" ] && break
  sleep 0.5
done
echo "task log:"; cat "$run"/slurm/"${jid}"_0.err | grep -v "learner steps" | sed 's/^/  /'
grep -q "requeueing task 0" "$run"/slurm/*.err && echo "the task requeued itself"
for f in eval.csv eval_episodes.csv train.csv final_episodes.csv final_trajectory.csv; do
  cmp "$d/results/straight/eeppo/seed3/$f" "$job/$f"
done
python3 - "$d/results/straight/eeppo/seed3/final.json" "$job/final.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for r in (a, b):
    r.pop("provenance")
assert a == b, "final.json differs"
PY
echo "records equal to the run never stopped"
[ -f "$run/tables/heldout.md" ] && echo "the afterok job wrote the tables"
[ -f "$run/index.html" ] && echo "and the report"
rm -rf "$d"
