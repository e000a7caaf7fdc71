#include "liquefy/core/root_find.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include <memory>

#include "liquefy/core/error.hpp"

namespace liquefy {
namespace {

double trampoline(double x, void* p) {
  return (*static_cast<const std::function<double(double)>*>(p))(x);
}

}  // namespace

double find_root(const std::function<double(double)>& f, double lo, double hi, double xtol_abs,
                 double xtol_rel) {
  const double f_lo = f(lo);
  const double f_hi = f(hi);
  if (f_lo == 0.0) return lo;
  if (f_hi == 0.0) return hi;
  // Checked here: GSL's own check would go through its error handler.
  if ((f_lo < 0.0) == (f_hi < 0.0))
    throw NumericalError("gsl brent", "gsl_root_fsolver_set", "GSL_EINVAL", "root not bracketed");

  gsl_function gf{&trampoline, const_cast<std::function<double(double)>*>(&f)};
  std::unique_ptr<gsl_root_fsolver, decltype(&gsl_root_fsolver_free)> solver(
      gsl_root_fsolver_alloc(gsl_root_fsolver_brent), &gsl_root_fsolver_free);
  if (!solver) throw NumericalError("gsl brent", "gsl_root_fsolver_alloc", "NULL", std::string());
  int status = gsl_root_fsolver_set(solver.get(), &gf, lo, hi);
  if (status != GSL_SUCCESS)
    throw NumericalError("gsl brent", "gsl_root_fsolver_set", gsl_strerror(status), std::string());
  // Brent on a bracket halves it at worst every few iterations: 300 reaches any double.
  for (int iter = 0; iter < 300; ++iter) {
    status = gsl_root_fsolver_iterate(solver.get());
    if (status != GSL_SUCCESS)
      throw NumericalError("gsl brent", "gsl_root_fsolver_iterate", gsl_strerror(status), std::string());
    const double a = gsl_root_fsolver_x_lower(solver.get());
    const double b = gsl_root_fsolver_x_upper(solver.get());
    if (gsl_root_test_interval(a, b, xtol_abs, xtol_rel) == GSL_SUCCESS)
      return gsl_root_fsolver_root(solver.get());
  }
  throw NumericalError("gsl brent", "gsl_root_test_interval", "GSL_CONTINUE",
                       "no convergence in 300 iterations");
}

}  // namespace liquefy
