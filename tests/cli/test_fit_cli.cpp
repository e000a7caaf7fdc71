// `liquefy fit` and `liquefy sink --calibration` end to end: synthetic DEM-style runs (the ODE's
// chi with fixed-seed noise, written with the DEM header keys) in a directory are fitted, only
// the H.L. ones; the calibration file gives the constant back; sink with it changes t_half as C
// does; bad inputs exit with code 2 naming the file and the key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <tuple>

#include "chart_check.hpp"
#include "json.hpp"
#include "liquefy/fit/drag_fit.hpp"
#include "liquefy/io/calibration.hpp"
#include "liquefy/io/run_header.hpp"
#include "liquefy/io/scene_reader.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "run_binary.hpp"

namespace {

using liquefy::test::has;
using liquefy::test::json_number;

namespace fs = std::filesystem;
using namespace liquefy;
using liquefy::test::run_liquefy;

const std::string lab_scene = "models/lab_experiment.toml";

using Dir = liquefy::test::TempDir;  // d.path, d.file(name)

// A DEM-style CSV of the lab sphere sinking under PGV `pgv` with drag constant `c` (inertial
// ODE, noise s.d. 0.003 on chi); `rigid`: chi stays at 1 (a run below Gamma_HL); `factor`:
// the run levels off at factor x h_iso.
// `duration` (s): the run's length, 0 for 6 half-lives.
void write_run(const std::string& path, double pgv, double c, std::uint64_t seed, bool rigid = false,
               double factor = 1.0, double duration = 0.0) {
  const auto base = io::load_scene(std::string(LIQUEFY_SOURCE_DIR) + "/" + lab_scene).scene;
  const double f = 2.0;
  const double h0 = base.intruder.initial_depth;
  analysis::Trajectory t;
  t.source = path;
  t.header.pgv = pgv, t.header.frequency = f, t.header.porosity = 0.355, t.header.h0 = h0;
  const double t_half = c / pgv;
  const double span = duration > 0.0 ? duration : 6.0 * t_half;
  for (int i = 0; i <= 150; ++i) t.t.push_back(span * i / 150.0);
  const auto run = fit::make_reference_run(base, t);
  fit::DragModel d;
  d.constant = c;
  d.final_depth_factor = factor;
  auto chi = fit::model_chi(run, d, sinking::Model::inertial);
  const auto& in = run.scene.intruder;
  const double rho_eff = physics::effective_density(run.scene.medium);
  const double v_inf = physics::isostatic_volume(in.shape, in.density, rho_eff);
  const double v0 = physics::immersed_volume(in.shape, h0);
  const double h_iso = *physics::isostatic_depth(in.shape, in.density, rho_eff);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.003);
  std::ofstream os(path);
  os.precision(12);
  os << "# liquefy test dem trajectory of the intruder\n# scene: " << lab_scene << "\n"
     << "# shaking: amplitude_m = " << pgv / (2 * pi * f) << ", frequency_Hz = " << f << ", duration_s = " << t.t.back()
     << ", gamma = " << pgv * 2 * pi * f / standard_gravity << ", pgv_m_s = " << pgv << "\n"
     << "# bed: count = 0, porosity = 0.355, water_level_m = 0, saturated = true\n"
     << "# intruder: radius_m = 0.02, density_kg_m3 = 1030, h0_m = " << h0 << ", h_iso_m = " << h_iso << "\n"
     << "# dt_s = 1e-06, output_interval_s = 0.01, accel_window_s = 0\n"
     << "t_s,x_m,y_m,h_m,chi,vx_m_s,vy_m_s,ax_m_s2,ay_m_s2,box_x_m\n";
  for (std::size_t i = 0; i < t.t.size(); ++i) {
    const double x = rigid ? 1.0 : chi[i] + noise(rng);
    const double h = physics::depth_for_immersed_volume(
        in.shape, std::clamp(v_inf - x * (v_inf - v0), 0.0, physics::volume(in.shape)));
    os << t.t[i] << ",0,0," << h << ',' << x << ",0,0,0,0,0\n";
  }
}

}  // namespace

