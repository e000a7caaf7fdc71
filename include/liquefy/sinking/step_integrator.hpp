// One-step-at-a-time integrators behind the Integrator interface: GSL odeiv2 (rk8pd,
// rkf45, msbdf with the analytic Jacobian) and the fixed-step explicit Euler and classical
// RK4. They share one driver: the output grid (steps are cut at output times, so the
// recorded points are the method's own, not interpolated), events found by a sign change
// after each step and located by a root solve on the step's cubic Hermite interpolant,
// the step budget, divergence checks and the statistics.
#pragma once

#include <memory>

#include "liquefy/sinking/integrator.hpp"

namespace liquefy::sinking {

enum class StepMethod { gsl_rk8pd, gsl_rkf45, gsl_msbdf, euler, rk4 };

class StepIntegrator final : public Integrator {
 public:
  StepIntegrator(const IntegratorOptions& options, StepMethod method);
  ~StepIntegrator() override;
  StepIntegrator(const StepIntegrator&) = delete;
  StepIntegrator& operator=(const StepIntegrator&) = delete;

  [[nodiscard]] std::string_view name() const override;
  void integrate(const SinkingProblem& problem, const Schedule& schedule, IntegrationResult& out) override;
  using Integrator::integrate;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The fixed step (s) the fixed-step methods take on `schedule`: options.fixed_step, or
// default_fixed_step_fraction of the output interval; cut so that it divides each output
// interval.
inline constexpr double default_fixed_step_fraction = 0.1;
double requested_fixed_step(const IntegratorOptions& options, const Schedule& schedule);

// Explicit Euler's linear stability limit (s) at state y: the largest step with
// |1 + dt lambda| <= 1 for every eigenvalue lambda of the Jacobian, 2 Re(-lambda) / |lambda|^2
// (2 / |lambda| for a real one: 2 m / alpha at an inertial state without buoyancy stiffness,
// 2 / |J| overdamped). +inf where no eigenvalue decays.
double euler_stability_limit(const SinkingProblem& problem, const double* y);

std::unique_ptr<Integrator> make_gsl_rk8pd(const IntegratorOptions& o);
std::unique_ptr<Integrator> make_gsl_rkf45(const IntegratorOptions& o);
std::unique_ptr<Integrator> make_gsl_msbdf(const IntegratorOptions& o);
std::unique_ptr<Integrator> make_euler(const IntegratorOptions& o);
std::unique_ptr<Integrator> make_rk4(const IntegratorOptions& o);

}  // namespace liquefy::sinking
