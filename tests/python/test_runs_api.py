"""batch, analyze, fit and dem from Python against the CLI: the same values as its --json (or
its results CSV) on the bundled scenes and the committed reference runs, the same errors as
exceptions, and progress callbacks that report and can stop a run."""
import csv
import json
import math
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import liquefy

SOURCE = os.environ.get("LIQUEFY_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("LIQUEFY_BINARY", os.path.join(SOURCE, "build", "liquefy"))
LAB = os.path.join(SOURCE, "models", "lab_experiment.toml")
FOOTING = os.path.join(SOURCE, "models", "footing_on_sand.toml")
SITES = os.path.join(SOURCE, "models", "sites_example.csv")
PAPER_DEM = os.path.join(SOURCE, "models", "paper_dem.toml")
# The ensemble reference's H.L. grid: 9 points x 3 seeds.
RUNS = os.path.join(SOURCE, "fits", "paper_dem", "hl")
# The reference calibration's options (README, "The reference sweep and calibration"), without the PGV
# exponent, the leave-one-out and the comparison, which only add parameters and refits.
FIT_FLAGS = ["--model", "overdamped", "--depth-factor-per-run", "--factor-range", "0.3", "1.5"]
FIT_KW = dict(model="overdamped", depth_factor_per_run=True, factor_range=(0.3, 1.5))


@pytest.fixture(autouse=True)
def in_source_dir(monkeypatch):
    """The committed runs name their scene relative to the repository (models/paper_dem.toml),
    as `liquefy fit` run from the root reads it: the CLI and the module both run there."""
    monkeypatch.chdir(SOURCE)


def cli(*args, check=True, env=None):
    r = subprocess.run([BINARY, *args], capture_output=True, text=True,
                       env=None if env is None else {**os.environ, **env})
    if check:
        assert r.returncode == 0, r.stderr
    return r


def cli_json(*args, env=None):
    return json.loads(cli(*args, "--json", env=env).stdout)


def cli_errors(*args):
    """The CLI's error lines without their 'liquefy: ...: ' prefix (with the indented lines
    that continue a message), and its exit code."""
    r = cli(*args, check=False)
    prefixes = ("liquefy: error: ", "liquefy: numerical failure: ", "liquefy: I/O error: ")
    lines = []
    for line in r.stderr.splitlines():
        if line.startswith(prefixes):
            lines.append(next(line[len(p):] for p in prefixes if line.startswith(p)))
        elif lines and line.startswith("  "):
            lines.append(line)
    return lines, r.returncode


def same(got, want, key):
    """One value of --json: numbers to 1e-12 relative (the same doubles, printed with 17 digits
    by the CLI), lists element by element, the rest exactly."""
    if isinstance(want, float) and isinstance(got, (float, int)):
        assert got == pytest.approx(want, rel=1e-12, abs=0), key
    elif isinstance(want, list):
        assert len(got) == len(want), key
        for i, (g, w) in enumerate(zip(got, want)):
            same(g, w, f"{key}[{i}]")
    else:
        assert got == want, key


def read_csv(path):
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(line for line in f if line.strip() and not line.startswith("#"))]
    return rows[0], rows[1:]


def table_of_csv(path):
    """A CSV of sites as a dict of numpy columns (float where every value is a number)."""
    header, rows = read_csv(path)
    table = {}
    for j, name in enumerate(header):
        values = [r[j] for r in rows]
        try:
            table[name] = np.array([float(v) for v in values])
        except ValueError:
            table[name] = np.array(values)
    return table


def write_table_csv(path, table):
    names = list(table)
    with open(path, "w") as f:
        f.write(",".join(names) + "\n")
        for i in range(len(table[names[0]])):
            f.write(",".join(repr(float(table[n][i])) if table[n].dtype.kind == "f" else str(table[n][i])
                             for n in names) + "\n")


