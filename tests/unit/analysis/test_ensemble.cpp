// The ensemble statistics by hand-computable cases: the median, the quantile, the bootstrap
// interval of a constant and of a two-valued sample, its reproducibility, and its coverage on
// a known distribution.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "liquefy/analysis/ensemble.hpp"

namespace {

using namespace liquefy::analysis;

TEST(Ensemble, MedianAndQuantileByHand) {
  EXPECT_EQ(median({3, 1, 5, 2, 4}), 3.0);  // 1..5 in any order
  EXPECT_EQ(median({4, 1, 3, 2}), 2.5);     // mean of the middle two
  EXPECT_EQ(median({7}), 7.0);
  EXPECT_TRUE(std::isnan(median({})));
  EXPECT_EQ(quantile({1, 2, 3, 4, 5}, 0.0), 1.0);
  EXPECT_EQ(quantile({1, 2, 3, 4, 5}, 1.0), 5.0);
  EXPECT_DOUBLE_EQ(quantile({1, 2, 3, 4, 5}, 0.1), 1.4);  // (5 - 1) * 0.1 = 0.4 past the first
  EXPECT_DOUBLE_EQ(quantile({10, 20}, 0.25), 12.5);
}

TEST(Ensemble, TheIntervalOfAConstantSampleIsThatConstant) {
  const auto i = bootstrap_median_interval({0.021, 0.021, 0.021, 0.021, 0.021});
  EXPECT_EQ(i.lo, 0.021);
  EXPECT_EQ(i.hi, 0.021);
  const auto one = bootstrap_median_interval({2.5});
  EXPECT_EQ(one.lo, 2.5);
  EXPECT_EQ(one.hi, 2.5);
  const auto none = bootstrap_median_interval({});
  EXPECT_TRUE(std::isnan(none.lo) && std::isnan(none.hi));
}

TEST(Ensemble, TheIntervalOfTwoValuesSpansThem) {
  // A resample of {0, 1} has median 0 (both 0, p = 1/4), 0.5 (p = 1/2) or 1 (p = 1/4): the
  // 2.5 % and 97.5 % quantiles of 2000 such medians are 0 and 1.
  const auto i = bootstrap_median_interval({0.0, 1.0});
  EXPECT_EQ(i.lo, 0.0);
  EXPECT_EQ(i.hi, 1.0);
  // Its width follows the median's standard error: 0, 1, ..., 1000 (a uniform density
  // f = 1/1000 at the median) gives s.e. = 1 / (2 f sqrt(n)) = 1000 / (2 sqrt(1001)) = 15.8,
  // so a 95 % interval about 2 x 1.96 x 15.8 = 62 wide around 500. Allowed: 45 to 85 (the
  // bootstrap's own 2000-draw noise and the sample's discreteness, about 10 % each).
  std::vector<double> x;
  for (int k = 0; k <= 1000; ++k) x.push_back(k);
  const auto j = bootstrap_median_interval(x);
  EXPECT_GT(j.hi - j.lo, 45.0);
  EXPECT_LT(j.hi - j.lo, 85.0);
  EXPECT_LT(j.lo, 500.0);
  EXPECT_GT(j.hi, 500.0);
}

TEST(Ensemble, TheIntervalIsReproducibleForItsSeed) {
  const std::vector<double> x{0.26, 0.52, 0.31, 0.40, 0.29, 0.35};
  const auto a = bootstrap_median_interval(x), b = bootstrap_median_interval(x);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
}

// Coverage: samples of 25 from N(0, 1), whose median is 0. The percentile bootstrap of a
// median is conservative-to-nominal at this size; over 400 trials the share that covers 0
// has a binomial s.d. of sqrt(0.95 * 0.05 / 400) = 0.011, so [0.90, 0.99] is more than 4 s.d.
// below and 3.6 above nominal: a wrong interval (e.g. a 68 % one, or one of the mean's s.d.
// divided by n) falls far outside it. 400 x 2000 resamples of 25: about 1 s.
TEST(Ensemble, The95PercentIntervalCoversTheTrueMedianAbout95PercentOfTheTime) {
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> normal(0.0, 1.0);
  int covered = 0;
  const int trials = 400;
  for (int k = 0; k < trials; ++k) {
    std::vector<double> x(25);
    for (auto& v : x) v = normal(rng);
    const auto i = bootstrap_median_interval(x, 0.95, 2000, 1000 + static_cast<std::uint64_t>(k));
    covered += i.lo <= 0.0 && 0.0 <= i.hi;
  }
  const double share = static_cast<double>(covered) / trials;
  EXPECT_GE(share, 0.90);
  EXPECT_LE(share, 0.99);
}

TEST(Ensemble, HalfSettlementTimeInterpolates) {
  Trajectory t;
  t.t = {0, 1, 2, 3};
  t.h = {0.0, 0.2, 0.6, 1.0};  // half of 1.0 reached between t = 1 and 2, at 1.75
  EXPECT_DOUBLE_EQ(half_settlement_time(t), 1.75);
  t.h = {1.0, 1.0, 1.0, 1.0};
  EXPECT_TRUE(std::isnan(half_settlement_time(t)));
}

TEST(Ensemble, RealizationsShareAKeyWhateverTheirSeedAndPacking) {
  Trajectory a;
  a.meta = {{"scene", "m.toml"},
            {"seed", "1"},
            {"shaking.amplitude_m", "0.001"},
            {"shaking.frequency_Hz", "12"},
            {"bed.porosity", "0.2"},
            {"intruder.h0_m", "0.008"}};
  Trajectory b = a;
  b.meta["seed"] = "2";
  b.meta["bed.porosity"] = "0.21";
  b.meta["intruder.h0_m"] = "0.007";
  EXPECT_EQ(ensemble_key(a), ensemble_key(b));
  b.meta["shaking.frequency_Hz"] = "18";
  EXPECT_NE(ensemble_key(a), ensemble_key(b));
  Trajectory no_seed;
  EXPECT_EQ(ensemble_key(no_seed), "");
}

// With the effective scene, runs of one scene file under other overrides are other points;
// realizations differ only in their seed and the packed porosity, which the key leaves out.
TEST(Ensemble, TheEffectiveSceneButItsSeedAndPorosityDecides) {
  const std::string scene = "[medium]\nporosity = 0.19  # 1\n[dem]\ncount = 120\nbox_width = 0.05  # m\nseed = 1\n";
  Trajectory a;
  a.meta = {{"scene", "models/paper_dem.toml"}, {"seed", "1"}};
  a.header.effective_scene = EffectiveScene{scene, 0, 0, 0};
  Trajectory b = a;
  b.meta["seed"] = "2";
  std::string other_seed = scene;
  other_seed.replace(other_seed.find("seed = 1"), 8, "seed = 2");
  other_seed.replace(other_seed.find("0.19"), 4, "0.21");
  b.header.effective_scene->toml = other_seed;
  EXPECT_EQ(ensemble_key(a), ensemble_key(b)) << "seed and porosity are the realization's";
  std::string wider = scene;
  wider.replace(wider.find("0.05"), 4, "0.10");
  b.header.effective_scene->toml = wider;
  EXPECT_NE(ensemble_key(a), ensemble_key(b)) << "same scene file, another box: another point";
}

}  // namespace

