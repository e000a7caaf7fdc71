#include "liquefy/core/root_find.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include <exception>
#include <memory>

#include "liquefy/core/error.hpp"

namespace liquefy {
namespace {

// What GSL hands the thunk: the caller's function, and the exception that stopped it.
struct Callback {
  const std::function<double(double)>* f = nullptr;
  std::exception_ptr error;
};

// GSL's Brent solver is C: an exception must not unwind through its frames (undefined
// behaviour). The thunk catches, keeps the exception and returns 0: finite, and of no sign,
// so GSL takes no error path for it (a NaN would go through GSL's error handler, which
// aborts unless a program turned it off), and find_root rethrows the original after the GSL
// call returns. Once an exception is kept, the function is not called again.
double trampoline(double x, void* p) noexcept {
  auto* c = static_cast<Callback*>(p);
  if (c->error) return 0.0;
  try {
    return (*c->f)(x);
  } catch (...) {
    c->error = std::current_exception();
    return 0.0;
  }
}

}  // namespace

double find_root(const std::function<double(double)>& f, double lo, double hi, double xtol_abs, double xtol_rel) {
  const double f_lo = f(lo);
  const double f_hi = f(hi);
  if (f_lo == 0.0) return lo;
  if (f_hi == 0.0) return hi;
  // Checked here: GSL's own check would go through its error handler.
  if ((f_lo < 0.0) == (f_hi < 0.0))
    throw NumericalError("gsl brent", "gsl_root_fsolver_set", "GSL_EINVAL", "root not bracketed");

  Callback cb{&f, nullptr};
  gsl_function gf{&trampoline, &cb};
  // What f threw inside GSL, rethrown unchanged once GSL has returned.
  auto rethrow_if_thrown = [&] {
    if (cb.error) std::rethrow_exception(cb.error);
  };
  std::unique_ptr<gsl_root_fsolver, decltype(&gsl_root_fsolver_free)> solver(
      gsl_root_fsolver_alloc(gsl_root_fsolver_brent), &gsl_root_fsolver_free);
  if (!solver) throw NumericalError("gsl brent", "gsl_root_fsolver_alloc", "NULL", std::string());
  int status = gsl_root_fsolver_set(solver.get(), &gf, lo, hi);
  rethrow_if_thrown();
  if (status != GSL_SUCCESS)
    throw NumericalError("gsl brent", "gsl_root_fsolver_set", gsl_strerror(status), std::string());
  // Brent on a bracket halves it at worst every few iterations: 300 reaches any double.
  for (int iter = 0; iter < 300; ++iter) {
    status = gsl_root_fsolver_iterate(solver.get());
    rethrow_if_thrown();
    if (status != GSL_SUCCESS)
      throw NumericalError("gsl brent", "gsl_root_fsolver_iterate", gsl_strerror(status), std::string());
    const double a = gsl_root_fsolver_x_lower(solver.get());
    const double b = gsl_root_fsolver_x_upper(solver.get());
    if (gsl_root_test_interval(a, b, xtol_abs, xtol_rel) == GSL_SUCCESS) return gsl_root_fsolver_root(solver.get());
  }
  throw NumericalError("gsl brent", "gsl_root_test_interval", "GSL_CONTINUE", "no convergence in 300 iterations");
}

}  // namespace liquefy
