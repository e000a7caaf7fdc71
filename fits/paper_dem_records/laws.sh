#!/usr/bin/env bash
# Which record law the record-driven DEM runs support (issue 12; README "Which law the DEM
# supports"): `liquefy fit` on every finished run in runs/ under each record law, the
# overdamped model with each run's own plateau (--depth-factor-per-run, as the sine
# ensemble's fit), a bootstrap over seeds for C. Three candidates: pgv-envelope and
# threshold-gated with n = 1 (the drag as 1/PGV), and threshold-gated with n fitted too
# (`threshold-gated+n`; n between fit's default bounds 0.1 and 5; pgv-envelope's mobility
# depends on n, so fit refuses --fit-exponent there). Writes laws.csv, SI units:
#   record_law, point (record and PGA; "all" for the fit over every run), runs (seeds),
#   rms_misfit_median, rms_misfit_lo, rms_misfit_hi (1, the runs' rms chi misfit: median and
#   range over the point's seeds), constant_m, constant_se_m (Gauss-Newton), constant_boot_lo_m,
#   constant_boot_hi_m (95 % bootstrap over seeds), pgv_exponent, pgv_exponent_se (1; n and its
#   Gauss-Newton s.e., empty where held at 1), aic (n ln(RSS / n) + 2 k over all points;
#   only differences between laws mean anything, and the points are autocorrelated, so read
#   the per-run misfits first), runs_best (of the point's runs, how many this law fits with
#   the lowest misfit of the laws: the paired comparison, run by run).
# Seconds of CPU: it reads finished runs only, so it can run while run.sh goes on.
#   fits/paper_dem_records/laws.sh [LIQUEFY_BINARY]     (from the repository root)
set -euo pipefail
bin=${1:-build/liquefy}
out=fits/paper_dem_records
py=$(command -v /usr/bin/python3 || command -v python3)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for law in pgv-envelope threshold-gated threshold-gated+n; do
  extra=()
  [[ $law == *+n ]] && extra=(--fit-exponent)
  "$bin" fit "$out/runs" --model overdamped --depth-factor-per-run --record-law "${law%+n}" "${extra[@]}" \
    --no-leave-one-out --no-compare --bootstrap 40 --no-progress --json > "$tmp/$law.json"
done
"$py" - "$tmp" "$out/laws.csv.part" <<'EOF'
import csv, json, os, re, statistics, sys
tmp, dest = sys.argv[1], sys.argv[2]
laws = ("pgv-envelope", "threshold-gated", "threshold-gated+n")
fits = {law: json.load(open(os.path.join(tmp, law + ".json"))) for law in laws}
best = {}  # run -> the law with its lowest misfit
for i, name in enumerate(fits[laws[0]]["runs"]):
    best[name] = min(laws, key=lambda law: fits[law]["run_rms_misfit"][i])
rows = []
for law in laws:
    j = fits[law]
    points = {}
    for name, rms in zip(j["runs"], j["run_rms_misfit"]):
        stem = os.path.splitext(os.path.basename(name))[0]
        points.setdefault(re.sub(r"_s\d+$", "", stem), []).append((rms, best[name] == law))
    for point, v in sorted(points.items()):
        m = [r for r, _ in v]
        rows.append([law, point, len(v), statistics.median(m), min(m), max(m), "", "", "", "", "", "", "",
                     sum(b for _, b in v)])
    rms = j["run_rms_misfit"]
    rows.append([law, "all", len(rms), statistics.median(rms), min(rms), max(rms), j["constant"],
                 j["constant_se"], j.get("constant_bootstrap_lo", ""), j.get("constant_bootstrap_hi", ""),
                 j["pgv_exponent"] if law.endswith("+n") else "", j["pgv_exponent_se"] if law.endswith("+n") else "", j["aic"],
                 sum(best[n] == law for n in j["runs"])])
with open(dest, "w", newline="") as f:
    f.write("# liquefy record laws against the record-driven DEM runs (fits/paper_dem_records/laws.sh), SI units\n")
    w = csv.writer(f)
    w.writerow(["record_law", "point", "runs", "rms_misfit_median", "rms_misfit_lo", "rms_misfit_hi", "constant_m",
                "constant_se_m", "constant_boot_lo_m", "constant_boot_hi_m", "pgv_exponent", "pgv_exponent_se", "aic",
                "runs_best"])
    w.writerows(rows)
EOF
mv "$out/laws.csv.part" "$out/laws.csv"
cat "$out/laws.csv"