TEST(FitCli, FitsTheHlRunsOfADirectoryAndWritesTheCalibrationAndChart) {
  Dir d;
  const fs::path runs = d.path / "runs";
  fs::create_directories(runs);
  write_run((runs / "a.csv").string(), 0.02, 0.027, 1);
  write_run((runs / "b.csv").string(), 0.04, 0.027, 2);
  write_run((runs / "c.csv").string(), 0.07, 0.027, 3);
  write_run((runs / "rigid.csv").string(), 0.01, 0.027, 4, true);
  { std::ofstream((runs / "index.csv").string()) << "not,a,run\n"; }  // skipped by name
  const auto r =
      liquefy::test::run_prefixed("LIQUEFY_PLOT_SCRIPT=1", "fit '" + runs.string() + "' --out '" + d.file("drag.toml") +
                                                               "' --plot '" + d.file("fit.png") + "'");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  {
    // Small multiples: a panel per fitted run, its data and its model, each named once.
    const std::string script = liquefy::test::slurp(d.file("fit.png") + ".gp");
    const auto panels = liquefy::test::panel_titles(script);
    ASSERT_EQ(panels.size(), 3u);
    for (const auto& p : panels) EXPECT_EQ(p.size(), 2u);
    EXPECT_EQ(liquefy::test::most_repeated_title(script), 1);
    const auto st = liquefy::test::png_stats(d.file("fit.png"));
    EXPECT_EQ(st.error, "");
    EXPECT_GT(st.ink, 0.01);
    fs::remove(d.file("fit.png") + ".gp");  // the script was asked for: not one of fit's own outputs
  }
  EXPECT_NE(r.out.find("skipped      " + (runs / "rigid.csv").string() + ": rigid"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("leave-one-out"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("models       model"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("<- best"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::file_size(d.file("fit.png")) > 1000);
  const auto cal = io::read_calibration(d.file("drag.toml"));
  // 3 runs x 151 points, noise 0.003: the s.e. of C is ~0.1 %, so 1 % never fails by chance.
  EXPECT_NEAR(cal.drag.constant, 0.027, 0.01 * 0.027);
  ASSERT_TRUE(cal.constant_se);
  EXPECT_LT(std::abs(cal.drag.constant - 0.027), 3.0 * *cal.constant_se);
  EXPECT_EQ(cal.status, "converged");
  EXPECT_EQ(cal.model, "inertial");
  ASSERT_EQ(cal.runs.size(), 3u);
  EXPECT_EQ(cal.runs[0].fnv1a64, io::fnv1a64_file((runs / "a.csv").string()));
  EXPECT_DOUBLE_EQ(cal.runs[1].pgv_m_s, 0.04);
  // Nothing but the outputs in the directory (no temporaries left).
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d.path)) ++entries;
  EXPECT_EQ(entries, 3);
}

TEST(FitCli, JsonCarriesTheFittedValuesAndTheModelComparison) {
  Dir d;
  write_run(d.file("a.csv"), 0.03, 0.02, 5);
  write_run(d.file("b.csv"), 0.06, 0.02, 6);
  const auto r = run_liquefy("fit '" + d.file("a.csv") + "' '" + d.file("b.csv") +
                             "' --model overdamped --no-leave-one-out --json");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* key :
       {"constant", "constant_se", "rms_misfit", "aic", "aic_inertial", "aic_overdamped", "aic_linear"})
    EXPECT_TRUE(std::isfinite(json_number(r.out, key))) << key << "\n" << r.out;
  EXPECT_NE(r.out.find("\"status\": \"converged\""), std::string::npos) << r.out;
  // The data are inertial: the inertial model wins on AIC.
  EXPECT_LT(json_number(r.out, "aic_inertial"), json_number(r.out, "aic_overdamped"));
  // The bad values the program must never print.
  EXPECT_EQ(r.out.find("nan"), std::string::npos);
  // The comparison's entry for the fit's own model and optimizer is the fit, not a refit, and
  // the table says so; fitted by NLopt instead, the fit is not that entry, which is fitted.
  const std::string files =
      "fit '" + d.file("a.csv") + "' '" + d.file("b.csv") + "' --model overdamped --no-leave-one-out";
  const std::regex reused(R"(\n  overdamped  lm .*\(the fit\))");
  const auto text = run_liquefy(files);
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_TRUE(std::regex_search(text.out, reused)) << text.out;
  const auto nlopt = run_liquefy(files + " --optimizer nlopt");
  ASSERT_EQ(nlopt.code, 0) << nlopt.err;
  EXPECT_FALSE(std::regex_search(nlopt.out, reused)) << nlopt.out;
  EXPECT_NE(nlopt.out.find("\n  overdamped  lm "), std::string::npos) << nlopt.out;
}

TEST(FitCli, SinkWithACalibrationUsesItsConstant) {
  Dir d;
  const auto base = run_liquefy("sink " + lab_scene + " --json");
  ASSERT_EQ(base.code, 0) << base.err;
  for (double c : {0.01, 0.04}) {
    io::Calibration cal;
    cal.drag.constant = c;
    io::write_calibration(d.file("drag.toml"), cal);
    const auto r = run_liquefy("sink " + lab_scene + " --calibration '" + d.file("drag.toml") + "' --json");
    ASSERT_EQ(r.code, 0) << r.err;
    // The lab scene's C is 0.02 m and t_half = C / PGV: t_half scales with the calibrated C.
    EXPECT_NEAR(json_number(r.out, "t_half") / json_number(base.out, "t_half"), c / 0.02, 1e-9) << r.out;
    EXPECT_NE(r.out.find("replaces the scene's [drag]"), std::string::npos) << r.out;
  }
  const auto text = run_liquefy("sink " + lab_scene + " --calibration '" + d.file("drag.toml") + "'");
  EXPECT_NE(text.out.find("note         drag from"), std::string::npos) << text.out;
}

TEST(FitCli, BadInputExitsWithCode2NamingFileAndKey) {
  Dir d;
  { std::ofstream(d.file("bad.toml")) << "[drag]\nconstant = -1\n"; }
  auto r = run_liquefy("sink " + lab_scene + " --calibration '" + d.file("bad.toml") + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(d.file("bad.toml") + ":2:12: drag.constant = -1 violates 1e-09 <= constant"), std::string::npos)
      << r.err;

  write_run(d.file("rigid.csv"), 0.01, 0.02, 1, true);
  r = run_liquefy("fit '" + d.file("rigid.csv") + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no H.L. run"), std::string::npos) << r.err;

  write_run(d.file("a.csv"), 0.03, 0.02, 1);
  r = run_liquefy("fit '" + d.file("a.csv") + "' --initial '" + d.file("bad.toml") + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("drag.constant"), std::string::npos) << r.err;

  r = run_liquefy("fit '" + d.file("a.csv") + "' --algorithm NOPE --constant-range 0.1 0.01 --model fast");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--algorithm = 'NOPE' is not an NLopt algorithm"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--constant-range = [0.1, 0.01] violates"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--model = 'fast'"), std::string::npos) << r.err;

  // Each range's problem names the flag that set it: bounds by --X-range, a start by --X.
  r = run_liquefy("fit '" + d.file("a.csv") + "' --exponent-range -1 5 --factor 7");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--exponent-range = [-1, 5] violates 0.001 <= lower < upper <= 5"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--factor = 7 violates 0.5 <= initial <= 1.5"), std::string::npos) << r.err;

  r = run_liquefy("fit '" + d.file("a.csv") + "' --out '" + d.file("a.csv") + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("is a run file"), std::string::npos) << r.err;
}

