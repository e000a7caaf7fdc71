// The SUNDIALS 6.4 integrators behind the Integrator interface: CVODE (BDF or Adams, Newton
// iterations with a dense direct solver and the model's analytic Jacobian) and ARKODE
// (ERKStep's default explicit table, or ARKStep fully implicit DIRK with the same dense
// solver and Jacobian). All share one driver loop: the output grid, events by SUNDIALS'
// root finding, the step budget and the statistics; each package is a table of its own
// entry points (a Backend, in the .cpp), so the loop never branches on it. One SUNDIALS memory per state
// dimension is created on first use and re-initialised for every later trajectory, so
// repeated solves allocate nothing.
#pragma once

#include <memory>

#include "liquefy/sinking/integrator.hpp"

namespace liquefy::sinking {

enum class SundialsMethod { cvode_bdf, cvode_adams, arkode_erk, arkode_dirk };

class SundialsIntegrator final : public Integrator {
 public:
  explicit SundialsIntegrator(const IntegratorOptions& options, SundialsMethod method = SundialsMethod::cvode_bdf);
  ~SundialsIntegrator() override;
  SundialsIntegrator(const SundialsIntegrator&) = delete;
  SundialsIntegrator& operator=(const SundialsIntegrator&) = delete;

  [[nodiscard]] std::string_view name() const override;
  void integrate(const SinkingProblem& problem, const Schedule& schedule, IntegrationResult& out) override;
  using Integrator::integrate;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Registry factories for each method (the registry stores plain function pointers).
std::unique_ptr<Integrator> make_cvode_adams(const IntegratorOptions& o);
std::unique_ptr<Integrator> make_arkode_erk(const IntegratorOptions& o);
std::unique_ptr<Integrator> make_arkode_dirk(const IntegratorOptions& o);

}  // namespace liquefy::sinking
