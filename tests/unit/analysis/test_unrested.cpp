// analysis::unrested_problem: a run whose header says the intruder was not at rest when
// shaking began is refused naming the file and header line; a rested run and a run from
// before the key are not; a value other than true | false is a problem of its own.
#include <gtest/gtest.h>

#include <sstream>

#include "liquefy/analysis/run_analysis.hpp"
#include "liquefy/io/trajectory_reader.hpp"

namespace {

liquefy::analysis::Trajectory with_rest_line(const std::string& rest_line) {
  std::istringstream in("# liquefy 0.1.0 dem trajectory of the intruder\n# scene: models/paper_dem.toml\n" + rest_line +
                        "t_s,h_m,chi\n0,0.008,1\n0.1,0.009,0.9\n");
  return liquefy::io::parse_trajectory_csv(in, "runs/a.csv");
}

}  // namespace

TEST(Unrested, NotRestedIsAProblemNamingFileLineAndEnergies) {
  const auto t = with_rest_line(
      "# rest: rested = false, intruder_ke_J = 2.5e-07, intruder_threshold_J = 1.1e-14, grains_ke_J = 1e-09, "
      "grains_threshold_J = 3e-09, settle_time_s = 5, packing_rows_unrested = 0\n");
  const auto p = liquefy::analysis::unrested_problem(t);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->where, "runs/a.csv:3");
  EXPECT_EQ(p->key, "rest.rested");
  for (const char* part : {"= false", "intruder 2.5e-07 J, threshold 1.1e-14 J", "grains 1e-09 J, threshold 3e-09 J",
                           "after 5 s of settling", "--allow-unrested"})
    EXPECT_NE(p->message.find(part), std::string::npos) << part << " in " << p->message;
  EXPECT_NE(liquefy::analysis::unrested_problem(t, "--yes")->message.find("--yes"), std::string::npos);
}

TEST(Unrested, RestedOrOlderRunsAreNotProblems) {
  EXPECT_FALSE(liquefy::analysis::unrested_problem(with_rest_line("# rest: rested = true, intruder_ke_J = 1e-20\n")));
  EXPECT_FALSE(liquefy::analysis::unrested_problem(with_rest_line("")));
}

TEST(Unrested, AnotherValueIsAProblemOfTheReader) {
  // The header's one reader refuses it, at its line, so no consumer sees an unknown rest state.
  try {
    with_rest_line("# rest: rested = maybe, intruder_ke_J = 1\n");
    FAIL() << "no error";
  } catch (const liquefy::ConfigError& e) {
    ASSERT_EQ(e.problems().size(), 1u) << e.what();
    EXPECT_EQ(e.problems()[0].where, "runs/a.csv:3");
    EXPECT_EQ(e.problems()[0].key, "rest.rested");
    EXPECT_EQ(e.problems()[0].message, "= 'maybe' is not true | false");
  }
}
