// The NLopt backend of fit::minimize: the only file that includes NLopt. NLopt's C++ wrapper
// turns any exception from the objective into a generic failure, so the objective is wrapped:
// it catches, keeps the std::exception_ptr, asks NLopt to stop, and minimize rethrows the
// original afterwards.
#include <nlopt.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>

#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/fit/optimizer.hpp"

namespace liquefy::fit {

std::span<const AlgorithmInfo> algorithm_registry() {
  static constexpr std::array<AlgorithmInfo, 7> table{{
      {"LN_BOBYQA", "local, derivative-free quadratic model in a trust region (default; fast on smooth misfits)"},
      {"LN_SBPLX", "local, derivative-free subplex (Nelder-Mead on subspaces; robust to noise)"},
      {"LN_NELDERMEAD", "local, derivative-free simplex"},
      {"LN_COBYLA", "local, derivative-free linear approximations"},
      {"GN_DIRECT_L", "global, deterministic box subdivision, then the local polish"},
      {"GN_CRS2_LM", "global, controlled random search (fixed seed), then the local polish"},
      {"LD_LBFGS", "local, quasi-Newton on forward-difference gradients"},
  }};
  return table;
}

std::string algorithm_choices() {
  std::string out;
  for (const auto& a : algorithm_registry()) out += (out.empty() ? "" : " | ") + std::string(a.name);
  return out;
}

bool algorithm_exists(std::string_view name) {
  const std::string s(name);
  return nlopt_algorithm_from_string(s.c_str()) >= 0;
}

bool algorithm_is_global(std::string_view name) { return name.size() > 1 && name[0] == 'G'; }

Problems OptimizerOptions::problems() const {
  Problems out;
  if (!algorithm_exists(algorithm))
    out.push_back({"", "algorithm", "= '" + algorithm + "' is not an NLopt algorithm: e.g. " + algorithm_choices()});
  if (!polish.empty() && (!algorithm_exists(polish) || algorithm_is_global(polish)))
    out.push_back({"", "polish", "= '" + polish + "' is not a local NLopt algorithm (L*_): e.g. LN_BOBYQA"});
  if (max_evaluations < 1)
    out.push_back({"", "max_evaluations", "= " + std::to_string(max_evaluations) + " violates >= 1"});
  if (!(x_rel_tol >= 0.0 && x_rel_tol < 1.0))
    out.push_back({"", "x_rel_tol", "= " + fmt(x_rel_tol) + " violates 0 <= x_rel_tol < 1"});
  if (!(f_rel_tol >= 0.0 && f_rel_tol < 1.0))
    out.push_back({"", "f_rel_tol", "= " + fmt(f_rel_tol) + " violates 0 <= f_rel_tol < 1"});
  return out;
}

namespace {

// What the wrapped objective shares with minimize: the user's function, the best point so far,
// the evaluation count, and the exception that stopped the run.
struct Context {
  const Objective* f = nullptr;
  std::vector<double> best_x;
  double best_f = std::numeric_limits<double>::infinity();
  int evaluations = 0;
  std::exception_ptr error;
  nlopt::opt* opt = nullptr;
  std::vector<double> lower, upper;

