#include "liquefy/fit/bootstrap.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "liquefy/core/units.hpp"

namespace liquefy::fit {

Problems SeedBootstrapOptions::problems() const {
  Problems out;
  if (resamples < 20 || resamples > 100000)
    out.push_back({"", "resamples",
                   "= " + std::to_string(resamples) +
                       " violates 20 <= resamples <= 100000 (fewer cannot place a 95 % interval's ends)"});
  if (!(level > 0.5 && level < 1.0)) out.push_back({"", "level", "= " + fmt(level) + " violates 0.5 < level < 1"});
  if (!(refit_x_rel_tol > 0.0 && refit_x_rel_tol < 1e-3))
    out.push_back(
        {"", "refit_x_rel_tol",
         "= " + fmt(refit_x_rel_tol) + " violates 0 < refit_x_rel_tol < 1e-3 (a looser one leaves C unconverged)"});
  return out;
}

std::string SeedBootstrap::summary() const {
  return "C over seeds: median " + fmt(median) + " m, " + fmt(100.0 * level, 3) + " % interval [" + fmt(interval.lo) +
         ", " + fmt(interval.hi) + "] m (" + std::to_string(resamples) +
         " refits on resamples of the seeds within each of " + std::to_string(points_with_seeds) + " of " +
         std::to_string(points) + " grid points with >= 2 runs, deviations from C widened x " + fmt(widening, 3) +
         " for resampling's lost variance and x " + fmt(t_factor, 3) + " for the scatter's " +
         std::to_string(degrees_of_freedom) + " degrees of freedom (Student's t); " + std::to_string(solves) +
         " ODE solves; RNG seed " + std::to_string(rng_seed) +
         (not_converged ? "; " + std::to_string(not_converged) + " refits did not converge, left out" : "") + ")";
}

std::vector<std::vector<std::size_t>> seed_groups(const std::vector<ReferenceRun>& runs) {
  std::vector<std::vector<std::size_t>> groups;
  std::map<std::string, std::size_t> by_key;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::string key = analysis::ensemble_key(runs[i].trajectory);
    // A run without a seed (not a DEM run) is a point of its own.
    if (key.empty()) {
      groups.push_back({i});
      continue;
    }
    const auto [it, fresh] = by_key.emplace(key, groups.size());
    if (fresh) groups.emplace_back();
    groups[it->second].push_back(i);
  }
  return groups;
}

namespace {
// A 64-bit draw onto [0, n) without modulo bias, the same on every platform (as the analysis'
// bootstrap does: std::uniform_int_distribution is not specified bit for bit).
__extension__ using u128 = unsigned __int128;
std::size_t draw(std::mt19937_64& rng, std::size_t n) {
  return static_cast<std::size_t>((static_cast<u128>(rng()) * static_cast<u128>(n)) >> 64);
}
}  // namespace

SeedBootstrap bootstrap_over_seeds(const std::vector<ReferenceRun>& runs, FitOptions fit, const FitResult& start,
                                   const SeedBootstrapOptions& options) {
  if (auto ps = options.problems(); !ps.empty()) throw ConfigError(prefixed(std::move(ps), "bootstrap."));
  const auto groups = seed_groups(runs);
  SeedBootstrap out;
  out.level = options.level;
  out.rng_seed = options.rng_seed;
  out.points = static_cast<long>(groups.size());
  double ratio = 0.0;  // sum of n / (n - 1) over the points with seeds (the widening's mean)
  for (const auto& g : groups)
    if (g.size() >= 2) {
      ++out.points_with_seeds;
      out.degrees_of_freedom += static_cast<long>(g.size()) - 1;
      ratio += static_cast<double>(g.size()) / static_cast<double>(g.size() - 1);
    }
  if (out.points_with_seeds == 0)
    throw ConfigError("", "--bootstrap",
                      "needs a grid point with two seeds or more: these " + std::to_string(runs.size()) +
                          " runs are single realizations (make them with sweep --seeds N)");
  fit.leave_one_out = false;
  fit.progress = nullptr;
  fit.least_squares.x_rel_tol = std::max(fit.least_squares.x_rel_tol, options.refit_x_rel_tol);
  fit.constant.initial = start.drag.constant;
  fit.pgv_exponent.initial = start.drag.pgv_exponent;
  fit.final_depth_factor.initial = start.drag.final_depth_factor;
  // The full fit's factor of each run, where it has one per run (in the runs' order).
  const bool warm = options.warm_run_factors && fit.depth_factor_per_run && start.runs.size() == runs.size();
  std::mt19937_64 rng(options.rng_seed);
  std::vector<double> constants;
  for (int b = 0; b < options.resamples; ++b) {
    std::vector<ReferenceRun> sample;
    sample.reserve(runs.size());
    fit.initial_run_factors.clear();
    for (const auto& g : groups)
      for (std::size_t k = 0; k < g.size(); ++k) {
        const std::size_t i = g[g.size() >= 2 ? draw(rng, g.size()) : 0];
        sample.push_back(runs[i]);
        if (warm) fit.initial_run_factors.push_back(start.runs[i].final_depth_factor);
      }
    const auto r = fit_drag(sample, fit);
    out.solves += r.solves;
    if (r.converged())
      constants.push_back(r.drag.constant);
    else
      ++out.not_converged;
    if (options.progress) options.progress(b + 1, options.resamples);
  }
  out.resamples = static_cast<int>(constants.size());
  if (constants.empty()) throw ConfigError("", "--bootstrap", "no refit converged: the bootstrap has no interval");
  if (options.widen) out.widening = std::sqrt(ratio / static_cast<double>(out.points_with_seeds));
  if (options.studentize) {
    const double q = 0.5 * (1.0 + options.level);
    out.t_factor = gsl_cdf_tdist_Pinv(q, static_cast<double>(out.degrees_of_freedom)) / gsl_cdf_ugaussian_Pinv(q);
  }
  const double stretch = out.widening * out.t_factor;
  for (double& c : constants) c = start.drag.constant + stretch * (c - start.drag.constant);
  out.median = analysis::median(constants);
  const double tail = 0.5 * (1.0 - options.level);
  out.interval = {analysis::quantile(constants, tail), analysis::quantile(constants, 1.0 - tail)};
  return out;
}

}  // namespace liquefy::fit
