// The GSL backend of fit::least_squares: the only file that includes GSL's multilarge_nlinear
// (Levenberg–Marquardt in a trust region, Moré scaling, Cholesky on the normal equations).
// multilarge rather than multifit: it asks for J^T J and products with J, never the m x n
// matrix, so the Jacobian's block structure (JacobianBlocks: a factor per run touches only its
// run's rows) makes them O(m w^2) for w stored columns per row. On the 27-run ensemble fit
// (270,027 rows, 28 parameters, w = 2) multifit's QR on the dense Jacobian took 75 % of the 44 s
// of CPU. The normal equations square the condition number; Moré's scaling and the LM damping
// keep them solvable, and the fit's standard errors come from its own Gauss-Newton step
// (uncertainty.hpp), not from here. GSL is C: the residual callback
// catches whatever the user's function throws, keeps the std::exception_ptr and returns
// GSL_EBADFUNC, which stops the driver; least_squares rethrows the original afterwards.
//
// GSL has no bounds, so each parameter is mapped from an unbounded u: x = lo + (hi - lo) s(u),
// s the logistic function. Near the lower bound of a range spanning decades (C in [1e-4, 10] m)
// x - lo ~ e^u: the solver then steps in ln C, which suits a time scale.
#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multilarge_nlinear.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>

#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/fit/optimizer.hpp"

namespace liquefy::fit {

Problems LeastSquaresOptions::problems() const {
  Problems out;
  if (max_iterations < 1)
    out.push_back({"", "max_iterations", "= " + std::to_string(max_iterations) + " violates >= 1"});
  if (max_evaluations < 1)
    out.push_back({"", "max_evaluations", "= " + std::to_string(max_evaluations) + " violates >= 1"});
  if (!(x_rel_tol > 0.0 && x_rel_tol < 1.0))
    out.push_back({"", "x_rel_tol", "= " + fmt(x_rel_tol) + " violates 0 < x_rel_tol < 1"});
  if (!(g_tol > 0.0 && g_tol < 1.0)) out.push_back({"", "g_tol", "= " + fmt(g_tol) + " violates 0 < g_tol < 1"});
  return out;
}

namespace {

double logistic(double u) { return 1.0 / (1.0 + std::exp(-u)); }

// What the C callbacks share with least_squares.
struct Context {
  const Residuals* f = nullptr;
  std::size_t m = 0, n = 0;
  JacobianBlocks blocks;                        // never empty here (dense: one block, shared = n)
  std::size_t w = 0;                            // stored columns per row
  std::vector<std::size_t> block_of_row_start;  // first row of each block
  std::vector<double> lower, upper;
  std::vector<double> x, r, jac;  // the last evaluation (x-space), its residuals and Jacobian
  std::vector<double> u_last;     // the u it was at
  bool has_last = false;
  std::vector<double> best_x;
  double best_f = std::numeric_limits<double>::infinity();
  int evaluations = 0;
  int max_evaluations = 0;
  bool out_of_budget = false;
  std::exception_ptr error;

