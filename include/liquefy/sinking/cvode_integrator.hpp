// CVODE (SUNDIALS 6.4) behind the Integrator interface: BDF, Newton iterations with a dense
// direct linear solver and the model's analytic Jacobian, events by CVODE's root finding.
// One CVODE memory per state dimension is created on first use and re-initialised for
// every later trajectory, so repeated solves allocate nothing.
#pragma once

#include <memory>

#include "liquefy/sinking/integrator.hpp"

namespace liquefy::sinking {

class CvodeIntegrator final : public Integrator {
 public:
  explicit CvodeIntegrator(const IntegratorOptions& options);
  ~CvodeIntegrator() override;
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  [[nodiscard]] std::string_view name() const override { return "cvode-bdf"; }
  [[nodiscard]] bool supports(const SinkingProblem&, const Schedule&, std::string*) const override;
  void integrate(const SinkingProblem& problem, const Schedule& schedule,
                 IntegrationResult& out) override;
  using Integrator::integrate;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace liquefy::sinking
