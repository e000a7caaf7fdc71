#!/usr/bin/env bash
# The record-driven DEM ensembles (issue 12, "Which law the DEM supports"): the paper's box
# (2000 grains, 30 cm) shaken by the three bundled synthetic records (models/motions/kt_*.AT2:
# Kanai-Tajimi noise under a Saragoni-Hart envelope at f0 = 6, 3 and 1.5 Hz), each cut to its
# significant duration D5-95 (4.3, 7.5 and 15.8 s) and scaled to PGA 0.1 and 0.2 g, 3 seeds
# each: 18 runs, 165 s of shaking, about 3.3e11 particle-steps (some 5 core-hours on one core).
# Resumable as fits/paper_dem/run.sh is: rerunning it goes on where it stopped. On a
# cluster, add --sbatch 18 to the sweep line and submit what it prints.
#   fits/paper_dem_records/run.sh [LIQUEFY_BINARY]     (from the repository root)
set -euo pipefail
bin=${1:-build/liquefy}
out=fits/paper_dem_records
exec 9> "$out/.run.lock"
flock -n 9 || { echo "another run.sh holds $out/.run.lock" >&2; exit 1; }
"$bin" sweep models/paper_dem.toml --set shaking.window=d5-95 \
  --motion models/motions/kt_f6_8s.AT2 --motion models/motions/kt_f3_15s.AT2 --motion models/motions/kt_f1.5_30s.AT2 \
  --target-pga 0.1,0.2 --seeds 3 --jobs 1 --no-progress --out "$out/runs"
