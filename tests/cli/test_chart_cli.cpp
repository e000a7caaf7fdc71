// The chart commands and the fixed-step failure path through the real binary.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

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
    const auto r = run_liquefy("chart " + kind + " models/lab_experiment.toml --repeats 1 --out '" + csv + "' --plot '" + png + "'");
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string text = slurp(csv);
    EXPECT_NE(text.find("integrator,"), std::string::npos);
    EXPECT_NE(text.find("max_error_m"), std::string::npos);
    for (const char* bad : {"nan", "NaN", "inf"}) EXPECT_EQ(text.find(bad), std::string::npos) << kind << " has " << bad;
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
  const auto r = run_liquefy("sink models/lab_experiment.toml --integrator euler --set solver.fixed_step=0.1 "
                             "--set solver.output_points=2");
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.err.find("stability limit 0.0624958 s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("step 0.1 s"), std::string::npos) << r.err;
  const auto ok = run_liquefy("sink models/lab_experiment.toml --integrator euler --set solver.fixed_step=0.001");
  EXPECT_EQ(ok.code, 0) << ok.err;
}
