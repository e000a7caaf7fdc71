#!/usr/bin/env bash
# The floor, moving or fixed (issue 11: the paper moves the lateral walls and does not say
# what its floor does; liquefy's default, dem.floor_moves = true, shakes the whole box).
# The same beds as run.sh (the bed cache does not depend on the floor), with the floor held
# still: the rigid point (Gamma 0.01, where a fixed floor shears the bed) and one H.L. point
# (Gamma 0.1), at 12 Hz for 5 s, 3 seeds. Their moving-floor twins are rigid_gel/ and hl/ (the
# first 5 s of hl/'s 10 s runs: the shaking does not depend on its duration).
# About 1e11 particle-steps. Resumable, as run.sh is.
#   fits/paper_dem/floor.sh [LIQUEFY_BINARY]     (from the repository root)
set -euo pipefail
bin=${1:-build/liquefy}
out=fits/paper_dem
exec 9> "$out/.floor.lock"
flock -n 9 || { echo "another floor.sh holds $out/.floor.lock" >&2; exit 1; }
"$bin" sweep models/paper_dem.toml --set dem.floor_moves=false --gamma 0.01,0.1 --frequency 12 --duration 5 \
  --seeds 3 --jobs 1 --no-progress --out "$out/floor_fixed"
