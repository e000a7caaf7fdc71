// The sweep's plan: grid specs, run names, shards and the sweep key.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "liquefy/core/error.hpp"
#include "liquefy/io/sweep.hpp"

namespace {

using liquefy::ConfigError;
using namespace liquefy::io;

TEST(SweepGrid, LogRangeHasItsEndsExactlyAndEqualRatios) {
  const auto v = parse_grid("--gamma", "0.005:0.8:log12", 0, 20);
  ASSERT_EQ(v.size(), 12u);
  EXPECT_EQ(v.front(), 0.005);
  EXPECT_EQ(v.back(), 0.8);
  const double ratio = std::pow(0.8 / 0.005, 1.0 / 11.0);
  for (std::size_t i = 1; i < v.size(); ++i) EXPECT_NEAR(v[i] / v[i - 1], ratio, 1e-12);
}

TEST(SweepGrid, LinearRangeAndListsSortedWithoutDuplicates) {
  EXPECT_EQ(parse_grid("--frequency", "1:4:lin4", 0, 100), (std::vector<double>{1, 2, 3, 4}));
  EXPECT_EQ(parse_grid("--frequency", "18,7,12,7", 0, 100), (std::vector<double>{7, 12, 18}));
  EXPECT_EQ(parse_grid("--frequency", "12", 0, 100), (std::vector<double>{12}));
}

TEST(SweepGrid, BadSpecsNameTheFlagAndTheRule) {
  for (const char* spec : {"", "a,b", "1:2", "1:2:log0", "1:2:cubic3", "0:1:log3", "1:2:lin2.5", "1,,2", "nan"}) {
    try {
      parse_grid("--gamma", spec, 0, 20);
      ADD_FAILURE() << "accepted '" << spec << "'";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.problems().at(0).key, "--gamma") << spec;
    }
  }
  EXPECT_THROW(parse_grid("--gamma", "0.1,30", 0, 20), ConfigError);  // out of range
}

TEST(SweepPlan, NamesAreUniqueAndTheGammaIsTheAmplitudesOwn) {
  const auto plan = plan_sweep({0.05, 0.1, 0.2}, true, {7, 12}, {true, false}, 5.0);
  ASSERT_EQ(plan.size(), 12u);
  std::set<std::string> names;
  for (const auto& p : plan) {
    names.insert(p.name);
    const double w = 2 * M_PI * p.shake.frequency;
    EXPECT_NEAR(p.shake.amplitude * w * w / 9.81, p.gamma, 1e-12 * p.gamma);
    EXPECT_EQ(p.shake.duration, 5.0);
  }
  EXPECT_EQ(names.size(), plan.size());
  EXPECT_EQ(plan.front().name, "sat_g0.05_f7");
  EXPECT_EQ(plan.back().name, "dry_g0.2_f12");
  const auto by_a = plan_sweep({0.0005}, false, {12}, {true}, 1.0);
  EXPECT_EQ(by_a.at(0).name, "sat_a0.0005_f12");
  EXPECT_NEAR(by_a.at(0).gamma, 0.0005 * std::pow(2 * M_PI * 12, 2) / 9.81, 1e-12);
}

TEST(SweepPlan, ShardsPartitionThePlan) {
  const auto plan = plan_sweep({0.05, 0.1, 0.2, 0.3, 0.4}, true, {7, 12, 18}, {true}, 5.0);
  std::multiset<std::string> seen;
  for (int i = 1; i <= 4; ++i)
    for (const auto& p : select_shard(plan, parse_shard(std::to_string(i) + "/4"))) seen.insert(p.name);
  ASSERT_EQ(seen.size(), plan.size());
  for (const auto& p : plan) EXPECT_EQ(seen.count(p.name), 1u) << p.name;
  for (const char* bad : {"0/4", "5/4", "1/0", "1", "a/b", "1/2/3", "1.5/4"})
    EXPECT_THROW(parse_shard(bad), ConfigError) << bad;
}

TEST(SweepPlan, SeedsRepeatEachPointAndShardsSplitThePairs) {
  const auto plan = with_seeds(plan_sweep({0.05, 0.1, 0.2}, true, {7, 12}, {true}, 5.0), 4, 3);
  ASSERT_EQ(plan.size(), 18u);
  EXPECT_EQ(plan.front().name, "sat_g0.05_f7_s4");
  EXPECT_EQ(*plan.front().seed, 4u);
  EXPECT_EQ(plan.at(2).name, "sat_g0.05_f7_s6");  // a point's seeds next to each other
  EXPECT_EQ(plan.at(3).name, "sat_g0.1_f7_s4");
  std::multiset<std::string> seen;
  for (int i = 1; i <= 4; ++i)
    for (const auto& p : select_shard(plan, parse_shard(std::to_string(i) + "/4"))) seen.insert(p.name);
  ASSERT_EQ(seen.size(), plan.size());
  for (const auto& p : plan) EXPECT_EQ(seen.count(p.name), 1u) << p.name;
  EXPECT_FALSE(plan_sweep({0.1}, true, {7}, {true}, 1.0).at(0).seed.has_value());
}

TEST(SweepPlan, SeedsAreAWholeNumberFromOneToAThousand) {
  EXPECT_EQ(parse_seeds("1"), 1);
  EXPECT_EQ(parse_seeds("1000"), 1000);
  for (const char* bad : {"0", "1001", "-3", "2.5", "", "x", "5x"}) {
    try {
      parse_seeds(bad);
      ADD_FAILURE() << bad << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.problems().at(0).key, "--seeds") << bad;
      EXPECT_NE(e.problems().at(0).message.find("[1, 1000]"), std::string::npos) << e.problems().at(0).message;
    }
  }
}

TEST(SweepPlan, TheKeyChangesWithTheBedTheIntruderAndTheDuration) {
  liquefy::dem::DemScene s;
  const auto k = sweep_key(s, 10.0);
  EXPECT_EQ(k, sweep_key(s, 10.0));
  EXPECT_NE(k, sweep_key(s, 5.0));
  auto t = s;
  t.intruder_density = 1010;
  EXPECT_NE(k, sweep_key(t, 10.0));
  t = s;
  t.count += 1;
  EXPECT_NE(k, sweep_key(t, 10.0));
  t = s;
  t.saturated = !s.saturated;  // the medium is in the run's name, not the key: one sweep has both
  EXPECT_EQ(k, sweep_key(t, 10.0));
}

}  // namespace
