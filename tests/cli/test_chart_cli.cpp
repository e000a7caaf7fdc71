// The chart commands and the fixed-step failure path through the real binary.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>

#include "chart_check.hpp"
#include "run_binary.hpp"

using liquefy::test::run_liquefy;
using liquefy::test::slurp;

namespace {
std::string tmp(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("liquefy_chart_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}
}  // namespace

TEST(ChartCli, WorkPrecisionAndStiffnessWriteCsvAndPngWithoutNan) {
  for (const std::string kind : {"work-precision", "stiffness"}) {
    const std::string csv = tmp(kind + ".csv"), png = tmp(kind + ".png");
    const auto r = liquefy::test::run_prefixed(
        "LIQUEFY_PLOT_SCRIPT=1",
        "chart " + kind + " models/lab_experiment.toml --repeats 1 --out '" + csv + "' --plot '" + png + "'");
    ASSERT_EQ(r.code, 0) << r.err;
    // Every integrator is named, once, and no two of the nine share a colour and dash (9
    // series over gnuplot's 8 colours made cvode-bdf and rk4 one colour).
    const auto st = liquefy::test::png_stats(png);
    EXPECT_EQ(st.error, "");
    EXPECT_GT(st.ink, 0.01) << kind;
    const std::string script = slurp(png + ".gp");
    EXPECT_EQ(liquefy::test::most_repeated_title(script), 1) << kind;
    for (const char* method : {"cvode-bdf", "cvode-adams", "arkode-erk", "arkode-dirk", "gsl-rk8pd", "gsl-rkf45",
                               "gsl-msbdf", "euler", "rk4"})
      EXPECT_TRUE(liquefy::test::names_series(script, method, true)) << kind << ": " << method;
    std::set<std::string> looks;
    std::size_t drawn = 0;
    for (std::size_t at = script.find("with linespoints"); at != std::string::npos;
         at = script.find("with linespoints", at + 1), ++drawn) {
      const std::string item = script.substr(at, script.find(" title ", at) - at);
      looks.insert(item.substr(item.find(" dt ")));
    }
    EXPECT_EQ(looks.size(), drawn) << kind << ": two methods drawn alike";
    if (kind == "stiffness") {
      // The failures panel: one row per method, one marker per status.
      EXPECT_EQ(liquefy::test::panel_titles(script).size(), 2u);
      EXPECT_TRUE(liquefy::test::names_series(script, "unstable"));
      EXPECT_NE(script.find("set ytics (\"cvode-bdf\""), std::string::npos);
    }
    const std::string text = slurp(csv);
    EXPECT_NE(text.find("integrator,"), std::string::npos);
    EXPECT_NE(text.find("max_error_m"), std::string::npos);
    for (const char* bad : {"nan", "NaN", "inf"})
      EXPECT_EQ(text.find(bad), std::string::npos) << kind << " has " << bad;
    EXPECT_GT(std::filesystem::file_size(png), 1000u) << kind;
    if (kind == "stiffness") {
      EXPECT_NE(text.find(",unstable"), std::string::npos) << "explicit methods must fail on the stiff end";
    }
  }
}

TEST(ChartCli, UnknownChartIsAUsageError) {
  const auto r = run_liquefy("chart speed models/lab_experiment.toml");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("work-precision | stiffness"), std::string::npos) << r.err;
}

TEST(ChartCli, EulerPastItsStabilityLimitExitsThreeWithTheLimit) {
  // Two output points: the output interval does not cut the step, which is then 0.1 s,
  // above the lab sphere's 2 m / alpha = 0.0625 s.
  const auto r = run_liquefy(
      "sink models/lab_experiment.toml --integrator euler --set solver.fixed_step=0.1 "
      "--set solver.output_points=2");
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.err.find("stability limit 0.0624958 s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("step 0.1 s"), std::string::npos) << r.err;
  const auto ok = run_liquefy("sink models/lab_experiment.toml --integrator euler --set solver.fixed_step=0.001");
  EXPECT_EQ(ok.code, 0) << ok.err;
}

// dem-cost on a bed of a few dozen grains shaken for 0.05 s: a few seconds. A time step past
// the stability limit is listed as refused, not run; the series' most refined run is its
// reference; a second invocation reruns nothing; runs of another shaking are refused.
TEST(ChartCli, DemCostRunsResumesAndRefuses) {
  liquefy::test::TempDir dir("dem_cost");
  const std::string args =
      "chart dem-cost models/paper_dem.toml --set dem.count=60 --set dem.box_width=0.05 --duration 0.05 "
      "--dt 5e-7,1e-6,4e-6 --grains 30,60 --width 0.05 --no-progress --runs '" +
      dir / "runs" + "' --bed-cache '" + dir / "beds" + "' --out '" + dir / "cost.csv" + "' --plot '" +
      dir / "cost.png" + "'";
  auto r = liquefy::test::run_prefixed("LIQUEFY_PLOT_SCRIPT=1", args);
  ASSERT_EQ(r.code, 0) << r.err;
  {
    // No made-up error for the references (they were drawn at 1e-4): their costs are in a
    // panel of their own, each series' reference marked.
    const std::string script = slurp(dir / "cost.png.gp");
    EXPECT_EQ(script.find(" 0.0001\n"), std::string::npos) << script;
    EXPECT_TRUE(liquefy::test::names_series(script, "dt reference"));
    EXPECT_EQ(liquefy::test::panel_titles(script).size(), 2u);
    EXPECT_EQ(liquefy::test::most_repeated_title(script), 1);
    EXPECT_GT(liquefy::test::png_stats(dir / "cost.png").ink, 0.01);
  }
  const std::string csv = slurp(dir / "cost.csv");
  EXPECT_NE(csv.find("dt,dt4e-06_n60_w0.05,4e-06,60,0.05,1,0,refused"), std::string::npos) << csv;
  EXPECT_NE(csv.find("stability limit"), std::string::npos) << csv;
  // The dt series' reference is its finest step: zero error against itself.
  EXPECT_NE(csv.find("dt,dt5e-07_n60_w0.05,5e-07,60,0.05,1,1,ok"), std::string::npos) << csv;
  for (const char* bad : {"nan", "inf"}) EXPECT_EQ(csv.find(bad), std::string::npos) << csv;
  EXPECT_GT(std::filesystem::file_size(dir / "cost.png"), 1000u);
  EXPECT_NE(r.err.find("3 to run"), std::string::npos) << r.err;  // the scene's own run once, not per series

  r = run_liquefy(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("0 to run"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir / "cost.csv"), csv);

  r = run_liquefy(args + " --gamma 0.3");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("dem_cost.key"), std::string::npos) << r.err;

  r = run_liquefy("chart work-precision models/lab_experiment.toml --dt 1e-6");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--dt"), std::string::npos) << r.err;
}

namespace {
// A number from a run CSV's `# dem_cost:` header line (`key = value, ...`).
double dem_cost_field(const std::string& csv, const std::string& key) {
  const std::string text = slurp(csv);
  const auto line = text.find("# dem_cost: ");
  const auto at = text.find(key + " = ", line);
  if (line == std::string::npos || at == std::string::npos) return NAN;
  return std::stod(text.substr(at + key.size() + 3));
}
// Field `column` (0-based) of the CSV row that starts with `prefix`.
std::string csv_field(const std::string& csv, const std::string& prefix, std::size_t column) {
  const auto at = csv.find("\n" + prefix);
  if (at == std::string::npos) return "<no row " + prefix + ">";
  std::stringstream row(csv.substr(at + 1, csv.find('\n', at + 1) - at - 1));
  std::string cell;
  for (std::size_t k = 0; k <= column && std::getline(row, cell, ','); ++k) {
  }
  return cell;
}
}  // namespace

// --seeds 2 on the 60-grain bed: each point runs on two packed beds (seed 1 and 2 of the
// scene's), and the chart reports their mean and sample s.d., and the error of the means
// with its standard error, recomputed here from the runs' own headers.
TEST(ChartCli, DemCostOverSeedsReportsTheMeanAndTheErrorsStandardError) {
  liquefy::test::TempDir dir;
  const std::string args =
      "chart dem-cost models/paper_dem.toml --set dem.count=60 --set dem.box_width=0.05 --duration 0.05 "
      "--dt 5e-7,1e-6 --grains 60 --width 0.05 --jobs 2 --no-progress --runs '" +
      dir / "runs" + "' --bed-cache '" + dir / "beds" + "' --out '" + dir / "cost.csv" + "' --plot '" +
      dir / "cost.png" + "'";
  const auto r = liquefy::test::run_prefixed("LIQUEFY_PLOT_SCRIPT=1", args + " --seeds 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("4 points x 2 seed(s)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("4 to run"), std::string::npos) << r.err;  // the scene's own point once per seed
  const std::string runs = dir / "runs/";
  for (const char* seed : {"1", "2"}) {
    EXPECT_TRUE(
        liquefy::test::has(slurp(runs + "dt5e-07_n60_w0.05_s" + seed + ".csv"), "# seed: " + std::string(seed)));
  }
  // Two beds, two outcomes: the seeds are realizations, not copies.
  const double a = dem_cost_field(runs + "dt1e-06_n60_w0.05_s1.csv", "h_final_over_iso");
  const double b = dem_cost_field(runs + "dt1e-06_n60_w0.05_s2.csv", "h_final_over_iso");
  const double a0 = dem_cost_field(runs + "dt5e-07_n60_w0.05_s1.csv", "h_final_over_iso");
  const double b0 = dem_cost_field(runs + "dt5e-07_n60_w0.05_s2.csv", "h_final_over_iso");
  ASSERT_TRUE(std::isfinite(a) && std::isfinite(b) && std::isfinite(a0) && std::isfinite(b0));
  EXPECT_NE(a, b);

  const std::string csv = slurp(dir / "cost.csv");
  // Columns: 5 seeds, 6 seeds_ok, 7 status, 15 h_final_over_iso, 16 its sd, 20 the error, 21 its se.
  const std::string row = "dt,dt1e-06_n60_w0.05,";
  EXPECT_EQ(csv_field(csv, row, 5), "2") << csv;
  EXPECT_EQ(csv_field(csv, row, 6), "2") << csv;
  EXPECT_EQ(csv_field(csv, row, 7), "ok") << csv;
  const double mean = (a + b) / 2, sd = std::abs(a - b) / std::sqrt(2.0);
  const double mean0 = (a0 + b0) / 2, sd0 = std::abs(a0 - b0) / std::sqrt(2.0);
  // The headers carry 8 digits: the recomputed values agree to that.
  EXPECT_NEAR(std::stod(csv_field(csv, row, 15)), mean, 1e-7) << csv;
  EXPECT_NEAR(std::stod(csv_field(csv, row, 16)), sd, 1e-7) << csv;
  EXPECT_NEAR(std::stod(csv_field(csv, row, 20)), std::abs(mean - mean0), 1e-7) << csv;
  EXPECT_NEAR(std::stod(csv_field(csv, row, 21)), std::sqrt(sd * sd / 2 + sd0 * sd0 / 2), 1e-7) << csv;
  // The reference (the finest step) has no error of its own to give a standard error.
  EXPECT_EQ(csv_field(csv, "dt,dt5e-07_n60_w0.05,", 20), "0") << csv;
  EXPECT_EQ(csv_field(csv, "dt,dt5e-07_n60_w0.05,", 21), "") << csv;
  for (const char* bad : {"nan", "inf"}) EXPECT_EQ(csv.find(bad), std::string::npos) << csv;
  EXPECT_NE(r.out.find("2/2 seeds"), std::string::npos) << r.out;
  EXPECT_GT(liquefy::test::png_stats(dir / "cost.png").ink, 0.01);
  EXPECT_EQ(liquefy::test::most_repeated_title(slurp(dir / "cost.png.gp")), 1);

  for (const std::string bad : {" --seeds 0", " --seeds 65"}) {
    const auto e = run_liquefy(args + bad);
    EXPECT_EQ(e.code, 2) << bad;
    EXPECT_NE(e.err.find("--seeds"), std::string::npos) << e.err;
  }
  const auto e = run_liquefy("chart stiffness models/lab_experiment.toml --seeds 3");
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("--seeds"), std::string::npos) << e.err;
}
