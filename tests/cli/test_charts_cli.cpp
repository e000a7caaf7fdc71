// The charts through the real binary, each from a small fixture (the bundled scenes, the
// committed reference runs, a bundled motion): the PNG decodes, has a sane size and is not
// blank, and its gnuplot script (written beside it under LIQUEFY_PLOT_SCRIPT=1) names every
// series of a panel once. `thresholds --plot` draws the regime map for every bundled scene,
// dry included, and its --json curves are physics::compute_thresholds at every point.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <string>

#include "chart_check.hpp"
#include "liquefy/io/calibration.hpp"
#include "liquefy/io/scene_reader.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/physics/thresholds.hpp"
#include "run_binary.hpp"

namespace {

namespace fs = std::filesystem;
using namespace liquefy;
using test::has;
using test::run_prefixed;
using test::slurp;

const std::string keep = "LIQUEFY_PLOT_SCRIPT=1";

std::vector<std::string> bundled_scenes() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(std::string(LIQUEFY_SOURCE_DIR) + "/models"))
    if (e.is_regular_file() && e.path().extension() == ".toml") out.push_back("models/" + e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// A chart a reader can look at: a sane canvas (gnuplot's panels at 300 .. 1200 px each), not
// blank (a white canvas has no ink; the frames, curves and bands of any of these charts cover
// well over 1 % of it, in more than a handful of colours), and a script that names each
// series of a panel once.
void expect_readable_chart(const std::string& png, int panels) {
  SCOPED_TRACE(png);
  ASSERT_TRUE(fs::exists(png));
  const auto st = test::png_stats(png);
  ASSERT_EQ(st.error, "");
  EXPECT_GE(st.width, 600u);
  EXPECT_LE(st.width, 4000u);
  EXPECT_GE(st.height, 300u);
  EXPECT_LE(st.height, 4000u);
  EXPECT_GT(st.ink, 0.01) << "blank";
  EXPECT_GT(st.colours, 8u) << "a chart in fewer colours than its palette";
  ASSERT_TRUE(fs::exists(png + ".gp"));
  const std::string script = slurp(png + ".gp");
  EXPECT_EQ(static_cast<int>(test::panel_titles(script).size()), panels);
  EXPECT_EQ(test::most_repeated_title(script), 1) << "a panel names a series twice";
}

// The numbers of a JSON array `"key": [a, b, null, ...]` (null as NaN).
std::vector<double> json_array(const std::string& json, const std::string& key) {
  std::vector<double> out;
  const auto at = json.find("\"" + key + "\": [");
  if (at == std::string::npos) return out;
  std::size_t i = at + key.size() + 5;
  while (i < json.size() && json[i] != ']') {
    if (json.compare(i, 4, "null") == 0)
      out.push_back(NAN), i += 4;
    else {
      std::size_t used = 0;
      out.push_back(std::stod(json.substr(i, 40), &used));
      i += used;
    }
    if (json[i] == ',') ++i;
  }
  return out;
}

}  // namespace

