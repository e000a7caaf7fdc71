#!/usr/bin/env bash
# The ensemble reference's products (issue 11; README "The reference sweep and calibration"), from the finished
# runs of run.sh (rigid_gel/, dry/, hl/ and, once run, gel_onset/):
#   drag.toml, fit.png  the drag law the 27 H.L. runs support: the overdamped model, each run's
#                       own plateau (--depth-factor-per-run, which raises rho_eff: to about
#                       1475 kg/m^3 for a factor of 0.7), C and the PGV exponent n fitted, C's
#                       95 % interval over seeds from 200 bootstrap refits (constant_lo/hi;
#                       on synthetic ensembles of this design it covers 91 %: README);
#   analysis.csv, master_curve.png, half_life.png  every run's regime, half-life and law, and
#                       the charts, the half-life chart with the fitted law drawn;
#   phase.csv, phase.png  measured against predicted regime over every run, seeds as shares.
# A few minutes of CPU (the bootstrap's refits); it reads finished runs only.
#   fits/paper_dem/products.sh [LIQUEFY_BINARY]     (from the repository root)
set -euo pipefail
bin=${1:-build/liquefy}
out=fits/paper_dem
dirs=("$out/rigid_gel" "$out/dry" "$out/hl")
[ -d "$out/gel_onset" ] && dirs+=("$out/gel_onset")
"$bin" fit "$out/hl" --model overdamped --depth-factor-per-run --factor-range 0.3 1.5 --fit-exponent \
  --no-compare --no-leave-one-out --bootstrap 200 --no-progress --out "$out/drag.toml" --plot "$out/fit.png"
"$bin" analyze "${dirs[@]}" --h-inf-from-final --out "$out/analysis.csv" --master-curve "$out/master_curve.png" \
  --half-life-chart "$out/half_life.png" --calibration "$out/drag.toml" > /dev/null
"$bin" phase "${dirs[@]}" --plot "$out/phase.png" --out "$out/phase.csv"