  void to_x(const gsl_vector* u) {
    x.resize(n);
    for (std::size_t j = 0; j < n; ++j) x[j] = lower[j] + (upper[j] - lower[j]) * logistic(gsl_vector_get(u, j));
  }
  // Residuals and Jacobian at u (once per u: GSL asks for the Jacobian where it last asked for
  // the residuals).
  bool evaluate(const gsl_vector* u) {
    bool same = has_last;
    for (std::size_t j = 0; same && j < n; ++j) same = u_last[j] == gsl_vector_get(u, j);
    if (same) return true;
    if (evaluations >= max_evaluations) {
      out_of_budget = true;
      return false;
    }
    try {
      to_x(u);
      r.assign(m, 0.0);
      jac.assign(m * w, 0.0);
      (*f)(x, r, jac);
      ++evaluations;
      double cost = 0.0;
      for (double v : r) cost += v * v;
      if (!std::isfinite(cost)) return false;
      if (cost < best_f) best_f = cost, best_x = x;
      u_last.resize(n);
      for (std::size_t j = 0; j < n; ++j) u_last[j] = gsl_vector_get(u, j);
      has_last = true;
      return true;
    } catch (...) {
      error = std::current_exception();
      has_last = false;
      return false;
    }
  }
};

// The code that stops the driver when the evaluation fails: out of budget, or an error.
int failure(const Context& c) { return c.out_of_budget ? GSL_EMAXITER : GSL_EBADFUNC; }

int f_fn(const gsl_vector* u, void* data, gsl_vector* out) {
  auto* c = static_cast<Context*>(data);
  if (c->error || !c->evaluate(u)) return failure(*c);
  for (std::size_t i = 0; i < c->m; ++i) gsl_vector_set(out, i, c->r[i]);
  return GSL_SUCCESS;
}

// What multilarge asks of the Jacobian J_u = J_x D at u (D = dx/du, the bound map's chain rule:
// dx/du = (x - lo)(hi - x) / (hi - lo)): v = J_u a (NoTrans, m) or v = J_u^T a (Trans, n), either
// when v is given, and J_u^T J_u (full n x n) when JTJ is given, all from the stored rows.
int df_fn(CBLAS_TRANSPOSE_t trans, const gsl_vector* u, const gsl_vector* a, void* data, gsl_vector* v,
          gsl_matrix* JTJ) {
  auto* c = static_cast<Context*>(data);
  if (c->error || !c->evaluate(u)) return failure(*c);
  const std::size_t n = c->n, w = c->w, shared = c->blocks.shared;
  std::vector<double> d(n);
  for (std::size_t j = 0; j < n; ++j)
    d[j] = (c->x[j] - c->lower[j]) * (c->upper[j] - c->x[j]) / (c->upper[j] - c->lower[j]);
  // Row i's stored column k is parameter col(b, k).
  auto col = [&](std::size_t b, std::size_t k) { return k < shared ? k : shared + b; };
  if (v && a) {
    if (trans == CblasNoTrans) {
      std::vector<double> ad(n);
      for (std::size_t j = 0; j < n; ++j) ad[j] = gsl_vector_get(a, j) * d[j];
      for (std::size_t b = 0, i = 0; b < c->blocks.rows.size(); ++b)
        for (std::size_t e = i + c->blocks.rows[b]; i < e; ++i) {
          double s = 0.0;
          for (std::size_t k = 0; k < w; ++k) s += c->jac[i * w + k] * ad[col(b, k)];
          gsl_vector_set(v, i, s);
        }
    } else {
      std::vector<double> out(n, 0.0);
      for (std::size_t b = 0, i = 0; b < c->blocks.rows.size(); ++b)
        for (std::size_t e = i + c->blocks.rows[b]; i < e; ++i) {
          const double ai = gsl_vector_get(a, i);
          for (std::size_t k = 0; k < w; ++k) out[col(b, k)] += c->jac[i * w + k] * ai;
        }
      for (std::size_t j = 0; j < n; ++j) gsl_vector_set(v, j, out[j] * d[j]);
    }
  }
  if (JTJ) {
    // Each block's rows add to the shared x shared corner, its own column's products with the
    // shared ones, and its own diagonal: blocks never meet in their own columns.
    std::vector<double> m(n * n, 0.0);
    for (std::size_t b = 0, i = 0; b < c->blocks.rows.size(); ++b)
      for (std::size_t e = i + c->blocks.rows[b]; i < e; ++i) {
        const double* g = &c->jac[i * w];
        for (std::size_t k = 0; k < w; ++k) {
          if (g[k] == 0.0) continue;
          const std::size_t p = col(b, k);
          for (std::size_t l = 0; l <= k; ++l) m[p * n + col(b, l)] += g[k] * g[l];
        }
      }
    // m holds the lower triangle (p >= q): a row's stored columns are in increasing order.
    for (std::size_t p = 0; p < n; ++p)
      for (std::size_t q = 0; q <= p; ++q) {
        const double x = m[p * n + q] * d[p] * d[q];
        gsl_matrix_set(JTJ, p, q, x);
        gsl_matrix_set(JTJ, q, p, x);
      }
  }
  return GSL_SUCCESS;
}

// GSL's default error handler aborts: off while any solve runs (return codes are checked).
// The handler is one per process and solves run side by side on threads (the leave-one-out
// profile's factor fits), so the guards are counted: the first to enter saves the caller's
// handler, the last to leave restores it; none restores it under another's solve.
class QuietGsl {
 public:
  QuietGsl() {
    const std::lock_guard lock(state().mutex);
    if (state().active++ == 0) state().previous = gsl_set_error_handler_off();
  }
  ~QuietGsl() {
    const std::lock_guard lock(state().mutex);
    if (--state().active == 0) gsl_set_error_handler(state().previous);
  }
  QuietGsl(const QuietGsl&) = delete;
  QuietGsl& operator=(const QuietGsl&) = delete;