TEST(ChartsCli, ThresholdsPlotDrawsTheRegimeMapOfEveryBundledSceneDryIncluded) {
  test::TempDir d("charts_map");
  auto scenes = bundled_scenes();
  ASSERT_GE(scenes.size(), 4u);
  std::vector<std::pair<std::string, std::string>> runs;
  for (const auto& s : scenes) runs.push_back({s, ""});
  runs.push_back({"models/lab_experiment.toml", " --set medium.saturated=false"});  // the dry case
  runs.push_back({"models/paper_dem.toml", " --set medium.saturated=false"});
  int n = 0;
  for (const auto& [scene, extra] : runs) {
    SCOPED_TRACE(scene + extra);
    const std::string png = d / ("map" + std::to_string(n++) + ".png");
    const auto r = run_prefixed(keep, "thresholds " + scene + extra + " --plot '" + png + "'");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(has(r.out, "wrote         " + png)) << r.out;
    const auto loaded = io::load_scene(std::string(LIQUEFY_SOURCE_DIR) + "/" + scene);
    const bool dry = !extra.empty() || !loaded.scene.medium.saturated;
    const bool shaking = loaded.scene.shaking.has_value();
    expect_readable_chart(png, shaking ? 3 : 2);
    const std::string script = slurp(png + ".gp");
    EXPECT_TRUE(test::names_series(script, "rigid"));
    EXPECT_TRUE(test::names_series(script, "G.E.L."));
    // A dry bed has its single boundary, mu, and no H.L. band.
    EXPECT_EQ(test::names_series(script, "H.L."), !dry);
    EXPECT_EQ(test::names_series(script, "Gamma_GEL_im = mu (1 - V_im(h0) rho_w / (V rho_B))", true), !dry);
    EXPECT_EQ(test::names_series(script, "dry: Gamma_GEL = mu = ", true), dry);
    EXPECT_TRUE(test::names_series(script, "this scene", true));
  }
}

TEST(ChartsCli, ThresholdsJsonCurvesArePhysicsAtEveryPoint) {
  for (const auto& scene : bundled_scenes()) {
    SCOPED_TRACE(scene);
    const auto plain = test::run_liquefy("thresholds " + scene + " --json");
    ASSERT_EQ(plain.code, 0) << plain.err;
    EXPECT_FALSE(has(plain.out, "map_")) << "the curves only when asked (--map or --plot)";
    const auto r = test::run_liquefy("thresholds " + scene + " --json --map");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto s = io::load_scene(std::string(LIQUEFY_SOURCE_DIR) + "/" + scene).scene;
    const auto ratio = json_array(r.out, "map_rho_ratio"),
               by_ratio = json_array(r.out, "map_gamma_gel_immersed_by_rho_ratio");
    const auto frac = json_array(r.out, "map_immersed_fraction"),
               by_frac = json_array(r.out, "map_gamma_gel_immersed_by_fraction");
    ASSERT_GE(ratio.size(), 50u);
    ASSERT_EQ(ratio.size(), by_ratio.size());
    ASSERT_GE(frac.size(), 50u);
    ASSERT_EQ(frac.size(), by_frac.size());
    // Printed with 17 digits, so each point reads back as the double physics gives: a relative
    // 1e-14 allows only the last digit's rounding.
    for (std::size_t i = 0; i < ratio.size(); i += 7) {
      const auto t = physics::compute_thresholds(s.medium, s.intruder.shape, ratio[i] * s.medium.fluid_density,
                                                 s.intruder.initial_depth);
      EXPECT_NEAR(by_ratio[i], t.gamma_gel_immersed, 1e-14 * std::max(1.0, std::abs(t.gamma_gel_immersed)))
          << "rho ratio " << ratio[i];
    }
    const double V = physics::volume(s.intruder.shape);
    for (std::size_t i = 0; i < frac.size(); i += 7) {
      const double h0 = physics::depth_for_immersed_volume(s.intruder.shape, frac[i] * V);
      const auto t = physics::compute_thresholds(s.medium, s.intruder.shape, s.intruder.density, h0);
      EXPECT_NEAR(by_frac[i], t.gamma_gel_immersed, 1e-14 * std::max(1.0, std::abs(t.gamma_gel_immersed)))
          << "fraction " << frac[i];
    }
    // The curves pass through the scene itself: Gamma_GEL_im at the scene's ratio and fraction.
    const auto here =
        physics::compute_thresholds(s.medium, s.intruder.shape, s.intruder.density, s.intruder.initial_depth);
    const auto nearest = [](const std::vector<double>& xs, double x) {
      return static_cast<std::size_t>(
          std::min_element(xs.begin(), xs.end(),
                           [&](double a, double b) { return std::abs(a - x) < std::abs(b - x); }) -
          xs.begin());
    };
    const double scene_fraction = physics::immersed_volume(s.intruder.shape, s.intruder.initial_depth) / V;
    const std::size_t k = nearest(frac, scene_fraction);
    if (std::abs(frac[k] - scene_fraction) < 1e-9) {
      EXPECT_NEAR(by_frac[k], here.gamma_gel_immersed, 1e-9);
    }
  }
}