TEST(FitCli, NonConvergenceIsAStatusInTheCalibration) {
  Dir d;
  write_run(d.file("a.csv"), 0.03, 0.027, 1);
  const auto r =
      run_liquefy("fit '" + d.file("a.csv") + "' --max-evaluations 3 --no-compare --no-leave-one-out --out '" +
                  d.file("drag.toml") + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("did not converge"), std::string::npos) << r.out;
  EXPECT_EQ(io::read_calibration(d.file("drag.toml")).status, "max_evaluations");
}

// `--depth-factor-per-run`: runs levelling off at 0.7 and 0.9 x h_iso give C back and each its
// factor, in the report, the JSON and the calibration; with --fit-depth-factor it is exit 2.
TEST(FitCli, DepthFactorPerRunFitsEachRunsPlateau) {
  Dir d;
  write_run(d.file("a.csv"), 0.03, 0.027, 1, false, 0.7);
  write_run(d.file("b.csv"), 0.06, 0.027, 2, false, 0.9);
  const std::string runs = "'" + d.file("a.csv") + "' '" + d.file("b.csv") + "'";
  auto r =
      run_liquefy("fit " + runs + " --depth-factor-per-run --no-compare --json --out '" + d.file("drag.toml") + "'");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("\"depth_factor_per_run\": true"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"run_final_depth_factor\": ["), std::string::npos) << r.out;
  EXPECT_NEAR(json_number(r.out, "constant"), 0.027, 0.01 * 0.027) << r.out;
  EXPECT_EQ(r.out.find("nan"), std::string::npos);
  const auto cal = io::read_calibration(d.file("drag.toml"));
  ASSERT_EQ(cal.runs.size(), 2u);
  ASSERT_TRUE(cal.runs[0].final_depth_factor && cal.runs[1].final_depth_factor);
  EXPECT_NEAR(*cal.runs[0].final_depth_factor, 0.7, 0.01 * 0.7);
  EXPECT_NEAR(*cal.runs[1].final_depth_factor, 0.9, 0.01 * 0.9);
  EXPECT_TRUE(cal.runs[0].final_depth_factor_se);
  EXPECT_DOUBLE_EQ(cal.final_depth_factor, 0.5 * (*cal.runs[0].final_depth_factor + *cal.runs[1].final_depth_factor));

  r = run_liquefy("fit " + runs + " --depth-factor-per-run --no-compare --no-leave-one-out");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("h_inf/h_iso"), std::string::npos) << r.out;

  r = run_liquefy("fit " + runs + " --depth-factor-per-run --fit-depth-factor");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--depth-factor-per-run = true violates"), std::string::npos) << r.err;
}