namespace {
using Groups = std::vector<std::vector<std::pair<double, double>>>;
}

// y = 3 / x exactly, three equal seeds at each of four points: the slope is -1 and every
// resample gives it, so the interval is the point.
TEST(Ensemble, AnExactPowerLawGivesItsExponentAndAPointInterval) {
  Groups g;
  for (double x : {1.0, 2.0, 4.0, 8.0}) g.push_back({{x, 3 / x}, {x, 3 / x}, {x, 3 / x}});
  const auto p = power_law_exponent(g);
  EXPECT_NEAR(p.exponent, -1.0, 1e-12);
  EXPECT_NEAR(p.ci.lo, -1.0, 1e-12);
  EXPECT_NEAR(p.ci.hi, -1.0, 1e-12);
  EXPECT_EQ(p.groups, 4);
  EXPECT_EQ(p.samples, 12);
}

// What the log axis cannot take is left out; one x left has no slope.
TEST(Ensemble, APowerLawNeedsTwoDistinctPositiveX) {
  const auto one = power_law_exponent({{{2.0, 1.0}, {2.0, 3.0}}, {{4.0, 0.0}, {NAN, 1.0}, {4.0, -1.0}}});
  EXPECT_TRUE(std::isnan(one.exponent) && std::isnan(one.ci.lo) && std::isnan(one.ci.hi));
  EXPECT_EQ(one.groups, 1);
  EXPECT_EQ(one.samples, 2);
  const auto two = power_law_exponent({{{2.0, 1.0}}, {{4.0, 0.5}, {4.0, 0.0}}});
  EXPECT_NEAR(two.exponent, -1.0, 1e-12);
  EXPECT_EQ(two.samples, 2);
}