TEST(ChartsCli, ThresholdsPlotShadesTheCalibratedPgvRange) {
  test::TempDir d("charts_cal");
  const std::string cal = "fits/paper_dem/drag.toml";
  const auto c = io::read_calibration(std::string(LIQUEFY_SOURCE_DIR) + "/" + cal);
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& r : c.runs) lo = std::min(lo, r.pgv_m_s), hi = std::max(hi, r.pgv_m_s);
  const auto r =
      run_prefixed(keep, "thresholds models/paper_dem.toml --calibration " + cal + " --plot '" + d / "m.png" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  expect_readable_chart(d / "m.png", 3);
  EXPECT_TRUE(test::names_series(slurp(d / "m.png.gp"),
                                 "calibrated PGV range of C: " + fmt(lo, 3) + " .. " + fmt(hi, 3) + " m/s"));
}

TEST(ChartsCli, ThresholdsPlotRefusesBadOutputsAndWritesNothing) {
  test::TempDir d("charts_bad");
  // A directory that cannot be made: a plain file has its name (a missing one would be made).
  test::TempDir blocked("charts_blocked");
  const std::string blocker = blocked / "plain";
  { std::ofstream(blocker) << "not a directory\n"; }
  auto r = test::run_liquefy("thresholds models/lab_experiment.toml --plot '" + blocker + "/m.png'");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_TRUE(has(r.err, blocker + "/m.png")) << r.err;
  EXPECT_TRUE(has(r.err, "cannot be made")) << r.err;
  r = test::run_liquefy("thresholds models/lab_experiment.toml --plot '" + d.path.string() + "'");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_TRUE(has(r.err, "is a directory")) << r.err;
  r = test::run_liquefy("thresholds models/lab_experiment.toml --plot models/lab_experiment.toml");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "--plot")) << r.err;
  r = test::run_liquefy("thresholds models/lab_experiment.toml --calibration '" + d / "none.toml" + "' --plot '" +
                        d / "m.png" + "'");
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(has(r.err, d / "none.toml")) << r.err;
  // Without gnuplot: an error naming it, and no PNG (nor temporary) left.
  r = run_prefixed("PATH=/nonexistent", "thresholds models/lab_experiment.toml --plot '" + d / "m.png" + "'");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_TRUE(has(r.err, "gnuplot")) << r.err;
  EXPECT_TRUE(fs::is_empty(d.path)) << "nothing written on failure";
}

TEST(ChartsCli, SinkPlotPadsARigidTrajectoryOffTheFrame) {
  test::TempDir d("charts_sink");
  for (const std::string extra : {"", " --set shaking.amplitude=1e-5"}) {
    SCOPED_TRACE(extra);
    const std::string png = d / (extra.empty() ? "hl.png" : "rigid.png");
    const auto r = run_prefixed(keep, "sink models/lab_experiment.toml" + extra + " --plot '" + png + "'");
    ASSERT_EQ(r.code, 0) << r.err;
    expect_readable_chart(png, 2);
    // h(t) of the second panel lies inside its y range, not on the frame: at least 2 % of the
    // range from either edge (a rigid intruder's h is constant).
    const std::string script = slurp(png + ".gp");
    const std::regex range(R"(set yrange \[([^:]+):([^\]]+)\])");
    std::vector<std::pair<double, double>> ranges;
    for (auto it = std::sregex_iterator(script.begin(), script.end(), range); it != std::sregex_iterator(); ++it)
      ranges.push_back({std::stod((*it)[1]), std::stod((*it)[2])});
    ASSERT_EQ(ranges.size(), 2u);
    const auto at = script.find("$p1s0 << EOD\n");
    ASSERT_NE(at, std::string::npos);
    std::istringstream rows(script.substr(at + 13));
    double t = 0, h = 0, lo = INFINITY, hi = -INFINITY;
    for (std::string line; std::getline(rows, line) && line != "EOD";) {
      std::istringstream(line) >> t >> h;
      lo = std::min(lo, h), hi = std::max(hi, h);
    }
    const double span = ranges[1].second - ranges[1].first;
    EXPECT_GT((lo - ranges[1].first) / span, 0.02);
    EXPECT_GT((ranges[1].second - hi) / span, 0.02);
  }
}

