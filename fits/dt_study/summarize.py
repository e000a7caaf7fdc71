#!/usr/bin/env python3
"""The time-step study (issue 11), summarized: per time step, over the seeds, the median and a
percentile-bootstrap 95 % interval (2000 resamples, fixed RNG seed) of t_50 (s; the time at
which h - h0 reaches half of its value at the end, as `analyze` computes it), of h (m) at
0.5, 1 and 2 s of shaking, and of h_final / h_iso (1); and each seed's t_50 and h(2 s) against
the finest step on the same packed bed. Writes a markdown table to stdout and, with
--plot FILE, the settlement h(t) - h0 per step (median line, min-max band over seeds).

    /usr/bin/python3 fits/dt_study/summarize.py [--runs fits/dt_study/runs] [--plot fits/dt_study/h_t.png]

Needs numpy (Debian python3-numpy) and, for --plot, matplotlib (python3-matplotlib).
"""
import argparse
import glob
import os
import re
import sys

try:
    import numpy as np
except ImportError:
    sys.exit("summarize.py: needs numpy (Debian python3-numpy); run it with /usr/bin/python3")


def read_run(path):
    meta, rows, header = {}, [], None
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.startswith("#"):
                m = re.search(r"h_iso_m = ([0-9.eE+-]+)", line)
                if m:
                    meta["h_iso"] = float(m.group(1))
                continue
            if header is None:
                header = line.strip().split(",")
                continue
            rows.append([float(v) for v in line.strip().split(",")])
    a = np.array(rows)
    col = {name: a[:, k] for k, name in enumerate(header)}
    return col["t_s"], col["h_m"], meta


def t50(t, h):
    half = h[0] + 0.5 * (h[-1] - h[0])
    if not h[-1] > h[0]:
        return float("nan")
    k = int(np.argmax(h >= half))
    return t[k - 1] + (t[k] - t[k - 1]) * (half - h[k - 1]) / (h[k] - h[k - 1])


def interval(values, rng):
    v = np.asarray([x for x in values if np.isfinite(x)])
    if len(v) == 0:
        return float("nan"), float("nan"), float("nan"), 0
    draws = np.median(rng.choice(v, size=(2000, len(v)), replace=True), axis=1)
    return float(np.median(v)), float(np.quantile(draws, 0.025)), float(np.quantile(draws, 0.975)), len(v)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", default=os.path.join(os.path.dirname(__file__), "runs"))
    ap.add_argument("--plot")
    args = ap.parse_args()
    runs = {}
    for path in sorted(glob.glob(os.path.join(args.runs, "seed*_dt*.csv"))):
        if not os.path.exists(path[:-4] + ".json"):
            continue  # not finished
        m = re.search(r"seed(\d+)_dt([0-9.eE+-]+)\.csv$", path)
        runs[(float(m.group(2)), int(m.group(1)))] = read_run(path)
    if not runs:
        sys.exit(f"summarize.py: no finished runs in {args.runs}")
    dts = sorted({dt for dt, _ in runs})
    finest = dts[0]
    rng = np.random.default_rng(12345)

    def fmt(x):
        return f"{x:.4g}"

    print("| dt (s) | seeds | t_50 (s) | h(0.5 s) (mm) | h(1 s) (mm) | h(2 s) (mm) | h(2 s) - h0 (mm) | h_final/h_iso | "
          f"t_50 - t_50(dt={finest:g}), per seed (s) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for dt in dts:
        seeds = sorted(s for d, s in runs if d == dt)
        cells = []
        t50s = {s: t50(*runs[(dt, s)][:2]) for s in seeds}
        for q in ("t50", 0.5, 1.0, 2.0, "settle", "iso"):
            vals = []
            for s in seeds:
                t, h, meta = runs[(dt, s)]
                if q == "t50":
                    vals.append(t50s[s])
                elif q == "settle":
                    vals.append(1e3 * (h[-1] - h[0]))
                elif q == "iso":
                    vals.append(h[-1] / meta["h_iso"])
                else:
                    vals.append(1e3 * np.interp(q, t, h))
            med, lo, hi, n = interval(vals, rng)
            cells.append(f"{fmt(med)} [{fmt(lo)}, {fmt(hi)}]")
        diffs = []
        for s in seeds:
            if (finest, s) in runs and dt != finest:
                diffs.append(f"s{s} {t50s[s] - t50(*runs[(finest, s)][:2]):+.3f}")
        print(f"| {dt:g} | {len(seeds)} | " + " | ".join(cells) + f" | {', '.join(diffs) or '-'} |")

    seeds_all = sorted({s for _, s in runs})
    print("\nh(2 s) (mm), each seed's packed bed at every step:\n")
    print("| seed | " + " | ".join(f"dt = {dt:g} s" for dt in dts) + " |")
    print("|---|" + "---|" * len(dts))
    for s in seeds_all:
        cells = [f"{1e3 * runs[(dt, s)][1][-1]:.2f}" if (dt, s) in runs else "-" for dt in dts]
        print(f"| {s} | " + " | ".join(cells) + " |")

    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(8, 5))
        grid = np.linspace(0.0, 2.0, 401)
        colours = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9"]
        for k, dt in enumerate(dts):
            hs = np.array([np.interp(grid, *runs[(dt, s)][:2]) for s in sorted(s for d, s in runs if d == dt)]) * 1e3
            hs -= hs[:, :1]  # settlement since shaking started: each seed's bed starts at its own h0
            ax.fill_between(grid, np.min(hs, axis=0), np.max(hs, axis=0), color=colours[k % 6], alpha=0.15, lw=0)
            ax.plot(grid, np.median(hs, axis=0), color=colours[k % 6], lw=1.8,
                    label=f"dt = {dt:g} s: median of {len(hs)} seeds (band: min-max)")
        ax.set_xlabel("t since shaking started (s)")
        ax.set_ylabel("h - h0, settlement of the intruder (mm)")
        ax.set_title("Time-step study: 1000 grains, 15 cm box, Gamma 0.2 at 12 Hz", fontsize=11)
        ax.legend(loc="lower right", fontsize=9)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)
        print(f"\nwrote {args.plot}")


if __name__ == "__main__":
    main()
