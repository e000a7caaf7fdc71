#!/usr/bin/env python3
"""liquefy against SciPy's solve_ivp at equal accuracy, on the same machine in the same run.

The problem is the one `build/liquefy_bench` times (tests/bench/bench_sinking.cpp): the lab
scene (models/lab_experiment.toml, a 40 mm sphere), from rest at h0 to 10 t_half with 100
output intervals, no events. Its parameters (alpha, rho_eff, h0, t_half) come from
`liquefy sink --json`, so SciPy solves exactly what liquefy solves:

    inertial:   m h'' = g (m - rho_eff V_im(h)) - alpha h'
    overdamped: alpha h' = g (m - rho_eff V_im(h))
    linear:     h' = (h_eq - h) / tau

Three comparisons, each "SciPy's cheapest method and tolerance that is at least as accurate
as liquefy's entry" (max |h - h_ref| on the output grid, m; h_ref = DOP853 at rtol 1e-13,
its final depth printed beside liquefy's cvode-bdf one):
  1. the CVODE path: liquefy cvode-bdf at rtol 1e-6 on the inertial model;
  2. the analytic trajectory: liquefy's closed form on the linear model;
  3. the per-scene estimate: one final depth at the end of shaking on the footing scene
     (models/footing_on_sand.toml, a box: the closed form is exact), liquefy's
     allocation-free estimate of `sink --batch` (BM_EstimateSink, the mean over 1024 variants
     of the footing: amplitudes and densities varied, some rigid and answered earlier)
     against solve_ivp to the end of shaking of the base footing only, on the model `sink`
     picks: an estimate of the ratio, not a like-for-like per-row timing.
SciPy is timed with time.perf_counter (median of --repeats runs, each long enough to
measure); liquefy's figures are Google Benchmark medians from the same machine, taken in
this run. Speed figures, not a test: it prints a table and exits 0, or exits 77 (skipped)
when SciPy is absent.

    python3 tests/compare_scipy.py --build build
"""
import argparse
import json
import math
import pathlib
import statistics
import subprocess
import sys
import time

try:
    import numpy as np
    from scipy.integrate import solve_ivp
except ImportError:
    print("compare_scipy: SciPy is not installed (Debian: apt-get install python3-scipy): skipped")
    sys.exit(77)

try:
    import tomllib
except ImportError:  # Python < 3.11
    tomllib = None

G = 9.81  # m/s^2, liquefy's standard_gravity (include/liquefy/core/units.hpp)
METHODS = ["RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA"]


def cap_volume(r, h):
    """Immersed volume of a sphere of radius r at depth h (m^3), as liquefy's shape.hpp."""
    h = min(max(h, 0.0), 2.0 * r)
    return math.pi / 3.0 * (3.0 * r * h * h - h * h * h)


def cap_area(r, h):
    """Waterline area dV/dh (m^2)."""
    if h <= 0.0 or h >= 2.0 * r:
        return 0.0
    return math.pi * (2.0 * r * h - h * h)


class Sphere:
    def __init__(self, intruder):
        self.r = float(intruder["radius"])  # m
        self.volume = 4.0 / 3.0 * math.pi * self.r ** 3  # m^3
        self.height = 2.0 * self.r  # m

    def immersed(self, h):
        return cap_volume(self.r, h)

    def area(self, h):
        return cap_area(self.r, h)

    def __str__(self):
        return f"sphere r = {self.r} m"


class Box:
    def __init__(self, intruder):
        self.footprint = float(intruder["width"]) * float(intruder["length"])  # m^2
        self.height = float(intruder["height"])  # m
        self.volume = self.footprint * self.height  # m^3

    def immersed(self, h):
        return self.footprint * min(max(h, 0.0), self.height)

    def area(self, h):
        return self.footprint if 0.0 < h < self.height else 0.0

    def __str__(self):
        return f"box {self.footprint} m^2 x {self.height} m"


