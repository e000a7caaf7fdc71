#!/usr/bin/env bash
# Which DEM scene is enough (`chart dem-cost`, README "Which DEM scene is enough"): the paper
# scene at 0.5, 1 and 1.5 x its time step, 1/4, 1/2 and 1 x its grains, 1/2 and 1 x its box
# width, one H.L. shaking (Gamma 0.15 at 12 Hz for 4 s), 3 seeds per point: 18 runs, about
# 1.2 core-hours. Resumable: finished runs in runs/ are kept, an interrupted one resumes from
# its checkpoint, so rerunning this script goes on where it stopped.
#   fits/dem_cost/run.sh [LIQUEFY_BINARY] [JOBS]     (from the repository root)
set -euo pipefail
bin=${1:-build/liquefy}
out=fits/dem_cost
exec 9> "$out/.run.lock"
flock -n 9 || { echo "another run.sh holds $out/.run.lock" >&2; exit 1; }
"$bin" chart dem-cost models/paper_dem.toml --duration 4 --seeds 3 --jobs "${2:-1}" --no-progress \
  --runs "$out/runs" --out "$out/dem_cost.csv" --plot "$out/dem_cost.png"