TEST(FitCli, RunsOfAnotherSceneAreRefusedNamingTheFile) {
  // One calibration is for one intruder and grains: a run whose header names another scene
  // is refused (exit 2, that file and the key), unless --scene says which to use.
  Dir d;
  write_run(d.file("a.csv"), 0.03, 0.02, 7);
  write_run(d.file("b.csv"), 0.06, 0.02, 8);
  {
    std::string text;
    {
      std::ifstream in(d.file("b.csv"));
      text.assign(std::istreambuf_iterator<char>(in), {});
    }
    const auto at = text.find("# scene: " + lab_scene);
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 9 + lab_scene.size(), "# scene: models/paper_dem.toml");
    std::ofstream(d.file("b.csv")) << text;
  }
  const auto r = run_liquefy("fit '" + d.file("a.csv") + "' '" + d.file("b.csv") + "' --no-leave-one-out --no-compare");
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find(d.file("b.csv")), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("scene"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("differs"), std::string::npos) << r.err;
  const auto forced = run_liquefy("fit '" + d.file("a.csv") + "' '" + d.file("b.csv") + "' --scene " + lab_scene +
                                  " --no-leave-one-out --no-compare");
  EXPECT_EQ(forced.code, 0) << forced.err;
}

namespace {

// The run's file with an effective-scene block (the lab scene's TOML) in its header and its
// `# scene:` pointing at a file that does not exist where the fit runs.
void add_effective_scene(const std::string& path) {
  std::ifstream scene_in(std::string(LIQUEFY_SOURCE_DIR) + "/" + lab_scene);
  const std::string toml{std::istreambuf_iterator<char>(scene_in), {}};
  const auto block = io::make_effective_scene(toml);
  std::ifstream in(path);
  std::string text{std::istreambuf_iterator<char>(in), {}};
  in.close();
  std::string lines;
  int n = 0;
  std::istringstream toml_lines(block.toml);
  for (std::string l; std::getline(toml_lines, l); ++n) lines += l.empty() ? "# |\n" : "# | " + l + "\n";
  char hash[24];
  std::snprintf(hash, sizeof hash, "0x%016llx", static_cast<unsigned long long>(block.fnv1a64));
  const auto at = text.find("t_s,");
  text.insert(at,
              "# effective_scene: fnv1a64 = " + std::string(hash) + ", lines = " + std::to_string(n) + "\n" + lines);
  text.replace(text.find("# scene: " + lab_scene), 9 + lab_scene.size(), "# scene: models/moved_away.toml");
  std::ofstream(path) << text;
}

}  // namespace