class Problem:
    def __init__(self, liquefy, scene, t_end=None):
        text = pathlib.Path(scene).read_text()
        if tomllib is None:
            sys.exit("compare_scipy: needs Python 3.11 (tomllib) to read the scene")
        cfg = tomllib.loads(text)
        intruder = cfg["intruder"]
        shapes = {"sphere": Sphere, "box": Box}
        if intruder.get("shape") not in shapes:
            sys.exit(f"compare_scipy: {scene}: intruder.shape must be sphere or box (is {intruder.get('shape')})")
        self.shape = shapes[intruder["shape"]](intruder)
        rho_b = float(intruder["density"])  # kg/m^3
        out = subprocess.run([liquefy, "sink", scene, "--json"], check=True, capture_output=True, text=True).stdout
        rep = json.loads(out)
        self.alpha = rep["alpha"]  # kg/s
        self.rho_eff = rep["rho_eff"]  # kg/m^3
        self.h0 = rep["h0"]  # m
        self.h_eq = rep["h_eq"]  # m
        self.model = rep["model"]
        self.mass = rho_b * self.shape.volume  # kg
        if abs(self.mass - self.alpha * rep["inertial_time"]) > 1e-9 * self.mass:
            sys.exit("compare_scipy: the mass from the scene disagrees with liquefy's m/alpha")
        self.beta = rep["beta"]  # m^2
        self.tau = self.alpha / (self.beta * G * self.rho_eff)  # s
        self.t_end = t_end or 10.0 * self.tau * math.log(2.0)  # s, as the bench: 10 t_half
        self.t_eval = np.linspace(0.0, self.t_end, 101)
        self.atol_scale = self.shape.height  # m: liquefy's default atol is rtol x the intruder height

    def force(self, h):
        return G * (self.mass - self.rho_eff * self.shape.immersed(h))

    def rhs(self, model):
        m, a, f = self.mass, self.alpha, self.force
        if model == "inertial":
            return lambda t, y: [y[1], (f(y[0]) - a * y[1]) / m]
        if model == "overdamped":
            return lambda t, y: [f(y[0]) / a]
        return lambda t, y: [(self.h_eq - y[0]) / self.tau]

    def jac(self, model):
        if model == "inertial":
            return lambda t, y: [[0.0, 1.0], [-G * self.rho_eff * self.shape.area(y[0]) / self.mass, -self.alpha / self.mass]]
        if model == "overdamped":
            return lambda t, y: [[-G * self.rho_eff * self.shape.area(y[0]) / self.alpha]]
        return lambda t, y: [[-1.0 / self.tau]]

    def y0(self, model):
        return [self.h0, 0.0] if model == "inertial" else [self.h0]

    def solve(self, model, method, rtol, grid=True):
        kw = {"jac": self.jac(model)} if method in ("Radau", "BDF", "LSODA") else {}
        sol = solve_ivp(self.rhs(model), (0.0, self.t_end), self.y0(model), method=method, rtol=rtol,
                        atol=rtol * self.atol_scale, t_eval=self.t_eval if grid else None, **kw)
        if not sol.success:
            raise RuntimeError(sol.message)
        return sol.y[0]


def timed(fn, repeats):
    """Median seconds per call over `repeats` batches, each batch at least ~50 ms."""
    t0 = time.perf_counter()
    fn()
    once = max(time.perf_counter() - t0, 1e-7)
    loops = max(1, int(0.05 / once))
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(loops):
            fn()
        samples.append((time.perf_counter() - t0) / loops)
    return statistics.median(samples)


def cheapest_scipy(pb, model, target_err, ref, repeats, grid=True):
    """(seconds, method, rtol, error) of the cheapest SciPy setting with error <= target."""
    best = None
    for method in METHODS:
        for k in range(3, 14):
            rtol = 10.0 ** -k
            try:
                h = pb.solve(model, method, rtol, grid)
            except (RuntimeError, ValueError):
                continue
            err = float(np.max(np.abs(h - ref))) if grid else abs(h[-1] - ref[-1])
            if err <= target_err:
                secs = timed(lambda: pb.solve(model, method, rtol, grid), repeats)
                if best is None or secs < best[0]:
                    best = (secs, method, rtol, err)
                break  # looser settings of this method all missed; tighter cost more
    return best


