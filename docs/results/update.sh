#!/usr/bin/env bash
# Copies the results worth keeping (tables, figures, GIFs, compact CSV logs,
# final records, FTGs; no checkpoints or policies) from results/ into
# docs/results/. Run from the project directory after the experiments:
#   cargo run --release -- experiment experiments/reproduce.yaml
#   cargo run --release -- experiment experiments/reproduce_etg.yaml
#   cargo run --release -- experiment experiments/compare.yaml
#   cargo run --release -- experiment experiments/compare_sac.yaml
#   bash docs/results/update.sh
# EXPERIMENTS picks experiments (default: all five); DEST the directory
# (default docs/results).
set -euo pipefail
cd "$(dirname "$0")/../.."
for exp in ${EXPERIMENTS:-reproduce reproduce_etg compare compare_sac quick}; do
  src="results/$exp"
  [ -d "$src" ] || { echo "skip $exp: $src missing"; continue; }
  cargo run --release --quiet -- tables "$src" > /dev/null
  dst="${DEST:-docs/results}/$exp"
  # Replace what this script writes and nothing else (folders such as a
  # job's evaluate_* from `gaitlab evaluate` stay).
  rm -rf "$dst/tables" "$dst/figures"
  mkdir -p "$dst"
  cp "$src/experiment.yaml" "$dst/"
  cp -r "$src/tables" "$src/figures" "$dst/"
  # Keep the GIFs of the headline runs only (they are megabytes each).
  if [ "$exp" = compare ]; then rm -rf "$dst"/figures/fig5_*; fi
  for job in "$src"/*/seed*; do
    [ -f "$job/final.json" ] || continue
    rel="${job#$src/}"
    mkdir -p "$dst/$rel"
    for f in final.json eval.csv train.csv timing.csv final_episodes.csv final_trajectory.csv ftg.yaml; do
      [ -f "$job/$f" ] && cp "$job/$f" "$dst/$rel/"
    done
  done
  echo "updated $dst"
done