TEST(ChartsCli, PhaseMasterCurveAndHalfLifeFromTheCommittedRuns) {
  test::TempDir d("charts_phase");
  // The ensemble's rigid, H.L. (Gamma 0.5), G.E.L. (Gamma 0.7) and dry points.
  auto r = run_prefixed(keep, "phase fits/paper_dem/rigid_gel fits/paper_dem/dry fits/paper_dem/gel_onset --plot '" +
                                  d / "phase.png" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  expect_readable_chart(d / "phase.png", 2);  // saturated and dry runs, side by side
  std::string script = slurp(d / "phase.png.gp");
  for (const char* s : {"measured rigid", "measured H.L.", "measured G.E.L."})
    EXPECT_TRUE(test::names_series(script, s)) << s;
  EXPECT_TRUE(has(script, "set object 1 rect")) << "regime bands";
  // Gamma_GEL and Gamma_GEL_im in colours of their own.
  const std::regex line(R"re(lc rgb '(#[0-9a-f]{6})' title "(Gamma_GEL[^ ]*) = )re");
  std::map<std::string, std::string> colour;
  for (auto it = std::sregex_iterator(script.begin(), script.end(), line); it != std::sregex_iterator(); ++it)
    colour[(*it)[2]] = (*it)[1];
  ASSERT_TRUE(colour.count("Gamma_GEL") && colour.count("Gamma_GEL_im"));
  EXPECT_NE(colour["Gamma_GEL"], colour["Gamma_GEL_im"]);

  r = run_prefixed(keep, "analyze fits/paper_dem/hl --h-inf-from-final --master-curve '" + d / "master.png" +
                             "' --half-life-chart '" + d / "half.png" + "' --calibration fits/paper_dem/drag.toml");
  ASSERT_EQ(r.code, 0) << r.err;
  expect_readable_chart(d / "master.png", 1);
  expect_readable_chart(d / "half.png", 1);
  // Every file written is named, as for --out and --master-curve (issue 13: the half-life chart was silent).
  EXPECT_TRUE(has(r.out, "wrote        " + d / "half.png")) << r.out;
  EXPECT_TRUE(has(r.out, "wrote        " + d / "master.png")) << r.out;
  script = slurp(d / "master.png.gp");
  // Ordered by PGV: one colour scale, every curve on it, no key of a dozen names.
  EXPECT_TRUE(has(script, "set palette defined"));
  EXPECT_TRUE(has(script, "set cblabel \"PGV (m/s)\""));
  EXPECT_TRUE(has(script, "unset key"));
  const auto titles = test::panel_titles(script);
  std::size_t on_scale = 0;
  for (std::size_t at = script.find("lc palette cb "); at != std::string::npos;
       at = script.find("lc palette cb ", at + 1))
    ++on_scale;
  EXPECT_EQ(on_scale, titles.at(0).size());
  EXPECT_GE(on_scale, 9u);
}

TEST(ChartsCli, MotionPlotDrawsItsThreePanels) {
  test::TempDir d("charts_motion");
  const auto r = run_prefixed(
      keep, "motion models/motions/decaying_pulse.AT2 --scene models/lab_experiment.toml --plot '" + d / "m.png" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  expect_readable_chart(d / "m.png", 3);
  EXPECT_TRUE(test::names_series(slurp(d / "m.png.gp"), "+Gamma_HL g = ", true));
}