TEST(FitCli, RunsCarryingTheirSceneFitFromAnyDirectoryAndAnEditedSceneIsRefused) {
  // Issue 13 "Provenance": the runs' own effective scene, not the file their header names
  // (here absent), gives the fit its intruder and grains, from a directory of its own.
  Dir d;
  const fs::path runs = d.path / "b" / "runs";
  fs::create_directories(runs);
  write_run((runs / "a.csv").string(), 0.03, 0.027, 11);
  write_run((runs / "b.csv").string(), 0.06, 0.027, 12);
  add_effective_scene((runs / "a.csv").string());
  add_effective_scene((runs / "b.csv").string());
  const fs::path elsewhere = d.path / "elsewhere";
  fs::create_directories(elsewhere);
  const auto r = run_liquefy("fit ../b/runs --no-leave-one-out --no-compare", elsewhere.string());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("(the runs' effective scene)"), std::string::npos) << r.out;
  // Same C as with the scene file itself: the block is that scene.
  const auto c = json_number(
      run_liquefy("fit ../b/runs --no-leave-one-out --no-compare --json", elsewhere.string()).out, "constant");
  const auto with_file = json_number(
      run_liquefy("fit '" + runs.string() + "' --scene " + lab_scene + " --no-leave-one-out --no-compare --json").out,
      "constant");
  EXPECT_EQ(c, with_file);
  EXPECT_NEAR(c, 0.027, 0.02 * 0.027);
  // An edited block (the intruder made denser) no longer matches its hash: refused at its line.
  {
    std::ifstream in((runs / "b.csv").string());
    std::string text{std::istreambuf_iterator<char>(in), {}};
    in.close();
    const auto at = text.find("# | density = 1030.0");
    ASSERT_NE(at, std::string::npos) << text.substr(0, 2000);
    text.replace(at, 20, "# | density = 1040.0");
    std::ofstream((runs / "b.csv").string()) << text;
  }
  const auto edited = run_liquefy("fit ../b/runs --no-leave-one-out --no-compare", elsewhere.string());
  EXPECT_EQ(edited.code, 2) << edited.out << edited.err;
  EXPECT_NE(edited.err.find("runs/b.csv:"), std::string::npos) << edited.err;
  EXPECT_NE(edited.err.find("effective_scene.fnv1a64"), std::string::npos) << edited.err;
  EXPECT_NE(edited.err.find("edited after the run"), std::string::npos) << edited.err;
}

