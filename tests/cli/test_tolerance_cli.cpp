// `liquefy sink --tolerance --explain`: the report names the ladder's pick and its error
// bound, --explain lists every rung weighed, a tighter tolerance picks a dearer model, and
// a tolerance outside [1e-8, 1) - from the flag or the scene's [solver] table - is refused
// with the allowed range and exit code 2.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "json.hpp"
#include "run_binary.hpp"

namespace {

using liquefy::test::json_number;

using liquefy::test::has;
using liquefy::test::run_liquefy;
using liquefy::test::TempDir;

const std::string lab = "models/lab_experiment.toml";
const std::string footing = "models/footing_on_sand.toml";

std::string trace(const std::string& args, const liquefy::test::RunResult& r) {
  return "liquefy " + args + "\nexit " + std::to_string(r.code) + "\nstdout:\n" + r.out + "\nstderr:\n" + r.err;
}

// The value of "key": "..." in a JSON object (a string value), or "".
std::string json_string(const std::string& json, const std::string& key) {
  const std::string tag = "\"" + key + "\": \"";
  const auto p = json.find(tag);
  if (p == std::string::npos) return "";
  const auto q = json.find('"', p + tag.size());
  return json.substr(p + tag.size(), q - p - tag.size());
}

}  // namespace

TEST(CliTolerance, ReportNamesThePickAndItsBound) {
  const std::string args = "sink " + lab + " --tolerance 1e-2";
  const auto r = run_liquefy(args);
  SCOPED_TRACE(trace(args, r));
  ASSERT_EQ(r.code, 0);
  EXPECT_TRUE(has(r.out, "integrator cvode-bdf: inertial-ode: ")) << "the pick";
  EXPECT_TRUE(has(r.out, "accuracy     error bound ")) << "its bound";
  EXPECT_TRUE(has(r.out, " <= tolerance 0.01  (E = max_t |h - h_inertial| / |h0 - h_eq|"));
  EXPECT_FALSE(has(r.out, "ladder")) << "the full ladder only with --explain";
}

TEST(CliTolerance, ExplainListsEveryRungWeighedWithItsVerdict) {
  // The footing (box) at a loose tolerance: the inertial lag is small, so the exact
  // overdamped closed form wins, after threshold-only is rejected (H.L. sinks).
  const std::string args = "sink " + footing + " --tolerance 0.5 --explain";
  const auto r = run_liquefy(args);
  SCOPED_TRACE(trace(args, r));
  ASSERT_EQ(r.code, 0);
  EXPECT_TRUE(has(r.out, "ladder       tolerance 0.5"));
  EXPECT_TRUE(has(r.out, "  threshold-only    rejected"));
  EXPECT_TRUE(has(r.out, "  exact-overdamped  accepted  E <= "));
  EXPECT_TRUE(has(r.out, "inertial lag 2 (m/alpha)"));
  EXPECT_FALSE(has(r.out, "  inertial-ode")) << "rungs past the pick are not weighed";
  // The lab sphere at 1e-5: everything cheaper than the inertial ODE is rejected, each with
  // the bound that failed.
  const std::string tight = "sink " + lab + " --tolerance 1e-5 --explain";
  const auto t = run_liquefy(tight);
  SCOPED_TRACE(trace(tight, t));
  ASSERT_EQ(t.code, 0);
  EXPECT_TRUE(has(t.out, "  exact-overdamped  n/a"));
  EXPECT_TRUE(has(t.out, "  linear            rejected"));
  EXPECT_TRUE(has(t.out, "  overdamped-ode    rejected"));
  EXPECT_TRUE(has(t.out, "  inertial-ode      accepted"));
  EXPECT_TRUE(has(t.out, "integration at rtol = ")) << "the ODE tolerances the pick runs with";
}

TEST(CliTolerance, JsonCarriesTheToleranceBoundAndRung) {
  const std::string args = "sink " + footing + " --tolerance 0.5 --json --explain";
  const auto r = run_liquefy(args);
  SCOPED_TRACE(trace(args, r));
  ASSERT_EQ(r.code, 0);
  EXPECT_EQ(json_string(r.out, "rung"), "exact-overdamped");
  EXPECT_EQ(json_number(r.out, "tolerance"), 0.5);
  const double bound = json_number(r.out, "error_bound");
  EXPECT_GE(bound, 0.0);
  EXPECT_LE(bound, 0.5);
  EXPECT_TRUE(has(r.out, "\"ladder\": ["));
}

TEST(CliTolerance, TheSceneKeySetsItAndTheFlagOverridesIt) {
  const std::string via_set = "sink " + footing + " --set solver.tolerance=0.5 --json";
  const auto r = run_liquefy(via_set);
  SCOPED_TRACE(trace(via_set, r));
  ASSERT_EQ(r.code, 0);
  EXPECT_EQ(json_number(r.out, "tolerance"), 0.5);
  const std::string both = via_set + " --tolerance 1e-3";
  const auto b = run_liquefy(both);
  ASSERT_EQ(b.code, 0) << trace(both, b);
  EXPECT_EQ(json_number(b.out, "tolerance"), 1e-3);
}

TEST(CliTolerance, ABadToleranceIsRefusedWithItsRange) {
  for (const char* bad : {"0", "-1e-3", "nan", "1", "2", "1e-9"}) {
    const std::string args = "sink " + lab + " --tolerance " + bad;
    const auto r = run_liquefy(args);
    SCOPED_TRACE(trace(args, r));
    EXPECT_EQ(r.code, 2);
    EXPECT_TRUE(has(r.err, "--tolerance"));
    EXPECT_TRUE(has(r.err, "1e-08 <= tolerance < 1"));
    EXPECT_TRUE(r.out.empty()) << "nothing reported for a refused run";
  }
  // The scene key is checked by the same rule and names its file and line (the lab scene's
  // [solver] table is its last, so an appended key lands in it).
  TempDir dir("tolerance_cli");
  const std::string scene = dir / "bad.toml";
  std::ofstream(scene) << liquefy::test::slurp(LIQUEFY_SOURCE_DIR "/" + lab) << "tolerance = 0\n";
  const std::string args = "sink '" + scene + "'";
  const auto r = run_liquefy(args);
  SCOPED_TRACE(trace(args, r));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "bad.toml:"));
  EXPECT_TRUE(has(r.err, "solver.tolerance"));
  EXPECT_TRUE(has(r.err, "1e-08 <= tolerance < 1"));
  const std::string set = "sink " + lab + " --set solver.tolerance=1.5";
  const auto s = run_liquefy(set);
  SCOPED_TRACE(trace(set, s));
  EXPECT_EQ(s.code, 2);
  EXPECT_TRUE(has(s.err, "solver.tolerance"));
  EXPECT_TRUE(has(s.err, "1e-08 <= tolerance < 1"));
}