  double eval(const std::vector<double>& x) {
    ++evaluations;
    double v = (*f)(x);
    if (!std::isfinite(v)) v = std::numeric_limits<double>::infinity();
    if (v < best_f) best_f = v, best_x = x;
    return v;
  }
};

double wrapped(const std::vector<double>& x, std::vector<double>& grad, void* data) {
  auto* c = static_cast<Context*>(data);
  if (c->error) return HUGE_VAL;
  try {
    const double f0 = c->eval(x);
    // Gradient-based algorithms: forward differences, stepping inward at an upper bound.
    for (std::size_t j = 0; j < grad.size(); ++j) {
      std::vector<double> xj = x;
      double h = 1e-7 * std::max(std::abs(x[j]), 1e-3 * (c->upper[j] - c->lower[j]));
      if (xj[j] + h > c->upper[j]) h = -h;
      xj[j] += h;
      grad[j] = (c->eval(xj) - f0) / h;
    }
    return f0;
  } catch (...) {
    c->error = std::current_exception();
    c->opt->force_stop();
    return HUGE_VAL;
  }
}

OptimizeStatus status_of(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS:
    case nlopt::STOPVAL_REACHED:
    case nlopt::FTOL_REACHED:
    case nlopt::XTOL_REACHED: return OptimizeStatus::converged;
    case nlopt::MAXEVAL_REACHED:
    case nlopt::MAXTIME_REACHED: return OptimizeStatus::max_evaluations;
    default: return OptimizeStatus::failed;
  }
}

// One NLopt stage from x (updated to the stage's best point); returns NLopt's result.
nlopt::result run_stage(Context& c, const std::string& algorithm, std::vector<double>& x,
                        const std::vector<double>& step, int max_evaluations, const OptimizerOptions& o) {
  const auto n = static_cast<unsigned>(x.size());
  nlopt::opt opt(algorithm.c_str(), n);
  c.opt = &opt;
  opt.set_lower_bounds(c.lower);
  opt.set_upper_bounds(c.upper);
  opt.set_min_objective(wrapped, &c);
  const bool gradient = algorithm.size() > 1 && algorithm[1] == 'D';
  // With forward-difference gradients one NLopt call costs n + 1 evaluations.
  opt.set_maxeval(std::max(1, max_evaluations / (gradient ? static_cast<int>(n) + 1 : 1)));
  opt.set_xtol_rel(o.x_rel_tol);
  opt.set_ftol_rel(o.f_rel_tol);
  // Not settable for every algorithm; those that ignore it use their own.
  try {
    opt.set_initial_step(step);
  } catch (const std::exception&) {
  }
  // Algorithms that need a subsidiary local optimizer (AUGLAG, MLSL) get BOBYQA.
  nlopt::opt local("LN_BOBYQA", n);
  local.set_xtol_rel(o.x_rel_tol);
  local.set_ftol_rel(o.f_rel_tol);
  opt.set_local_optimizer(local);
  double f = 0.0;
  nlopt::result r = nlopt::FAILURE;
  try {
    r = opt.optimize(x, f);
  } catch (const nlopt::forced_stop&) {
    r = nlopt::FORCED_STOP;
  } catch (const nlopt::roundoff_limited&) {
    r = nlopt::ROUNDOFF_LIMITED;
  } catch (const std::invalid_argument&) {
    r = nlopt::INVALID_ARGS;
  } catch (const std::runtime_error&) {
    r = nlopt::FAILURE;
  }
  c.opt = nullptr;
  if (!c.best_x.empty()) x = c.best_x;
  return r;
}

}  // namespace

OptimizeResult minimize(const Objective& f, std::vector<double> x0, const std::vector<double>& lower,
                        const std::vector<double>& upper, const std::vector<double>& step,
                        const OptimizerOptions& options) {
  if (auto ps = options.problems(); !ps.empty()) throw ConfigError(prefixed(std::move(ps), "fit.optimizer."));
  const std::size_t n = x0.size();
  if (n == 0 || lower.size() != n || upper.size() != n || step.size() != n)
    throw ConfigError("", "fit.parameters", "need as many bounds and steps as parameters (at least one)");
  for (std::size_t j = 0; j < n; ++j) {
    if (!(lower[j] < upper[j]) || !std::isfinite(lower[j]) || !std::isfinite(upper[j]))
      throw ConfigError("", "fit.bounds",
                        "[" + fmt(lower[j]) + ", " + fmt(upper[j]) + "] violates finite lower < upper");
    x0[j] = std::clamp(x0[j], lower[j], upper[j]);
  }
  Context c;
  c.f = &f;
  c.lower = lower;
  c.upper = upper;
  OptimizeResult out;
  out.algorithm = options.algorithm;
  std::vector<double> x = x0;
  nlopt::result r = nlopt::FAILURE;
  const bool polish = algorithm_is_global(options.algorithm) && !options.polish.empty();
  if (polish) {
    // The global stage gets 3/4 of the budget; the polish refines its best point.
    const int global_budget = std::max(1, options.max_evaluations * 3 / 4);
    r = run_stage(c, options.algorithm, x, step, global_budget, options);
    const int left = options.max_evaluations - c.evaluations;
    if (!c.error && left > 0 && r != nlopt::FORCED_STOP) {
      out.algorithm += " + " + options.polish;
      // Restart the trust region at a tenth of the initial step: the global stage is near.
      std::vector<double> small(step);
      for (auto& s : small) s *= 0.1;
      const nlopt::result rp = run_stage(c, options.polish, x, small, left, options);
      // The run converged if the polish did; a polish that ran out of budget did not.
      r = rp;
    }
  } else {
    r = run_stage(c, options.algorithm, x, step, options.max_evaluations, options);
  }
  if (c.error) std::rethrow_exception(c.error);
  out.x = c.best_x.empty() ? x0 : c.best_x;
  out.f = c.best_f;
  out.evaluations = c.evaluations;
  out.status = status_of(r);
  out.code = nlopt_result_to_string(static_cast<nlopt_result>(r));
  return out;
}

}  // namespace liquefy::fit
