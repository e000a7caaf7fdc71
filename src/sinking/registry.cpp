// The integrator registry: one row per integrator. The CLI (--integrator,
// --list-integrators), the charts and the tests all read this table.
#include <algorithm>
#include <array>

#include "liquefy/core/error.hpp"
#include "liquefy/sinking/closed_form.hpp"
#include "liquefy/sinking/exact_overdamped.hpp"
#include "liquefy/sinking/step_integrator.hpp"
#include "liquefy/sinking/sundials_integrator.hpp"

namespace liquefy::sinking {
namespace {

template <class T>
std::unique_ptr<Integrator> make(const IntegratorOptions& o) {
  return std::make_unique<T>(o);
}

constexpr std::array<IntegratorEntry, 11> registry{{
    {"cvode-bdf", "SUNDIALS CVODE, BDF orders 1-5, Newton with dense direct solver and analytic Jacobian",
     Method::adaptive, &make<SundialsIntegrator>},
    {"cvode-adams", "SUNDIALS CVODE, Adams-Moulton orders 1-12, Newton with dense direct solver and analytic Jacobian",
     Method::adaptive, &make_cvode_adams},
    {"arkode-erk", "SUNDIALS ARKODE ERKStep, default explicit adaptive Runge-Kutta table (order 4)", Method::adaptive,
     &make_arkode_erk},
    {"arkode-dirk",
     "SUNDIALS ARKODE ARKStep, fully implicit DIRK (default order 4), dense solver and analytic Jacobian",
     Method::adaptive, &make_arkode_dirk},
    {"gsl-rk8pd", "GSL odeiv2 Prince-Dormand (8, 9) explicit Runge-Kutta, adaptive", Method::adaptive, &make_gsl_rk8pd},
    {"gsl-rkf45", "GSL odeiv2 Runge-Kutta-Fehlberg (4, 5), adaptive", Method::adaptive, &make_gsl_rkf45},
    {"gsl-msbdf", "GSL odeiv2 multistep BDF orders 1-5, Newton with the analytic Jacobian", Method::adaptive,
     &make_gsl_msbdf},
    {"euler", "explicit Euler, fixed step (solver.fixed_step; order 1, unstable past 2 / |lambda|)", Method::fixed_step,
     &make_euler},
    {"rk4", "classical Runge-Kutta, fixed step (solver.fixed_step; order 4)", Method::fixed_step, &make_rk4},
    {"exact-overdamped",
     "the overdamped model by separation of variables: t(h) in closed form (box, sphere) or a fitted series (disc), h(t) by Newton; GSL quadrature and Brent without an equilibrium",
     Method::exact_overdamped, &make<ExactOverdampedIntegrator>},
    {"closed-form", "exact solution of the linear model (and of the box footing, where V_im is linear)",
     Method::closed_form, &make<ClosedFormIntegrator>},
}};

}  // namespace

std::span<const IntegratorEntry> integrator_registry() { return registry; }

const IntegratorEntry* find_integrator(std::string_view name) {
  const auto it =
      std::find_if(registry.begin(), registry.end(), [&](const IntegratorEntry& e) { return e.name == name; });
  return it == registry.end() ? nullptr : &*it;
}

std::string integrator_choices() {
  std::string names;
  for (const auto& r : registry) names.append(names.empty() ? "" : " | ").append(r.name);
  return names;
}

std::unique_ptr<Integrator> make_integrator(std::string_view name, const IntegratorOptions& opts,
                                            const std::string& key) {
  const IntegratorEntry* e = find_integrator(name);
  if (!e)
    throw ConfigError("", key, "= '" + std::string(name) + "' is not an integrator: one of " + integrator_choices());
  return e->make(opts);
}

}  // namespace liquefy::sinking
