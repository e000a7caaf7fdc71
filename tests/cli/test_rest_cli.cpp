// A run whose intruder never came to rest before shaking (issue 11, defect 3): `dem` and
// `sweep` stop with exit 3 and the energies reached, unless --allow-unrested; then the CSV
// header, the sweep index and `chart dem-cost` say so, and analyze, phase and fit refuse the
// run naming its file unless given the same flag.
//
// The cap is dem.settle_time = 5 ms. The intruder is released with its lowest point at the
// water level and falls freely at first (up to g t = 0.05 m/s after 5 ms): a kinetic energy of
// order m v^2 / 2 ~ 1e-8 J for its 0.09 g, against the threshold 1e-10 m g r = 1.1e-15 J
// (measured: 1.9e-8 J). No bed brings it to rest in 5 ms: a contact alone lasts
// pi sqrt(m/k) ~ 0.2 ms, and the intruder bounces and rolls over many of them.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "run_binary.hpp"

namespace {

namespace fs = std::filesystem;
using liquefy::test::has;
using liquefy::test::run_liquefy;
using liquefy::test::slurp;

struct Dir : liquefy::test::TempDir {
  explicit Dir(const std::string& name) : TempDir("rest_cli_" + name) {}
  // 120 grains in a 5 cm box (packs in about a second), a bed cache per test.
  [[nodiscard]] std::string small() const {
    return "models/paper_dem.toml --set dem.count=120 --set dem.box_width=0.05 --no-progress --bed-cache '" +
           (path / "cache").string() + "'";
  }
};

// The value of `key = ` in a header line of `csv`.
double header_number(const std::string& csv, const std::string& key) {
  const auto at = csv.find(key + " = ");
  return at == std::string::npos ? NAN : std::stod(csv.substr(at + key.size() + 3));
}

}  // namespace

TEST(RestCli, AnIntruderNotAtRestIsAnErrorWithTheEnergyReached) {
  Dir d("error");
  const auto r =
      run_liquefy("dem " + d.small() + " --set dem.settle_time=0.005 --duration 0.01 --out '" + d / "t.csv" + "'");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_TRUE(has(r.err, "numerical failure: dem: settle intruder")) << r.err;
  EXPECT_TRUE(has(r.err, "the intruder's kinetic energy")) << r.err;
  EXPECT_TRUE(has(r.err, "J >= threshold")) << r.err;
  EXPECT_TRUE(has(r.err, "dem.settle_time = 0.005 s")) << r.err;
  EXPECT_TRUE(has(r.err, "--allow-unrested")) << r.err;
  EXPECT_FALSE(fs::exists(d / "t.csv"));  // nothing that looks like a run

  // The sweep: the same error, not a run in the index.
  const auto s =
      run_liquefy("sweep " + d.small() +
                  " --set dem.settle_time=0.005 --gamma 0.1 --frequency 12 --duration 0.01 --out '" + d / "runs" + "'");
  EXPECT_EQ(s.code, 3) << s.err;
  EXPECT_TRUE(has(s.err, "J >= threshold")) << s.err;
  EXPECT_FALSE(fs::exists(d / "runs/sat_g0.1_f12.csv"));
}

TEST(RestCli, BadSettleTimeNamesTheKeyAndRange) {
  Dir d("bad");
  for (const char* v : {"0", "-1", "2000"}) {
    const auto r = run_liquefy("dem " + d.small() + " --set dem.settle_time=" + v + " --duration 0.01");
    EXPECT_EQ(r.code, 2) << v;
    EXPECT_TRUE(has(r.err, "dem.settle_time")) << r.err;
    EXPECT_TRUE(has(r.err, "0 < settle_time <= 1000")) << r.err;
  }
}

