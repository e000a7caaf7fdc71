"""The Python module against the CLI: the same values as `liquefy ... --json` on the bundled
scenes, and the same errors, as exceptions, on bad input."""
import concurrent.futures
import glob
import json
import math
import os
import subprocess

import numpy as np
import pytest

import liquefy

SOURCE = os.environ.get("LIQUEFY_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("LIQUEFY_BINARY", os.path.join(SOURCE, "build", "liquefy"))
SCENES = sorted(glob.glob(os.path.join(SOURCE, "models", "*.toml")))
LAB = os.path.join(SOURCE, "models", "lab_experiment.toml")


def cli(*args, check=True):
    r = subprocess.run([BINARY, *args], capture_output=True, text=True)
    if check:
        assert r.returncode == 0, r.stderr
    return r


def cli_json(*args):
    return json.loads(cli(*args, "--json").stdout)


def assert_matches(py, ref, keys=None):
    """Every key of the CLI's JSON (or `keys`) has the same value in `py` (dict or object)."""
    get = py.get if isinstance(py, dict) else lambda k: getattr(py, k)
    for k in keys or ref:
        want, got = ref[k], get(k)
        if isinstance(want, float):
            assert got == pytest.approx(want, rel=1e-12, abs=0), k
        else:
            assert got == want, k


def test_bundled_scenes_exist():
    assert len(SCENES) >= 4


@pytest.mark.parametrize("path", SCENES, ids=os.path.basename)
def test_thresholds_match_cli(path):
    ref = cli_json("thresholds", path)
    got = liquefy.thresholds(liquefy.load_scene(path))
    assert set(got) == set(ref)
    assert_matches(got, ref)


SINK_KEYS = ["regime", "gamma", "pga", "pgv", "rho_eff", "gamma_hl", "gamma_gel_immersed", "h0", "h_eq",
             "t_half", "h_final", "settlement", "t_end", "model", "integrator", "reason", "sinks_through",
             "status", "stop_reason", "t_settled", "t_full_immersion", "t_bottom", "drag_t_half", "alpha",
             "beta", "inertial_time", "steps", "rhs_evals", "jac_evals", "notes", "tolerance", "error_bound",
             "rung"]


@pytest.mark.parametrize("path", SCENES, ids=os.path.basename)
def test_sink_matches_cli(path):
    ref = cli_json("sink", path)
    r = liquefy.sink(liquefy.load_scene(path))
    assert_matches(r, ref, SINK_KEYS)
    n = len(r.t)
    assert n >= 2 and all(isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == (n,)
                          for a in (r.t, r.h, r.v, r.chi))
    assert np.all(np.diff(r.t) > 0)
    assert r.h[0] == pytest.approx(r.h0, rel=1e-12) and r.h[-1] == pytest.approx(r.h_final, rel=1e-12)
    assert "h_final" in r.summary()


def test_sink_trajectory_matches_cli_csv(tmp_path):
    out = tmp_path / "lab.csv"
    cli("sink", LAB, "--out", str(out))
    rows = np.array([[float(x) for x in line.split(",")] for line in out.read_text().splitlines()
                     if line and not line.startswith("#") and line[0] not in "tT"])
    r = liquefy.sink(liquefy.load_scene(LAB))
    assert rows.shape == (len(r.t), 4)
    for col, a in enumerate((r.t, r.h, r.v, r.chi)):
        np.testing.assert_allclose(a, rows[:, col], rtol=1e-14, atol=0)


def test_overrides_and_options_match_cli():
    ref = cli_json("sink", LAB, "--set", "shaking.frequency=2.5", "--set", "solver.rtol=1e-9",
                   "--model", "overdamped", "--tolerance", "0.05")
    scene = liquefy.load_scene(LAB, {"shaking.frequency": 2.5, "solver.rtol": 1e-9})
    r = liquefy.sink(scene, model="overdamped", tolerance=0.05)
    assert_matches(r, ref, SINK_KEYS)
    assert r.model == "overdamped"
    ref = cli_json("sink", LAB, "--integrator", "rk4")
    assert_matches(liquefy.sink(liquefy.load_scene(LAB), integrator="rk4"), ref, SINK_KEYS)


def test_scene_from_dict_equals_file():
    scene = {
        "medium": {"grain_density": 1050.0, "fluid_density": 1000.0, "porosity": 0.355, "friction": 0.48,
                   "saturated": True},
        "intruder": {"shape": "sphere", "radius": 0.02, "density": 1030.0, "immersed_fraction": 0.12},
        "shaking": {"amplitude": 0.0035, "frequency": 1.6},
        "drag": {"law": "pgv", "constant": 0.02},
        "solver": {"model": "auto", "integrator": "auto", "rtol": 1e-8, "settle_tolerance": 1e-3},
    }
    from_dict = liquefy.load_scene(scene)
    from_file = liquefy.load_scene(LAB)
    a, b = liquefy.thresholds(from_dict), liquefy.thresholds(from_file)
    assert a.pop("scene") == "<dict>" and b.pop("scene") == LAB
    assert a == b
    assert liquefy.sink(from_dict).h_final == liquefy.sink(from_file).h_final


def cli_errors(*args):
    """The CLI's error lines without their 'liquefy: ...: ' prefix, and its exit code."""
    r = cli(*args, check=False)
    prefixes = ("liquefy: error: ", "liquefy: numerical failure: ", "liquefy: I/O error: ")
    lines = [line for line in r.stderr.splitlines() if line.startswith(prefixes)]
    return [next(line[len(p):] for p in prefixes if line.startswith(p)) for line in lines], r.returncode


def test_config_error_carries_the_cli_message():
    lines, rc = cli_errors("thresholds", LAB, "--set", "medium.porosity=1.3", "--set", "intruder.radius=-1")
    assert rc == 2 and len(lines) == 2
    with pytest.raises(liquefy.ConfigError) as e:
        liquefy.load_scene(LAB, {"medium.porosity": 1.3, "intruder.radius": -1})
    assert str(e.value).split("\n") == lines
    assert {p["key"] for p in e.value.problems} == {"medium.porosity", "intruder.radius"}
    assert "medium.porosity" in str(e.value) and "< 1" in str(e.value)
    assert isinstance(e.value, liquefy.Error)


def test_config_error_on_bad_options():
    scene = liquefy.load_scene(LAB)
    with pytest.raises(liquefy.ConfigError, match="model = 'bogus' is not a model"):
        liquefy.sink(scene, model="bogus")
    with pytest.raises(liquefy.ConfigError, match="integrator = 'bogus' is not an integrator"):
        liquefy.sink(scene, integrator="bogus")
    with pytest.raises(liquefy.ConfigError, match="^tolerance "):
        liquefy.sink(scene, tolerance=2.0)
    with pytest.raises(TypeError):
        liquefy.load_scene(LAB, {"shaking.frequency": [1, 2]})


def test_config_error_scene_without_shaking():
    # Thresholds need no shaking; sinking does (the same message as the CLI's).
    scene = {"medium": {"grain_density": 2650.0, "porosity": 0.4, "friction": 0.6},
             "intruder": {"shape": "sphere", "radius": 0.01, "density": 1500.0}}
    s = liquefy.load_scene(scene)
    assert "regime" not in liquefy.thresholds(s)
    with pytest.raises(liquefy.ConfigError):
        liquefy.sink(s)


def test_missing_scene_is_an_io_error_as_in_the_cli(tmp_path):
    missing = str(tmp_path / "nope.toml")
    lines, rc = cli_errors("thresholds", missing)
    assert rc == 4 and len(lines) == 1
    with pytest.raises(liquefy.IoError) as e:
        liquefy.load_scene(missing)
    assert str(e.value) == lines[0]


def test_io_error_carries_the_cli_message(tmp_path):
    blocker = tmp_path / "plain"  # a file where the directory would go: it cannot be made
    blocker.write_text("not a directory\n")
    out = str(blocker / "dir.csv")
    lines, rc = cli_errors("sink", LAB, "--out", out)
    assert rc == 4 and len(lines) == 1
    r = liquefy.sink(liquefy.load_scene(LAB))
    with pytest.raises(liquefy.IoError) as e:
        r.write_csv(out)
    assert str(e.value) == lines[0]
    assert isinstance(e.value, liquefy.Error)


def test_write_csv_is_the_cli_csv(tmp_path):
    cli("sink", LAB, "--out", str(tmp_path / "cli.csv"))
    liquefy.sink(liquefy.load_scene(LAB)).write_csv(tmp_path / "py.csv")
    assert (tmp_path / "py.csv").read_text() == (tmp_path / "cli.csv").read_text()


def test_numerical_error_carries_the_cli_message():
    args = ["--set", "solver.max_steps=2"]
    lines, rc = cli_errors("sink", LAB, *args, "--model", "inertial", "--integrator", "cvode-bdf")
    assert rc == 3 and len(lines) == 1
    scene = liquefy.load_scene(LAB, {"solver.max_steps": 2})
    with pytest.raises(liquefy.NumericalError) as e:
        liquefy.sink(scene, model="inertial", integrator="cvode-bdf")
    assert str(e.value) == lines[0]
    assert e.value.t_reached is None or math.isfinite(e.value.t_reached)


def test_threads_give_the_same_answer():
    # The GIL is released while the library computes: concurrent calls from threads are
    # independent and agree with a serial one.
    scene = liquefy.load_scene(LAB)
    want = liquefy.sink(scene).h_final
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        got = list(pool.map(lambda _: liquefy.sink(scene).h_final, range(8)))
    assert got == [want] * 8