// y = 2 x^-0.5 e^eps, eps ~ N(0, 0.3^2), 3 seeds at 9 points spanning x 1..100: over 200
// such data sets the slope is unbiased (mean within 4 standard errors of -0.5) and the 95 %
// interval covers -0.5 close to 95 % of the time. Without the sqrt(n / (n - 1)) widening a
// resampling of 3 per point keeps 2/3 of the variance and covers P(|Z| < 1.96 sqrt(2/3)) =
// 89 % (an independent resampling measured 87.5 %; with the widening 94.3 %). The binomial
// s.d. over 200 sets is 1.5 % at 95 %: [89, 99] % is four of those either side, and excludes
// the unwidened 89 % only just, so a lost widening is caught about half the time; the
// interval test below catches it always.
TEST(Ensemble, ThePowerLawIntervalCoversTheTrueExponentAbout95PercentOfTheTime) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> eps(0.0, 0.3);
  const int sets = 200;
  int covered = 0;
  double sum = 0, sum2 = 0;
  for (int k = 0; k < sets; ++k) {
    Groups g;
    for (int j = 0; j < 9; ++j) {
      const double x = std::pow(10.0, j / 4.0);
      g.emplace_back();
      for (int s = 0; s < 3; ++s) g.back().push_back({x, 2 * std::pow(x, -0.5) * std::exp(eps(rng))});
    }
    const auto p = power_law_exponent(g, 0.95, 400, 1000 + k);
    sum += p.exponent, sum2 += p.exponent * p.exponent;
    if (p.ci.lo <= -0.5 && -0.5 <= p.ci.hi) ++covered;
  }
  const double mean = sum / sets, sd = std::sqrt(sum2 / sets - mean * mean);
  EXPECT_NEAR(mean, -0.5, 4 * sd / std::sqrt(double(sets)));
  EXPECT_GE(covered, 178) << covered << " of " << sets;
  EXPECT_LE(covered, 198) << covered << " of " << sets;
}

// Two seeds at each of three points, ln y = -ln x + (+-d): the resamples' slopes are those of
// the widened values m +- sqrt(2) d, so the interval reaches the slope the most extreme
// resample gives, and the unwidened values could not reach it.
TEST(Ensemble, ThePowerLawIntervalWidensEachPointsScatterBySqrtNOverNMinusOne) {
  const double d = 0.1;
  Groups g;
  for (double x : {1.0, std::exp(1.0), std::exp(2.0)})
    g.push_back({{x, std::exp(-std::log(x) + d)}, {x, std::exp(-std::log(x) - d)}});
  const auto p = power_law_exponent(g, 0.95, 4000);
  EXPECT_NEAR(p.exponent, -1.0, 1e-12);
  EXPECT_EQ(p.replicated, 3);
  // Extreme resamples: the first point both high, the last both low (or the reverse): slope
  // -1 -+ sqrt(2) d (the points at ln x = 0, 2 move by sqrt(2) d each, over a run of 2). Each
  // has probability 1/64, so the 2.5 % quantile lies beyond the next grid value,
  // -1 - sqrt(2) d / 2, and within the extreme.
  EXPECT_LT(p.ci.lo, -1.0 - std::sqrt(2.0) * d / 2 + 1e-12);
  EXPECT_GE(p.ci.lo, -1.0 - std::sqrt(2.0) * d - 1e-12);
  EXPECT_LT(p.ci.lo, -1.0 - d);  // beyond what the unwidened values could give
  EXPECT_GT(p.ci.hi, -1.0 + d);
}

// One sample per point: every resample is the data, so there is no interval to give.
TEST(Ensemble, ThePowerLawHasNoIntervalWithoutRepeatedSeeds) {
  Groups g;
  for (double x : {1.0, 2.0, 4.0}) g.push_back({{x, 3 / x * (x == 2.0 ? 1.1 : 1.0)}});
  auto p = power_law_exponent(g);
  EXPECT_TRUE(std::isfinite(p.exponent));
  EXPECT_TRUE(std::isnan(p.ci.lo) && std::isnan(p.ci.hi));
  EXPECT_EQ(p.replicated, 0);
  EXPECT_EQ(p.distinct_x, 3);
  g[0].push_back({1.0, 3.3});  // one point with two seeds: still no scatter to resample elsewhere
  p = power_law_exponent(g);
  EXPECT_TRUE(std::isnan(p.ci.lo));
  EXPECT_EQ(p.replicated, 1);
}

// Grid points from keys: two seeds of one point and a copy of the first, another point, and a
// run without a seed. The copy is a duplicate of the first run, not a third seed.
TEST(Ensemble, RealizationGroupsCountASeedOnceAndLeaveAKeylessRunAlone) {
  Trajectory a;
  a.meta = {{"scene", "m.toml"}, {"seed", "1"}, {"shaking.amplitude_m", "0.001"}, {"shaking.frequency_Hz", "12"}};
  Trajectory b = a, copy = a, other = a, keyless;
  b.meta["seed"] = "2";
  other.meta["shaking.frequency_Hz"] = "18";
  const auto g = realization_groups({a, keyless, b, other, copy});
  ASSERT_EQ(g.points.size(), 3u);
  EXPECT_EQ(g.points[0].runs, (std::vector<std::size_t>{0, 2}));
  EXPECT_TRUE(g.points[0].keyed);
  EXPECT_EQ(g.points[1].runs, (std::vector<std::size_t>{1}));
  EXPECT_FALSE(g.points[1].keyed);
  EXPECT_EQ(g.points[2].runs, (std::vector<std::size_t>{3}));
  ASSERT_EQ(g.duplicates.size(), 1u);
  EXPECT_EQ(g.duplicates[0].run, 4u);
  EXPECT_EQ(g.duplicates[0].first, 0u);
  EXPECT_EQ(g.duplicates[0].point, 0u);
}