def assert_batch_matches_csv(got, out_csv, n):
    header, rows = read_csv(out_csv)
    assert len(rows) == n
    np.testing.assert_array_equal(got["row"], np.arange(n))
    for j, name in enumerate(header):
        if name == "line":
            continue
        col = [r[j] for r in rows]
        assert name in got, name
        a = got[name]
        assert len(a) == n, name
        if a.dtype.kind == "f":
            want = np.array([float(v) if v else math.nan for v in col])
            # The CLI writes the shortest exact form (std::to_chars): equal doubles.
            np.testing.assert_array_equal(a, want, err_msg=name)
        else:
            assert [str(x) for x in a] == col, name


# ---- batch -----------------------------------------------------------------------------------

def test_batch_of_the_example_sites_is_the_cli_results(tmp_path):
    out = tmp_path / "results.csv"
    cli("sink", FOOTING, "--batch", SITES, "--out", str(out), "--no-progress")
    table = table_of_csv(SITES)
    got = liquefy.batch(liquefy.load_scene(FOOTING), table, threads=2)
    assert_batch_matches_csv(got, out, len(table["medium.friction"]))
    assert set(got["regime"]) <= {"rigid", "hl", "gel"} and len(set(got["regime"])) >= 2


def test_batch_grid_with_ids_and_integration_matches_cli(tmp_path):
    # The lab sphere: amplitudes across the H.L. and G.E.L. boundaries, a bool column, an id
    # copied through, and rows that integrate (settling: the sphere reaches its depth).
    n = 300
    i = np.arange(n)
    table = {
        "site": np.array([f"s{k}" for k in i]),
        "shaking.amplitude_m": 0.001 + 0.01 * (i % 50) / 50,
        "shaking.frequency_Hz": 1.0 + (i % 7) * 0.25,
        "intruder.density_kg_m3": 900.0 + (i % 130),
        "medium.saturated": (i % 5) != 0,
    }
    csv_table = dict(table)
    csv_table["medium.saturated"] = np.where(table["medium.saturated"], "true", "false")
    write_table_csv(tmp_path / "sites.csv", csv_table)
    cli("sink", LAB, "--batch", str(tmp_path / "sites.csv"), "--out", str(tmp_path / "r.csv"), "--no-progress")
    got = liquefy.batch(liquefy.load_scene(LAB), table)
    assert_batch_matches_csv(got, tmp_path / "r.csv", n)
    assert list(got["site"]) == list(table["site"])
    assert any(m.startswith(("inertial/", "overdamped/")) for m in got["model"])


def test_batch_bad_column_is_the_cli_error(tmp_path):
    table = {"shaking.amplitud_m": np.array([0.003]), "shaking.frequency_Hz": np.array([1.6])}
    write_table_csv(tmp_path / "bad.csv", table)
    lines, rc = cli_errors("sink", LAB, "--batch", str(tmp_path / "bad.csv"), "--out", str(tmp_path / "r.csv"))
    assert rc == 2 and lines
    with pytest.raises(liquefy.ConfigError) as e:
        liquefy.batch(liquefy.load_scene(LAB), table)
    assert str(e.value).split("\n") == [line.replace(str(tmp_path / "bad.csv"), "<table>") for line in lines]
    assert "did you mean" in str(e.value) or "shaking.amplitude_m" in str(e.value)
    assert e.value.problems[0]["key"] == "shaking.amplitud_m"


def test_batch_bad_values_name_the_rows_as_the_cli_names_lines(tmp_path):
    table = {"medium.porosity": np.array([0.4, 1.3, 0.35, math.nan]), "shaking.amplitude_m": np.full(4, 0.003)}
    write_table_csv(tmp_path / "bad.csv", table)
    lines, rc = cli_errors("sink", LAB, "--batch", str(tmp_path / "bad.csv"), "--out", str(tmp_path / "r.csv"))
    assert rc == 2 and len(lines) == 2
    with pytest.raises(liquefy.ConfigError) as e:
        liquefy.batch(liquefy.load_scene(LAB), table)
    assert str(e.value).split("\n") == [line.replace(str(tmp_path / "bad.csv"), "<table>") for line in lines]
    # Row 1 of the table is line 3 of its CSV (the header is line 1).
    assert [p["where"] for p in e.value.problems] == ["<table>:3", "<table>:5"]