TEST(RestCli, AllowedUnrestedRunIsMarkedAndRefusedByTheAnalysis) {
  Dir d("allowed");
  fs::create_directories(d / "runs");
  auto r = run_liquefy("dem " + d.small() +
                       " --set dem.settle_time=0.005 --duration 0.02 --gamma 0.2 --allow-unrested --out '" +
                       d / "runs/u.csv" + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "\"rested\": false")) << r.out;
  EXPECT_TRUE(has(r.out, "did not come to rest before shaking")) << r.out;
  const std::string csv = slurp(d / "runs/u.csv");
  EXPECT_TRUE(has(csv, "\n# rest: rested = false, intruder_ke_J = ")) << csv;
  // What the header records is what stopped it: the intruder far above its threshold.
  EXPECT_GT(header_number(csv, "intruder_ke_J"), 1e3 * header_number(csv, "intruder_threshold_J")) << csv;
  EXPECT_NEAR(header_number(csv, "settle_time_s"), 0.005, 1.5e-3);  // checked every ms

  const std::string run = d / "runs/u.csv";
  for (const std::string cmd : {"analyze", "phase", "fit"}) {
    r = run_liquefy(cmd + " '" + d / "runs" + "'");
    EXPECT_EQ(r.code, 2) << cmd << ": " << r.err;
    EXPECT_TRUE(has(r.err, run + ":")) << cmd << ": " << r.err;  // the file (and its line)
    EXPECT_TRUE(has(r.err, "rest.rested = false: the intruder was not at rest when shaking began"))
        << cmd << ": " << r.err;
    EXPECT_TRUE(has(r.err, "--allow-unrested")) << cmd << ": " << r.err;
  }
  // Told otherwise, analyze and phase take it (fit then finds it is no H.L. run: 0.02 s).
  r = run_liquefy("analyze '" + d / "runs" + "' --allow-unrested");
  EXPECT_EQ(r.code, 0) << r.err;
  r = run_liquefy("phase '" + d / "runs" + "' --allow-unrested");
  EXPECT_EQ(r.code, 0) << r.err;
  r = run_liquefy("fit '" + d / "runs" + "' --allow-unrested");
  EXPECT_FALSE(has(r.err, "rest.rested")) << r.err;
}

TEST(RestCli, ARestedRunSaysSoBelowItsThreshold) {
  Dir d("rested");
  const auto r = run_liquefy("dem " + d.small() + " --duration 0.01 --out '" + d / "t.csv" + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "\"rested\": true")) << r.out;
  const std::string csv = slurp(d / "t.csv");
  EXPECT_TRUE(has(csv, "\n# rest: rested = true, ")) << csv;
  EXPECT_LT(header_number(csv, "intruder_ke_J"), header_number(csv, "intruder_threshold_J")) << csv;
  EXPECT_LT(header_number(csv, "grains_ke_J"), header_number(csv, "grains_threshold_J")) << csv;
  EXPECT_LT(header_number(csv, "settle_time_s"), 5.0) << csv;
  EXPECT_TRUE(has(csv, "packing_rows_unrested = ")) << csv;
  const auto a = run_liquefy("analyze '" + d / "t.csv" + "'");
  EXPECT_EQ(a.code, 0) << a.err;
}

TEST(RestCli, SweepWithTheFlagIndexesTheRunAsUnrested) {
  Dir d("sweep");
  const auto r = run_liquefy("sweep " + d.small() +
                             " --set dem.settle_time=0.005 --gamma 0.1 --frequency 12 --duration 0.01 "
                             "--allow-unrested --out '" +
                             d / "runs" + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "\"unrested\": 1")) << r.out;
  const std::string index = slurp(d / "runs/index.csv");
  EXPECT_TRUE(has(index, ",12,") && has(index, ",unrested,")) << index;
  EXPECT_TRUE(has(slurp(d / "runs/sat_g0.1_f12.csv"), "# rest: rested = false")) << index;
}

TEST(RestCli, DemCostListsAnUnrestedRunWithoutMeasuringIt) {
  Dir d("cost");
  const auto r = run_liquefy(
      "chart dem-cost models/paper_dem.toml --set dem.count=60 --set dem.box_width=0.05 "
      "--set dem.settle_time=0.005 --duration 0.01 --dt 1e-6 --grains 60 --width 0.05 --no-progress --runs '" +
      d / "runs" + "' --bed-cache '" + d / "beds" + "' --out '" + d / "cost.csv" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = slurp(d / "cost.csv");
  EXPECT_TRUE(has(csv, "dt,dt1e-06_n60_w0.05,1e-06,60,0.05,1,0,unrested,")) << csv;
  EXPECT_TRUE(has(csv, "not at rest when shaking began")) << csv;
  EXPECT_FALSE(has(csv, ",ok,")) << csv;  // never a measured run, nor a reference
  EXPECT_TRUE(has(r.out, "unrested: the intruder was not at rest")) << r.out;
}