// Thin data (issue 13 item 7): two runs a small fraction of a half-life long (chi drops a few
// per cent) make a weak fit, said in the report, the JSON and the calibration file, and
// repeated by `sink --calibration`.
TEST(FitCli, AWeakFitSaysSoInEveryOutputAndSinkRepeatsIt) {
  Dir d;
  // 0.5 s of a law whose t_half is 50 s and 33 s at these PGVs (chi drops a few per cent), and
  // runs of the same law 6 half-lives long.
  for (auto [name, pgv, seed] : {std::tuple{"a.csv", 0.02, 1}, std::tuple{"b.csv", 0.03, 2}}) {
    write_run(d.file(name), pgv, 1.0, seed, false, 1.0, 0.5);
    write_run(d.file(std::string("long_") + name), pgv, 1.0, seed);
  }
  const std::string runs = "'" + d.file("a.csv") + "' '" + d.file("b.csv") + "'";
  auto r = run_liquefy("fit " + runs + " --model overdamped --no-compare --out '" + d.file("drag.toml") + "'");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("quality      weak"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("weak: runs too short"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("weak: chi drop small"), std::string::npos) << r.out;
  const auto cal = io::read_calibration(d.file("drag.toml"));
  EXPECT_EQ(cal.quality, "weak");
  ASSERT_GE(cal.weak_reasons.size(), 2u);
  EXPECT_EQ(cal.weak_reasons[0].rfind("runs too short", 0), 0u) << cal.weak_reasons[0];

  r = run_liquefy("fit " + runs + " --model overdamped --no-compare --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"quality\": \"weak\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"weak_reasons\": [\"runs too short"), std::string::npos) << r.out;

  const auto sink = run_liquefy("sink " + lab_scene + " --calibration '" + d.file("drag.toml") + "'");
  ASSERT_EQ(sink.code, 0) << sink.err;
  EXPECT_NE(sink.out.find("a WEAK fit"), std::string::npos) << sink.out;
  EXPECT_NE(sink.out.find("is a weak fit, its C not to be trusted as a calibration: runs too short"), std::string::npos)
      << sink.out;
  const auto json = run_liquefy("sink " + lab_scene + " --calibration '" + d.file("drag.toml") + "' --json");
  EXPECT_NE(json.out.find("is a weak fit"), std::string::npos) << json.out;

  // Long runs of the same law are sound, and so is their calibration.
  r = run_liquefy("fit '" + d.file("long_a.csv") + "' '" + d.file("long_b.csv") +
                  "' --model overdamped --no-compare --out '" + d.file("sound.toml") + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("quality      sound"), std::string::npos) << r.out;
  EXPECT_EQ(io::read_calibration(d.file("sound.toml")).quality, "sound");
  EXPECT_EQ(run_liquefy("sink " + lab_scene + " --calibration '" + d.file("sound.toml") + "'").out.find("weak"),
            std::string::npos);
}

TEST(FitCli, OptimizerFlagChoosesTheBackendAndABadOneIsExit2) {
  Dir d;
  write_run(d.file("a.csv"), 0.03, 0.027, 1);
  write_run(d.file("b.csv"), 0.05, 0.027, 2);
  const std::string runs = "'" + d.file("a.csv") + "' '" + d.file("b.csv") + "'";
  const auto lm = run_liquefy("fit " + runs + " --no-leave-one-out --json");
  const auto nl = run_liquefy("fit " + runs + " --optimizer nlopt --no-leave-one-out --no-compare --json");
  ASSERT_EQ(lm.code, 0) << lm.err;
  ASSERT_EQ(nl.code, 0) << nl.err;
  EXPECT_NE(lm.out.find("\"optimizer\": \"lm\""), std::string::npos) << lm.out;
  EXPECT_NE(lm.out.find("\"algorithm\": \"GSL_LM\""), std::string::npos) << lm.out;
  EXPECT_NE(nl.out.find("\"algorithm\": \"LN_BOBYQA\""), std::string::npos) << nl.out;
  // The same minimum: C to well within its standard error (~0.1 % here).
  EXPECT_NEAR(json_number(lm.out, "constant"), json_number(nl.out, "constant"),
              0.1 * json_number(lm.out, "constant_se"));
  // The comparison carries both optimizers.
  EXPECT_TRUE(std::isfinite(json_number(lm.out, "aic_inertial_nlopt"))) << lm.out;
  const auto bad = run_liquefy("fit " + runs + " --optimizer fast");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--optimizer = 'fast' is not an optimizer: one of lm | nlopt"), std::string::npos) << bad.err;
}