def test_batch_refuses_ragged_and_empty_tables():
    scene = liquefy.load_scene(LAB)
    with pytest.raises(liquefy.ConfigError, match="has 2 rows, the columns before it 3"):
        liquefy.batch(scene, {"shaking.amplitude_m": np.full(3, 0.003), "shaking.frequency_Hz": np.ones(2)})
    with pytest.raises(liquefy.ConfigError, match="is empty"):
        liquefy.batch(scene, {})
    with pytest.raises(liquefy.ConfigError, match="no rows"):
        liquefy.batch(scene, {"shaking.amplitude_m": np.zeros(0)})
    with pytest.raises(liquefy.ConfigError, match="comma"):
        liquefy.batch(scene, {"site": np.array(["a,b"]), "shaking.amplitude_m": np.full(1, 0.003)})
    with pytest.raises(liquefy.ConfigError, match="threads"):
        liquefy.batch(scene, {"shaking.amplitude_m": np.full(1, 0.003)}, threads=-1)


def test_batch_columns_are_the_cli_allowed_columns():
    cols = liquefy.batch_columns(liquefy.load_scene(LAB))
    assert "shaking.amplitude_m" in cols and "intruder.radius_m" in cols and "intruder.width_m" not in cols
    assert "intruder.width_m" in liquefy.batch_columns(liquefy.load_scene(FOOTING))
    # What dict() takes (pairs, a DataFrame) is a table too.
    scene = liquefy.load_scene(LAB)
    cols = {"shaking.amplitude_m": np.array([0.002, 0.004]), "shaking.frequency_Hz": np.array([1.6, 2.0])}
    a, b = liquefy.batch(scene, cols), liquefy.batch(scene, list(cols.items()))
    assert set(a) == set(b) and all(np.array_equal(a[k], b[k]) for k in a if a[k].dtype.kind != "f")
    assert all(np.array_equal(a[k], b[k], equal_nan=True) for k in a if a[k].dtype.kind == "f")


def test_batch_releases_the_gil():
    # A Python thread keeps counting while a batch runs in another: it could not if the batch
    # held the GIL (it would get at most the few switch intervals before the call enters C++).
    n = 100_000
    i = np.arange(n)
    table = {"shaking.amplitude_m": 0.005 + 0.06 * (i % 1000) / 1000, "shaking.frequency_Hz": 0.8 + (i % 7) * 0.3}
    scene = liquefy.load_scene(FOOTING)
    done = threading.Event()
    wall = {}

    def work():
        t0 = time.perf_counter()
        liquefy.batch(scene, table, threads=1)
        wall["s"] = time.perf_counter() - t0
        done.set()

    counts = 0
    t = threading.Thread(target=work)
    t.start()
    time.sleep(0.01)  # the batch thread is inside the call
    while not done.is_set():
        counts += 1
    t.join()
    # 1e4 loop iterations take ~1 ms of one core; the batch takes far longer than that.
    assert wall["s"] > 0.02 and counts > 10_000, (wall, counts)


# ---- analyze ---------------------------------------------------------------------------------

def test_analyze_matches_cli_on_the_reference_runs():
    ref = cli_json("analyze", RUNS, "--h-inf-from-final")
    seen = []
    got = liquefy.analyze(RUNS, h_inf_from_final=True, progress=lambda stage, f: seen.append(f))
    assert len(got["runs"]) == len(ref["runs"]) == 27
    for g, w in zip(got["runs"], ref["runs"]):
        for k in w:
            same(g[k], w[k], f"{w['file']}: {k}")
        assert g["t"].shape == g["chi"].shape == g["h"].shape and g["chi"][-1] == pytest.approx(w["chi_final"], rel=1e-12)
    for k in ref["summary"]:
        same(got["summary"][k], ref["summary"][k], k)
    assert seen == sorted(seen) and seen[-1] == 1.0 and len(seen) == 28


