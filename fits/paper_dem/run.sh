#!/usr/bin/env bash
# The ensemble reference sweep (issue 11): the paper's box (2000 grains, 30 cm) with the fixed
# contact law, 3 seeds (3 packed beds) per grid point. Rigid (Gamma 0.01), G.E.L. (0.5) and dry
# (0.1) at 12 Hz for 5 s first, then the H.L. grid (Gamma 0.05, 0.1, 0.2 x 7, 12, 18 Hz) for
# 10 s: about 6e11 particle-steps, some 5 core-hours on one core. Last, where this engine's
# G.E.L. onset lies (Gamma 0.5 stayed H.L.): Gamma 0.7, 1 and 1.5 at 12 Hz for 5 s, 9 runs,
# about 1e11 particle-steps more.
# Resumable: `sweep` skips a finished run and resumes an interrupted one from its checkpoint,
# so rerunning this script after a crash, a Ctrl-C or a reboot goes on where it stopped.
# One sweep at a time (flock), one run at a time (--jobs 1); on a cluster, use
# `sweep ... --sbatch N` instead (see README).
#   fits/paper_dem/run.sh [LIQUEFY_BINARY]     (from the repository root)
set -euo pipefail
bin=${1:-build/liquefy}
out=fits/paper_dem
exec 9> "$out/.run.lock"
flock -n 9 || { echo "another run.sh holds $out/.run.lock" >&2; exit 1; }
common=(--seeds 3 --jobs 1 --no-progress)
"$bin" sweep models/paper_dem.toml --gamma 0.01,0.5 --frequency 12 --duration 5 \
  "${common[@]}" --out "$out/rigid_gel"
"$bin" sweep models/paper_dem.toml --medium dry --gamma 0.1 --frequency 12 --duration 5 \
  "${common[@]}" --out "$out/dry"
"$bin" sweep models/paper_dem.toml --gamma 0.05,0.1,0.2 --frequency 7,12,18 --duration 10 \
  "${common[@]}" --out "$out/hl"
"$bin" sweep models/paper_dem.toml --gamma 0.7,1,1.5 --frequency 12 --duration 5 \
  "${common[@]}" --out "$out/gel_onset"