// fit's cross-check median(t_half x PGV) is analyze's, over the same runs and with the same
// half-life centring: about each run's final depth with a factor per run (analyze
// --h-inf-from-final), about isostasy without (the README once quoted one beside the other's C).
TEST(FitCli, CrossCheckMedianIsAnalyzesOverTheSameRunsAndCentring) {
  for (const bool per_run : {true, false}) {
    const auto f =
        run_liquefy(std::string("fit fits/paper_dem/hl --model overdamped --no-compare --no-leave-one-out --json") +
                    (per_run ? " --depth-factor-per-run --factor-range 0.3 1.5" : ""));
    ASSERT_EQ(f.code, 0) << f.err;
    const auto a =
        run_liquefy(std::string("analyze fits/paper_dem/hl --json") + (per_run ? " --h-inf-from-final" : ""));
    ASSERT_EQ(a.code, 0) << a.err;
    EXPECT_EQ(json_number(f.out, "thalf_pgv_count"), json_number(a.out, "t_half_pgv_count")) << per_run;
    EXPECT_NEAR(json_number(f.out, "median_thalf_pgv"), json_number(a.out, "t_half_pgv_median_m"), 1e-12) << per_run;
    EXPECT_GE(json_number(f.out, "thalf_pgv_count"), 3) << per_run;
  }
}

// --bootstrap is refused before any fit when out of range, and on single realizations (one
// seed of each of two grid points) with the way to make seeds.
TEST(FitCli, BootstrapNeedsSeedsAndARangeOfResamples) {
  const std::string single = "fits/paper_dem/hl/sat_g0.1_f12_s1.csv fits/paper_dem/hl/sat_g0.1_f7_s1.csv";
  auto r = run_liquefy("fit " + single + " --model overdamped --bootstrap 5");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "--bootstrap = 5 violates 20 <= resamples <= 100000")) << r.err;
  r = run_liquefy("fit " + single + " --model overdamped --no-compare --no-leave-one-out --bootstrap 20");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "--bootstrap needs a grid point with two seeds or more")) << r.err;
  EXPECT_TRUE(has(r.err, "sweep --seeds N")) << r.err;
}