 private:
  struct State {
    std::mutex mutex;
    int active = 0;
    gsl_error_handler_t* previous = nullptr;
  };
  static State& state() {
    static State s;
    return s;
  }
};

struct WorkspaceDeleter {
  void operator()(gsl_multilarge_nlinear_workspace* w) const { gsl_multilarge_nlinear_free(w); }
};
struct VectorDeleter {
  void operator()(gsl_vector* v) const { gsl_vector_free(v); }
};

}  // namespace

OptimizeResult least_squares(const Residuals& f, std::size_t residuals, std::vector<double> x0,
                             const std::vector<double>& lower, const std::vector<double>& upper,
                             const LeastSquaresOptions& options, const LeastSquaresProgress& progress,
                             const JacobianBlocks& blocks) {
  if (auto ps = options.problems(); !ps.empty()) throw ConfigError(prefixed(std::move(ps), "fit.least_squares."));
  const std::size_t n = x0.size();
  if (n == 0 || lower.size() != n || upper.size() != n)
    throw ConfigError("", "fit.parameters", "need as many bounds as parameters (at least one)");
  if (residuals < n)
    throw ConfigError("", "fit.points",
                      "= " + std::to_string(residuals) + " violates points >= parameters (" + std::to_string(n) + ")");
  Context c;
  c.f = &f;
  c.m = residuals;
  c.n = n;
  c.blocks = blocks.rows.empty() ? JacobianBlocks{n, false, {residuals}} : blocks;
  std::size_t rows = 0;
  for (auto r : c.blocks.rows) rows += r;
  const std::size_t columns = c.blocks.shared + (c.blocks.own ? c.blocks.rows.size() : 0);
  if (rows != residuals || columns != n)
    throw ConfigError("", "fit.jacobian",
                      "blocks of " + std::to_string(rows) + " rows and " + std::to_string(columns) +
                          " columns violate the problem's " + std::to_string(residuals) + " residuals and " +
                          std::to_string(n) + " parameters");
  c.w = c.blocks.width(n);
  c.lower = lower;
  c.upper = upper;
  c.max_evaluations = options.max_evaluations;
  const QuietGsl quiet;
  std::unique_ptr<gsl_vector, VectorDeleter> u(gsl_vector_alloc(n));
  for (std::size_t j = 0; j < n; ++j) {
    if (!(lower[j] < upper[j]) || !std::isfinite(lower[j]) || !std::isfinite(upper[j]))
      throw ConfigError("", "fit.bounds",
                        "[" + fmt(lower[j]) + ", " + fmt(upper[j]) + "] violates finite lower < upper");
    // Strictly inside: the map reaches a bound only at u = +-inf.
    const double s = std::clamp((x0[j] - lower[j]) / (upper[j] - lower[j]), 1e-9, 1.0 - 1e-9);
    gsl_vector_set(u.get(), j, std::log(s / (1.0 - s)));
  }
  gsl_multilarge_nlinear_fdf fdf{};
  fdf.f = f_fn;
  fdf.df = df_fn;
  fdf.fvv = nullptr;
  fdf.n = residuals;
  fdf.p = n;
  fdf.params = &c;
  gsl_multilarge_nlinear_parameters params = gsl_multilarge_nlinear_default_parameters();
  params.trs = gsl_multilarge_nlinear_trs_lm;
  params.scale = gsl_multilarge_nlinear_scale_more;
  params.solver = gsl_multilarge_nlinear_solver_cholesky;
  std::unique_ptr<gsl_multilarge_nlinear_workspace, WorkspaceDeleter> w(
      gsl_multilarge_nlinear_alloc(gsl_multilarge_nlinear_trust, &params, residuals, n));
  if (!w) throw NumericalError("gsl", "gsl_multilarge_nlinear_alloc", "NULL", "allocation failed");

  OptimizeResult out;
  out.algorithm = "GSL_LM";
  // GSL's own driver, gsl_multilarge_nlinear_driver, goes on iterating after a failed
  // evaluation (it tests convergence whatever the iteration returned); this loop stops.
  int status = gsl_multilarge_nlinear_init(u.get(), &fdf, w.get());
  int info = 0;
  for (int iter = 0; status == GSL_SUCCESS || status == GSL_CONTINUE;) {
    const int step = gsl_multilarge_nlinear_iterate(w.get());
    if (c.error || c.out_of_budget) {
      status = c.out_of_budget ? GSL_EMAXITER : GSL_EBADFUNC;
      break;
    }
    // No step lowers the cost from the start: more iterations will not help. Later, GSL
    // resets its damping and goes on (as its driver does).
    if (step == GSL_ENOPROG && iter == 0) {
      status = GSL_ENOPROG;
      break;
    }
    ++iter;
    if (progress && !c.error) progress(c.evaluations, c.best_f);
    status = gsl_multilarge_nlinear_test(options.x_rel_tol, options.g_tol, 0.0, &info, w.get());
    // Converged to machine precision (tolerances finer than rounding): converged.
    if (status == GSL_ETOLF || status == GSL_ETOLX || status == GSL_ETOLG) status = GSL_SUCCESS;
    if (status == GSL_SUCCESS) break;
    if (status == GSL_CONTINUE && iter >= options.max_iterations) status = GSL_EMAXITER;
  }
  if (c.error) std::rethrow_exception(c.error);
  out.x = c.best_x.empty() ? x0 : c.best_x;
  out.f = c.best_f;
  out.evaluations = c.evaluations;
  out.iterations = static_cast<int>(gsl_multilarge_nlinear_niter(w.get()));
  switch (status) {
    case GSL_SUCCESS:
      out.status = OptimizeStatus::converged;
      out.code = info == 2 ? "GTOL_REACHED" : "XTOL_REACHED";
      break;
    case GSL_ENOPROG:
      // No step lowers the cost from the start: the start is a minimum to rounding.
      out.status = OptimizeStatus::converged;
      out.code = "NO_PROGRESS";
      break;
    case GSL_EMAXITER:
      out.status = OptimizeStatus::max_evaluations;
      out.code = c.out_of_budget ? "MAXEVAL_REACHED" : "MAXITER_REACHED";
      break;
    default:
      out.status = OptimizeStatus::failed;
      out.code = gsl_strerror(status);
      break;
  }
  return out;
}

}  // namespace liquefy::fit
