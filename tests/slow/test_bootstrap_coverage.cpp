// How often `fit --bootstrap`'s interval for C holds the value it is an interval for (issue 11:
// an interval a researcher can cite). Synthetic ensembles of the reference's design, 9 grid
// points (PGV 0.02 to 0.08 m/s) x 3 seeds: each seed's C is drawn log-normal about C0 =
// 0.027 m with s.d. 0.15 in ln C (the seeds' chaos, which no run's own noise shows), its run
// made by the linear model (closed form: the bootstrap does not depend on the model, and 200
// ensembles x 41 fits take about a minute) with chi noise 0.002. Label `slow`. The value the
// interval is for is C0, the centre of the seeds' C.
//   ctest --test-dir build -L slow -R BootstrapCoverage --output-on-failure
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "../unit/fit/synthetic_run.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/fit/bootstrap.hpp"
#include "liquefy/fit/drag_fit.hpp"

using namespace liquefy;
using namespace liquefy::fit;

namespace {

// One seed's run at one PGV: the linear model at that seed's C over six of C0's half-lives,
// 101 rows, chi noise 0.002.
ReferenceRun seed_run(double constant, double pgv, int seed, std::uint64_t noise_seed) {
  DragModel truth;
  truth.constant = constant;
  auto run = test::synthetic_run(truth, pgv, sinking::Model::linear, noise_seed, 0.002, 101, 6.0 * 0.027 / pgv);
  run.trajectory.meta = {
      {"scene", "synthetic.toml"}, {"seed", std::to_string(seed)}, {"shaking.amplitude_m", fmt(pgv)}};
  return run;
}

}  // namespace

// The fitted C of one ensemble scatters by about 3 % about C0 (0.15 / sqrt(27) = 2.9 % for a
// plain mean of the seeds' C), unbiased. The interval is narrower than it claims, and this
// test measures by how much, as a guard on the method: over 200 ensembles the nominal 95 %
// interval from 40 refits (widened for resampling's lost variance and by Student's t for the
// scatter's 18 degrees of freedom) covered C0 in 170 (85 %), and with the variance correction
// alone (the same refits, the t-factor taken back out) in 167. The band asserted, [150, 190],
// is four binomial s.d. (2.5 % at 85 %) either side of what was measured: a change that makes
// the interval markedly narrower or wider fails it. Why it falls short: the refits' own spread
// (the interval's width over 2 x 1.96 x the widenings: 2.1 % of C) is 0.62 of the true 3.3 %:
// sqrt(2/3) of it is resampling 3 values, the rest the 2.5 % and 97.5 % points of only 40
// refits, which sit inside the distribution's. With 200 refits, as fits/paper_dem/products.sh
// takes (this test with bo.resamples = 200 over 100 ensembles), it measured 91 % (89 % without
// the t-factor).
TEST(BootstrapCoverage, CsNominal95PercentIntervalCoversTheSeedsCentreAbout85PercentWith40Refits) {
  const double c0 = 0.027, sigma = 0.15;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> z(0.0, 1.0);
  FitOptions o;
  o.model = sinking::Model::linear;
  o.leave_one_out = false;
  SeedBootstrapOptions bo;
  bo.resamples = 40;
  const int sets = 200;
  int covered = 0, covered_variance_only = 0;
  double sum = 0, sum2 = 0, raw_sd_sum = 0;
  std::uint64_t noise_seed = 1000;
  for (int k = 0; k < sets; ++k) {
    std::vector<ReferenceRun> runs;
    for (int p = 0; p < 9; ++p)
      for (int s = 1; s <= 3; ++s)
        runs.push_back(seed_run(c0 * std::exp(sigma * z(rng)), 0.02 * std::pow(4.0, p / 8.0), s, noise_seed++));
    const auto fit = fit_drag(runs, o);
    ASSERT_TRUE(fit.converged()) << fit.summary();
    const double c = fit.drag.constant;
    sum += c / c0, sum2 += (c / c0) * (c / c0);
    bo.rng_seed = 5000 + static_cast<std::uint64_t>(k);
    const auto b = bootstrap_over_seeds(runs, o, fit, bo);
    ASSERT_EQ(b.degrees_of_freedom, 18);
    covered += b.interval.lo <= c0 && c0 <= b.interval.hi;
    // The same refits with the variance correction alone: each end pulled back towards C.
    const double lo = c + (b.interval.lo - c) / b.t_factor, hi = c + (b.interval.hi - c) / b.t_factor;
    covered_variance_only += lo <= c0 && c0 <= hi;
    raw_sd_sum += (b.interval.hi - b.interval.lo) / (2 * 1.96 * b.widening * b.t_factor) / c;
  }
  const double mean = sum / sets, sd = std::sqrt(sum2 / sets - mean * mean);
  std::printf("coverage %d of %d (variance correction alone %d); fitted C / C0 %.4f +- %.4f; the refits' spread %.4f\n",
              covered, sets, covered_variance_only, mean, sd, raw_sd_sum / sets);
  EXPECT_NEAR(mean, 1.0, 4 * sd / std::sqrt(double(sets)));
  EXPECT_GE(covered, 150) << covered << " of " << sets;
  EXPECT_LE(covered, 190) << covered << " of " << sets;
  EXPECT_LT(covered_variance_only, covered);
}