// fit --bootstrap --out writes C's interval over seeds into the calibration, and sink
// --calibration spans its settlement interval over it (not C -+ 2 s.e., some 50 s.e. narrower
// on these runs), saying so. The committed kt_f6 record runs: two grid points of 3 seeds.
TEST(FitCli, TheBootstrapIntervalReachesTheCalibrationAndSink) {
  Dir d("fit_boot_cal");
  const std::string runs =
      "fits/paper_dem_records/runs/sat_kt_f6_8s_pga0.1_s1.csv "
      "fits/paper_dem_records/runs/sat_kt_f6_8s_pga0.1_s2.csv "
      "fits/paper_dem_records/runs/sat_kt_f6_8s_pga0.1_s3.csv "
      "fits/paper_dem_records/runs/sat_kt_f6_8s_pga0.2_s1.csv "
      "fits/paper_dem_records/runs/sat_kt_f6_8s_pga0.2_s2.csv "
      "fits/paper_dem_records/runs/sat_kt_f6_8s_pga0.2_s3.csv";
  auto r = run_liquefy("fit " + runs +
                       " --model overdamped --depth-factor-per-run --no-compare --no-leave-one-out --bootstrap 20 "
                       "--no-progress --json --out '" +
                       d / "drag.toml" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const double lo = json_number(r.out, "constant_bootstrap_lo"), hi = json_number(r.out, "constant_bootstrap_hi");
  const double c = json_number(r.out, "constant"), se = json_number(r.out, "constant_se");
  ASSERT_LT(lo, hi);
  EXPECT_GT(hi - lo, 8.0 * se) << "the seeds' scatter is wider than the s.e.'s interval";
  const std::string toml = liquefy::test::slurp(d / "drag.toml");
  EXPECT_TRUE(has(toml, "constant_lo = ")) << toml;
  EXPECT_TRUE(has(toml, "constant_interval_resamples = 20")) << toml;
  r = run_liquefy("sink models/paper_dem.toml --calibration '" + d / "drag.toml" + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(json_number(r.out, "drag_constant"), c, 1e-12 * c);
  EXPECT_NEAR(json_number(r.out, "drag_constant_lo"), lo, 1e-12 * lo);
  EXPECT_NEAR(json_number(r.out, "drag_constant_hi"), hi, 1e-12 * hi);
  r = run_liquefy("sink models/paper_dem.toml --calibration '" + d / "drag.toml" + "'");
  EXPECT_TRUE(has(r.out, "C's 95 % interval over seeds)")) << r.out;
}

// The researcher's quick start (README) fits the ensemble reference: the fit alone reproduces
// the committed fits/paper_dem/drag.toml (made by products.sh), C and n within 0.1 of
// their standard errors (the optimizer stops within the flat valley of C, n and 27 factors;
// measured: equal to all printed digits), on the same runs byte for byte.
TEST(FitCli, TheQuickStartReproducesTheCommittedEnsembleCalibration) {
  Dir d;
  const auto r = run_liquefy(
      "fit fits/paper_dem/hl --model overdamped --depth-factor-per-run --factor-range 0.3 1.5 "
      "--fit-exponent --no-compare --no-leave-one-out --no-progress --out '" +
      d.file("drag.toml") + "'");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const auto now = io::read_calibration(d.file("drag.toml"));
  const auto committed = io::read_calibration(std::string(LIQUEFY_SOURCE_DIR) + "/fits/paper_dem/drag.toml");
  ASSERT_TRUE(committed.constant_se && committed.pgv_exponent_se && committed.constant_interval);
  EXPECT_LT(std::abs(now.drag.constant - committed.drag.constant), 0.1 * *committed.constant_se);
  EXPECT_LT(std::abs(now.drag.pgv_exponent - committed.drag.pgv_exponent), 0.1 * *committed.pgv_exponent_se);
  ASSERT_EQ(now.runs.size(), 27u);
  ASSERT_EQ(now.runs.size(), committed.runs.size());
  // The standard errors too, to 1e-6 of the committed ones: a change to how they are computed
  // (Fit.StandardErrorsWithAFactorPerRunEqualTheDenseSandwich checks the computation itself)
  // or to the optimum moves them by more.
  ASSERT_TRUE(now.constant_se && now.pgv_exponent_se);
  EXPECT_NEAR(*now.constant_se, *committed.constant_se, 1e-6 * *committed.constant_se);
  EXPECT_NEAR(*now.pgv_exponent_se, *committed.pgv_exponent_se, 1e-6 * *committed.pgv_exponent_se);
  for (std::size_t i = 0; i < now.runs.size(); ++i) {
    EXPECT_EQ(now.runs[i].fnv1a64, committed.runs[i].fnv1a64);
    ASSERT_TRUE(now.runs[i].final_depth_factor_se && committed.runs[i].final_depth_factor_se);
    EXPECT_NEAR(*now.runs[i].final_depth_factor_se, *committed.runs[i].final_depth_factor_se,
                1e-6 * *committed.runs[i].final_depth_factor_se)
        << now.runs[i].file;
  }
  // The committed one carries C's interval over seeds, and C lies in it.
  EXPECT_LT(committed.constant_interval->first, committed.drag.constant);
  EXPECT_GT(committed.constant_interval->second, committed.drag.constant);
}
