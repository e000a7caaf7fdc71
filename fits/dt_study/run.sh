#!/usr/bin/env bash
# The time-step study (issue 11): one packed bed per seed (packed at 1e-6 s), shaken at
# Gamma = 0.2, 12 Hz for 2 s at each time step. 1000 grains in a 15 cm box: the paper bed's
# depth at half its width. Resumable: a finished run (its .json) is skipped, an interrupted
# one resumes from its checkpoint; a run another process of this script holds (flock on its
# .lock file, released when that process ends, however it ends) is skipped, so two can run
# side by side, one per core.
#   fits/dt_study/run.sh [LIQUEFY_BINARY] [RUNS...]   (from the repository root)
# RUNS are seed:dt pairs in the order to run them; default: seeds 1-3 at every step, then
# seeds 4-5.
set -euo pipefail
bin=${1:-build/liquefy}
shift || true
out=fits/dt_study/runs
mkdir -p "$out"
runs=("$@")
if [ ${#runs[@]} -eq 0 ]; then
  for seeds in "1 2 3" "4 5"; do
    for dt in 1e-6 1.39e-6 5e-7 2.5e-7; do
      for seed in $seeds; do runs+=("$seed:$dt"); done
    done
  done
fi
for run in "${runs[@]}"; do
  seed=${run%%:*} dt=${run#*:}
  name=$out/seed${seed}_dt${dt}
  [ -s "$name.json" ] && continue
  [ -d "$name.lock" ] && rmdir "$name.lock"  # a lock directory of this script's first version
  (
    flock -n 9 || exit 0
    [ -s "$name.json" ] && exit 0
    "$bin" dem models/paper_dem.toml --set dem.count=1000 --set dem.box_width=0.15 \
      --set dem.seed=$seed --set dem.time_step=$dt --set dem.packing_time_step=1e-6 \
      --gamma 0.2 --frequency 12 --duration 2 --threads 1 --no-progress \
      --checkpoint "$name.ckpt" --out "$name.csv" --json > "$name.json.part"
    mv "$name.json.part" "$name.json"
  ) 9> "$name.lock"
done
