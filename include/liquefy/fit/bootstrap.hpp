// The drag constant's uncertainty from the DEM's chaos: a bootstrap over seeds. Each run is a
// realization of a grid point (analysis::ensemble_key: the same effective scene but its seed);
// one resample draws, within every point, as many of its runs as it has, with replacement, and
// refits. The spread of the refitted C is the seed-to-seed uncertainty that the Gauss-Newton
// standard error (the misfit's noise within each run) does not see. Points with one run stay
// fixed, so a sweep of single realizations has no bootstrap (an error says so).
//
// Resampling n values with replacement keeps (n - 1) / n of their variance, so the refits'
// deviations from the full fit's C are widened by w = sqrt(n / (n - 1)) (n / (n - 1)
// averaged over the points with seeds: 1.22 for 3 seeds each), the correction
// analysis::power_law_exponent makes to the seeds' scatter. That fixes the variance, not its
// uncertainty: the scatter is known from few seeds, df = sum over points of (n - 1) degrees of
// freedom (18 for 9 points of 3), and an interval of z standard deviations from so few covers
// less than it claims. So the deviations are widened once more, by Student's t_df / z at the
// interval's level (1.07 for df = 18, 1.25 for 6), as a t-interval would be. Even so, on
// synthetic ensembles of the reference's design (tests/slow/test_bootstrap_coverage.cpp: 9
// points x 3 seeds, the seeds' C log-normal) the nominal 95 % interval covers the seeds' centre
// 85 % of the time with 40 refits and 91 % with 200 (the 2.5 % and 97.5 % points of few refits
// sit inside the distribution's): quote it as such. For a C that is nearly a weighted mean of per-run
// time scales, widening the refits is widening the scatter.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "liquefy/analysis/ensemble.hpp"
#include "liquefy/fit/drag_fit.hpp"

namespace liquefy::fit {

struct SeedBootstrapOptions {
  int resamples = 200;                // refits; 200 resolve a 95 % interval's ends to a few %
  std::uint64_t rng_seed = 20261217;  // fixed: the same interval every time for the same runs
  double level = 0.95;                // the percentile interval's coverage
  // With depth_factor_per_run: each refit's run factors start at the full fit's factor of the
  // run drawn (a resample holds the same runs, some twice), so a refit begins near its
  // optimum; false: at the options' start for every run, as a fit from scratch would. Both
  // converge to the same optimum within the fit's tolerance (tested).
  bool warm_run_factors = true;
  // Widen the refits' deviations by sqrt(n / (n - 1)) (above); false: the raw percentiles.
  bool widen = true;
  // Widen them further by t_df / z (above); false: the variance correction alone.
  bool studentize = true;
  // The refits stop at a step of this fraction of the parameters (Levenberg–Marquardt's
  // x_rel_tol, so Levenberg–Marquardt only; NLopt's refits keep the fit's tolerances), or the
  // fit's own where that is coarser. The interval comes from the spread of
  // the refits' C over resamples, some 100 standard errors wide on the ensemble: 1e-7 moves
  // each refit's C by far less than a digit of it, and spares the last of each refit's
  // linearly converging iterations (27,305 -> 17,556 solves for the quick start's 40).
  double refit_x_rel_tol = 1e-7;
  // Called after each refit with (done, resamples); may throw to stop (the exception propagates).
  std::function<void(int, int)> progress;
  [[nodiscard]] Problems problems() const;
};

struct SeedBootstrap {
  int resamples = 0;  // refits that converged (a refit that does not is left out, counted below)
  int not_converged = 0;
  long points = 0;              // grid points among the runs
  long points_with_seeds = 0;   // of them, with >= 2 runs: the ones resampled
  long solves = 0;              // ODE solves over all refits (the bootstrap's cost)
  double median = 0.0;          // m, of the refitted C (widened)
  analysis::Interval interval;  // m, percentile interval of the refitted C at `level` (widened)
  double widening = 1.0;        // 1, the factor w the refits' deviations were widened by
  double t_factor = 1.0;        // 1, and t_df / z on top of it (1 when not studentized)
  long degrees_of_freedom = 0;  // sum over the points with seeds of (runs - 1)
  double level = 0.95;
  std::uint64_t rng_seed = 0;
  [[nodiscard]] std::string summary() const;  // one line for the report
};

// The grid point of each run (indices into `runs`), in order of first appearance.
std::vector<std::vector<std::size_t>> seed_groups(const std::vector<ReferenceRun>& runs);

// Refits `runs` with `fit` (leave-one-out off; each refit starts from `start`'s optimum) on
// `options.resamples` resamples of the seeds. Throws ConfigError when no point has two runs.
SeedBootstrap bootstrap_over_seeds(const std::vector<ReferenceRun>& runs, FitOptions fit, const FitResult& start,
                                   const SeedBootstrapOptions& options);

}  // namespace liquefy::fit