def test_analyze_missing_path_is_the_cli_error(tmp_path):
    missing = str(tmp_path / "nope.csv")
    lines, rc = cli_errors("analyze", missing)
    assert rc == 2 and len(lines) == 1
    with pytest.raises(liquefy.ConfigError) as e:
        liquefy.analyze([missing])
    assert str(e.value) == lines[0]


def test_analyze_bad_run_file_is_the_cli_error(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("# shaking: gamma = 0.1\nt_s,h_m,chi\n0,0.01,1\nx,0.01,1\n")
    lines, rc = cli_errors("analyze", str(bad))
    assert rc != 0 and lines
    with pytest.raises(liquefy.Error) as e:
        liquefy.analyze(str(bad))
    assert str(e.value).split("\n") == lines


# ---- fit -------------------------------------------------------------------------------------

def test_fit_matches_cli_on_the_reference_runs():
    ref = cli_json("fit", RUNS, *FIT_FLAGS, "--no-leave-one-out", "--no-compare", "--no-progress")
    got = liquefy.fit(RUNS, leave_one_out=False, compare=False, **FIT_KW)
    for k in ref:
        same(got[k], ref[k], k)
    assert got["quality"] in ("sound", "weak") and got["leave_one_out"] == []
    assert 0.01 < got["constant"] < 0.05  # the README's 0.032 m at n = 1: a physical C, not the start 0.02
    fits = got["run_fits"]
    assert [f["name"] for f in fits] == ref["runs"] and len(fits) == 27
    for f, rms in zip(fits, ref["run_rms_misfit"]):
        assert f["t"].shape == f["chi"].shape == f["chi_model"].shape
        assert math.sqrt(np.mean((f["chi_model"] - f["chi"]) ** 2)) == pytest.approx(rms, rel=1e-9)


def test_fit_progress_reports_and_its_exception_stops_the_fit():
    seen = []
    liquefy.fit(RUNS, leave_one_out=False, compare=False, progress=lambda s, f: seen.append((s, f)), **FIT_KW)
    assert len(seen) >= 3 and seen[-1] == ("done", 1.0) and all(0.0 <= f <= 1.0 for _, f in seen)
    assert seen[0][0].startswith("fit")

    class Enough(Exception):
        pass

    calls = []

    def stop(stage, fraction):
        calls.append(stage)
        if len(calls) == 2:
            raise Enough("stop here")

    # From GSL's iterations (lm) and from inside NLopt's objective (nlopt) alike.
    for optimizer in ("lm", "nlopt"):
        calls.clear()
        with pytest.raises(Enough, match="stop here"):
            liquefy.fit(RUNS, leave_one_out=False, compare=False, progress=stop, optimizer=optimizer, **FIT_KW)
        assert len(calls) == 2, optimizer  # no callback after the one that raised: the fit stopped
    # The module is still usable after a stopped call.
    assert liquefy.thresholds(liquefy.load_scene(LAB))["gamma_hl"] > 0


def test_fit_errors_are_the_cli_errors(tmp_path):
    missing = str(tmp_path / "nope")
    lines, rc = cli_errors("fit", missing)
    assert rc == 2 and len(lines) == 1
    with pytest.raises(liquefy.ConfigError) as e:
        liquefy.fit(missing)
    assert str(e.value) == lines[0]
    # Options: the CLI's messages, each under the keyword's name instead of the flag's
    # (--max-evaluations -> max_evaluations).
    lines, rc = cli_errors("fit", RUNS, "--model", "bogus", "--max-evaluations", "0", "--record-law", "bogus")
    assert rc == 2 and len(lines) == 4
    with pytest.raises(liquefy.ConfigError) as e:
        liquefy.fit(RUNS, model="bogus", max_evaluations=0, record_law="bogus")

    def keyword(line):
        flag, rest = line.split(" ", 1)
        return flag[2:].replace("-", "_") + " " + rest
    assert str(e.value).split("\n") == [keyword(line) for line in lines]
    assert [p["key"] for p in e.value.problems][:2] == ["model", "max_evaluations"]
    assert e.value.problems[-1]["key"] == "record_law"
    # Runs with no H.L. run among them.
    rigid = os.path.join(SOURCE, "fits", "paper_dem", "rigid_gel", "sat_g0.01_f12_s1.csv")
    lines, rc = cli_errors("fit", rigid)
    with pytest.raises(liquefy.ConfigError) as e:
        liquefy.fit(rigid)
    assert rc == 2 and str(e.value).split("\n") == lines


def test_fit_unwritable_out_is_the_cli_io_error(tmp_path):
    blocker = tmp_path / "plain"  # a file where the directory would go
    blocker.write_text("not a directory\n")
    out = str(blocker / "drag.toml")
    lines, rc = cli_errors("fit", RUNS, *FIT_FLAGS, "--no-leave-one-out", "--no-compare", "--out", out)
    assert rc == 4 and len(lines) == 1
    with pytest.raises(liquefy.IoError) as e:
        liquefy.fit(RUNS, leave_one_out=False, compare=False, out=out, **FIT_KW)
    assert str(e.value) == lines[0]


def test_fit_writes_the_calibration_that_sink_reads(tmp_path):
    out = tmp_path / "drag.toml"
    got = liquefy.fit(RUNS, leave_one_out=False, compare=False, out=out, **FIT_KW)
    ref = cli_json("sink", PAPER_DEM, "--calibration", str(out))
    assert ref["drag_constant"] == pytest.approx(got["constant"], rel=1e-12)
    assert ref["drag_constant_source"] == "calibration"


# ---- dem -------------------------------------------------------------------------------------

SMALL = {"dem.count": 120, "dem.box_width": 0.05}  # packs in about a second (tests/cli/test_dem_cli.cpp)


@pytest.fixture(scope="module")
def bed_cache(tmp_path_factory):
    """One bed cache for the module's DEM runs: the bed is packed once."""
    return str(tmp_path_factory.mktemp("bed_cache"))


def test_dem_small_run_matches_cli(tmp_path, bed_cache):
    cache = bed_cache
    out = tmp_path / "t.csv"
    ref = cli_json("dem", PAPER_DEM, "--set", "dem.count=120", "--set", "dem.box_width=0.05", "--duration", "0.02",
                   "--bed-cache", cache, "--out", str(out), "--no-progress", "--threads", "1")
    seen = []
    got = liquefy.dem(liquefy.load_scene(PAPER_DEM, SMALL), duration=0.02, bed_cache=cache, threads=1,
                      progress=lambda s, f: seen.append((s, f)))
    skip = {"wall_s", "shake_wall_s", "shake_particle_steps_per_s", "resumed"}
    for k in ref:
        if k not in skip:
            same(got[k], ref[k], k)
    header, rows = read_csv(out)
    data = np.array([[float(x) for x in r] for r in rows])
    for j, name in enumerate(header):
        col = name.split("_")[0] if name not in ("box_x_m", "h_level_m") else name[:-2]
        np.testing.assert_allclose(got[col], data[:, j], rtol=1e-15, atol=0, err_msg=name)
    fractions = [f for _, f in seen]
    assert fractions == sorted(fractions) and fractions[-1] == pytest.approx(1.0)
    assert any(s == "shaking" for s, _ in seen)


def test_dem_errors_and_a_stopping_callback(bed_cache):
    with pytest.raises(liquefy.ConfigError, match="dem table is missing|table is missing"):
        liquefy.dem(liquefy.load_scene(LAB), duration=0.01)
    scene = liquefy.load_scene(PAPER_DEM, SMALL)
    # The CLI's messages, the flags' names as the keywords'.
    lines, rc = cli_errors("dem", PAPER_DEM, "--amplitude", "0.001", "--gamma", "-0.1", "--duration", "0.01")
    assert rc == 2 and len(lines) == 2
    with pytest.raises(liquefy.ConfigError) as e:
        liquefy.dem(scene, amplitude=0.001, gamma=-0.1, duration=0.01)
    assert str(e.value).split("\n") == [line.replace("--", "") for line in lines]
    assert [p["key"] for p in e.value.problems] == ["gamma", "gamma"]
    with pytest.raises(liquefy.ConfigError, match="dem.cuont"):
        liquefy.load_scene(PAPER_DEM, {**SMALL, "dem.cuont": 3})

    # Raised while the intruder settles (inside the library's DemRun): the run stops there.
    stages = []

    def stop(stage, fraction):
        stages.append(stage)
        if stage != "packing":
            raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        liquefy.dem(scene, duration=0.02, bed_cache=bed_cache, threads=1, progress=stop)
    assert stages[-1] != "shaking" and stages.count(stages[-1]) == 1


# ---- the README ------------------------------------------------------------------------------

def test_readme_python_examples_run(tmp_path, monkeypatch, bed_cache):
    """Every `>>>` statement of the README's Python section runs, in order, from the
    repository root (its outputs are not compared: the values are tested above)."""
    monkeypatch.setenv("LIQUEFY_CACHE", bed_cache)
    text = open(os.path.join(SOURCE, "README.md")).read()
    section = text[text.index("**Python (`import liquefy`).**"):text.index("\n## Tests")]
    statements, current = [], None
    for line in section.splitlines():
        if line.startswith(">>> "):
            if current is not None:
                statements.append(current)
            current = line[4:]
        elif line.startswith("... ") and current is not None:
            current += "\n" + line[4:]
        elif current is not None:
            statements.append(current)
            current = None
    assert len(statements) >= 15
    namespace = {}
    for st in statements:
        exec(compile(st, "README.md", "exec"), namespace)
    assert namespace["d"]["regime"] in ("rigid", "hl", "gel", "too_short")
    assert 0.015 < namespace["f"]["constant"] < 0.035


def test_dem_under_a_record_matches_the_cli(tmp_path, bed_cache):
    """load_scene(motion=...) drives the DEM's walls with the record as `dem --motion` does."""
    record = os.path.join(SOURCE, "models", "motions", "kt_f6_8s.AT2")
    cut = {"shaking.target_pga": 0.1, "shaking.end": 0.02}
    ref = cli_json("dem", PAPER_DEM, "--set", "dem.count=120", "--set", "dem.box_width=0.05", "--motion", record,
                   "--set", "shaking.target_pga=0.1", "--set", "shaking.end=0.02", "--bed-cache", bed_cache,
                   "--no-progress", "--threads", "1")
    got = liquefy.dem(liquefy.load_scene(PAPER_DEM, {**SMALL, **cut}, motion=record), bed_cache=bed_cache, threads=1)
    assert got["duration"] == pytest.approx(0.02, abs=1e-12)  # the record's cut is the default duration
    for k in ("motion_fnv1a64", "motion_factor", "motion_window", "gamma", "pgv", "chi_final", "h_final", "accel_sd"):
        same(got[k], ref[k], k)
    assert got["motion_file"] == ref["motion_file"] == record
    with pytest.raises(liquefy.ConfigError, match="gamma does not apply to a record"):
        liquefy.dem(liquefy.load_scene(PAPER_DEM, {**SMALL, **cut}, motion=record), gamma=0.1, bed_cache=bed_cache)
