// A bound-constrained minimizer behind one interface (the NLopt backend, src/fit/nlopt_backend.cpp,
// is the only file that includes NLopt), and a bound-constrained least-squares solver with
// exact Jacobians (the GSL Levenberg–Marquardt backend, src/fit/gsl_lm_backend.cpp, the only
// file that includes GSL's multilarge_nlinear). What to minimize is a callable, how is an
// OptimizerOptions, what happened is an OptimizeResult whose status says whether it converged:
// running out of evaluations is a status, not an exception. An exception thrown by the
// objective is rethrown, unchanged, after the optimizer has stopped.
#pragma once

#include "liquefy/core/error.hpp"

#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "liquefy/core/names.hpp"

namespace liquefy::fit {

// The recommended algorithms, with what each is for: the one list --help and the tests quote.
// Any other NLopt algorithm name is accepted too (optimizer_problems checks it exists);
// gradient-based ones (LD_*, GD_*) get forward-difference gradients.
struct AlgorithmInfo {
  std::string_view name;
  std::string_view description;
};
std::span<const AlgorithmInfo> algorithm_registry();
// "LN_BOBYQA | LN_SBPLX | ...", for messages.
std::string algorithm_choices();
// Whether NLopt knows `name` (e.g. "LN_BOBYQA", "GN_DIRECT_L").
bool algorithm_exists(std::string_view name);
// Global algorithms (G*_): explore the whole box, then a local polish refines the optimum.
bool algorithm_is_global(std::string_view name);

struct OptimizerOptions {
  std::string algorithm = "LN_BOBYQA";  // any NLopt name; global ones are followed by `polish`
  std::string polish = "LN_BOBYQA";     // local algorithm after a global one ("" for none)
  // Objective evaluations, all stages together (the global stage gets 3/4 of them). More: a
  // surer optimum, each evaluation integrates every run once.
  int max_evaluations = 2000;
  // Stop when a step changes every parameter by less than this fraction of its value.
  double x_rel_tol = 1e-8;
  // Stop when a step changes the objective by less than this fraction of it.
  double f_rel_tol = 1e-12;

  // Problems with the options, one string each, "name = value violates constraint".
  [[nodiscard]] Problems problems() const;
};

enum class OptimizeStatus { converged, max_evaluations, failed };
inline constexpr auto optimize_status_names = make_names(std::pair{OptimizeStatus::converged, "converged"},
                                                         std::pair{OptimizeStatus::max_evaluations, "max_evaluations"},
                                                         std::pair{OptimizeStatus::failed, "failed"});

struct OptimizeResult {
  std::vector<double> x;  // the best point found (the initial point if none was evaluated)
  double f = 0.0;         // objective there
  int evaluations = 0;    // objective evaluations, all stages
  OptimizeStatus status = OptimizeStatus::failed;
  std::string code;       // NLopt's result name of the last stage ("XTOL_REACHED", "MAXEVAL_REACHED")
  std::string algorithm;  // what ran, "GN_DIRECT_L + LN_BOBYQA", or "GSL_LM"
  int iterations = 0;     // least squares: Levenberg–Marquardt iterations (0 for NLopt)
};

// The objective: f(x), finite; a non-finite value is treated as +inf (the optimizer backs off).
using Objective = std::function<double(std::span<const double>)>;

// Minimizes `f` over lower <= x <= upper from x0 (clamped into the box). `step` is the initial
// step per parameter (its scale). Throws ConfigError for bad options or bounds; rethrows what
// `f` threw.
OptimizeResult minimize(const Objective& f, std::vector<double> x0, const std::vector<double>& lower,
                        const std::vector<double>& upper, const std::vector<double>& step,
                        const OptimizerOptions& options);

// The Jacobian's sparsity, for least squares over runs with parameters of their own: the rows
// come in consecutive blocks (rows[b] each); the first `shared` parameters may move every row
// and, with `own`, parameter shared + b moves only block b's rows. The Jacobian is stored by
// row, its w = shared + own nonzero columns: jac[i w + j] = d r_i / d x_j for j < shared, and
// (own) jac[i w + shared] = d r_i / d x_{shared + b} for row i in block b. The solver then forms
// J^T J in O(m w^2), not O(m n^2): with a factor per run, n = runs + 1 but w = 2. Empty rows:
// dense, one block of all m rows, shared = n.
struct JacobianBlocks {
  std::size_t shared = 0;
  bool own = false;
  std::vector<std::size_t> rows;

  // w, the stored columns per row (n when dense).
  [[nodiscard]] std::size_t width(std::size_t n) const { return rows.empty() ? n : shared + (own ? 1 : 0); }
};

// Least squares: fills r (m residuals) at x and the Jacobian (row-major, JacobianBlocks'
// layout: dense, jac[i n + j] = d r_i / d x_j). The solver minimizes sum r_i^2.
using Residuals = std::function<void(std::span<const double> x, std::span<double> r, std::span<double> jac)>;
// Called after each iteration: evaluations so far and the best sum of squares.
using LeastSquaresProgress = std::function<void(int evaluations, double best)>;

struct LeastSquaresOptions {
  // Levenberg–Marquardt iterations; each costs one residual evaluation (two when a trial step
  // is rejected). On the DEM runs with a factor per run a fit takes ~10-40.
  int max_iterations = 500;
  // Residual evaluations, all iterations together (each integrates every run once): running
  // out is the status max_evaluations, like NLopt's budget.
  int max_evaluations = 5000;
  // Stop when a step changes every (mapped) parameter by less than this fraction.
  double x_rel_tol = 1e-10;
  // Stop when the scaled gradient of the sum of squares is below this.
  double g_tol = 1e-12;

  [[nodiscard]] Problems problems() const;
};

// Minimizes sum r_i(x)^2 over lower <= x <= upper from x0 (moved strictly inside the box) by
// Levenberg–Marquardt on the Jacobian `f` supplies, in `blocks`' layout (throws ConfigError when
// its rows do not add up to `residuals` or its columns to x0's). Throws ConfigError for bad options or
// bounds; rethrows what `f` threw. The result's evaluations count residual evaluations.
OptimizeResult least_squares(const Residuals& f, std::size_t residuals, std::vector<double> x0,
                             const std::vector<double>& lower, const std::vector<double>& upper,
                             const LeastSquaresOptions& options, const LeastSquaresProgress& progress = {},
                             const JacobianBlocks& blocks = {});

}  // namespace liquefy::fit