def liquefy_bench(build, names, repeats):
    """{benchmark name: (median seconds per iteration, counters)} from liquefy_bench."""
    exe = pathlib.Path(build) / "liquefy_bench"
    pattern = "^(" + "|".join(names) + ")$"
    out = subprocess.run([str(exe), f"--benchmark_filter={pattern}", f"--benchmark_repetitions={repeats}",
                          "--benchmark_report_aggregates_only=true", "--benchmark_format=json"],
                         check=True, capture_output=True, text=True).stdout
    res = {}
    unit = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
    for b in json.loads(out)["benchmarks"]:
        if b.get("aggregate_name") == "median":
            res[b["run_name"]] = (b["real_time"] * unit[b["time_unit"]], b)
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default="build", help="build directory with liquefy and liquefy_bench")
    ap.add_argument("--scene", default=str(pathlib.Path(__file__).resolve().parent.parent / "models" / "lab_experiment.toml"))
    ap.add_argument("--repeats", type=int, default=5, help="timing repeats, median reported")
    ap.add_argument("--estimate-benchmark", default="BM_EstimateSink",
                    help="liquefy_bench entry timing one per-scene estimate (sink --batch's)")
    ap.add_argument("--estimate-scene", default=str(pathlib.Path(__file__).resolve().parent.parent / "models" / "footing_on_sand.toml"),
                    help="the scene that entry estimates")
    args = ap.parse_args()
    liquefy = str(pathlib.Path(args.build) / "liquefy")
    pb = Problem(liquefy, args.scene)

    names = ["BM_Integrator/.*", args.estimate_benchmark]
    lq = liquefy_bench(args.build, names, args.repeats)
    missing = [n for n in ["BM_Integrator/cvode-bdf", "BM_Integrator/closed-form", args.estimate_benchmark] if n not in lq]
    if missing:
        sys.exit(f"compare_scipy: liquefy_bench has no {', '.join(missing)}")

    rows = []
    # 1. CVODE path, inertial trajectory.
    ref_in = pb.solve("inertial", "DOP853", 1e-13)
    lq_secs, lq_b = lq["BM_Integrator/cvode-bdf"]
    scipy_in = cheapest_scipy(pb, "inertial", lq_b["max_err_m"], ref_in, args.repeats)
    rows.append(("CVODE path: inertial trajectory (101 points)", "cvode-bdf rtol 1e-6", lq_secs, lq_b["max_err_m"],
                 scipy_in, 20.0))
    # liquefy's cheapest integrator on the inertial model at least as accurate (no target).
    fastest = min(((v[0], k.split("/")[1], v[1]["max_err_m"]) for k, v in lq.items()
                   if k.startswith("BM_Integrator/") and v[1].get("label") == "inertial"
                   and v[1]["max_err_m"] <= lq_b["max_err_m"]), default=None)
    if fastest:
        rows.append(("  liquefy's cheapest method at that accuracy", fastest[1] + " rtol 1e-6", fastest[0], fastest[2], scipy_in, 0.0))
    # 2. Analytic trajectory, linear model. The closed form is exact to round-off: SciPy is
    # asked for 1e-9 m (3e-8 of the motion), near the best its methods reach.
    ref_lin = pb.h_eq + (pb.h0 - pb.h_eq) * np.exp(-pb.t_eval / pb.tau)
    lq_secs, lq_b = lq["BM_Integrator/closed-form"]
    target = max(lq_b["max_err_m"], 1e-9)
    rows.append(("analytic trajectory: linear model (101 points)", "closed-form", lq_secs, lq_b["max_err_m"],
                 cheapest_scipy(pb, "linear", target, ref_lin, args.repeats), 0.0))  # no target: the 1000x is per scene (3.)
    # 3. One final depth per scene: the footing (a box: V_im linear, so the closed form is
    # exact), h at the end of its shaking, through the model sink picks; SciPy integrates to
    # t_end and keeps the last point, asked for 1e-9 of the motion.
    lq_secs, _ = lq[args.estimate_benchmark]
    foot = Problem(liquefy, args.estimate_scene, t_end=float(tomllib.loads(pathlib.Path(args.estimate_scene).read_text())["shaking"]["duration"]))
    ref_end = foot.solve(foot.model, "DOP853", 1e-13, grid=False)
    rows.append((f"per-scene estimate: h(end of shaking), {foot.model}", args.estimate_benchmark, lq_secs, 0.0,
                 cheapest_scipy(foot, foot.model, 1e-9 * abs(foot.h0 - foot.h_eq), ref_end, args.repeats, grid=False), 1000.0))

    cross = abs(ref_in[-1] - lq["BM_Integrator/cvode-bdf"][1]["h_final"]) if "h_final" in lq["BM_Integrator/cvode-bdf"][1] else None
    print(f"scene {args.scene}: {pb.shape}, alpha = {pb.alpha:.6g} kg/s, t_end = {pb.t_end:.4g} s")
    print(f"{'comparison':48s} {'liquefy':>22s} {'time':>10s} {'max err (m)':>12s} | {'SciPy best':>18s} {'time':>10s} {'max err (m)':>12s} {'speed-up':>9s} {'target':>7s}")
    ok = True
    for what, lname, lsecs, lerr, best, goal in rows:
        goal_text = ">=" + format(goal, ".0f") + "x" if goal else ""
        if best is None:
            print(f"{what:48s} {lname:>22s} {lsecs*1e6:9.3f}us {lerr:12.3g} | {'none reaches it':>18s}")
            continue
        secs, method, rtol, err = best
        ratio = secs / lsecs
        ok &= ratio >= goal
        print(f"{what:48s} {lname:>22s} {lsecs*1e6:9.3f}us {lerr:12.3g} | {method + ' rtol ' + format(rtol, '.0e'):>18s} "
              f"{secs*1e6:9.1f}us {err:12.3g} {ratio:8.0f}x {goal_text:>7s}")
    if cross is not None:
        print(f"reference cross-check: |h_final DOP853(1e-13) - liquefy cvode-bdf(1e-6)| = {cross:.3g} m")
    print("all speed targets met" if ok else "some speed targets NOT met")
    return 0


if __name__ == "__main__":
    sys.exit(main())
