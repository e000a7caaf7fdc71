// The overdamped model alpha h' = g (rho_B V - rho_eff V_im(h)) solved by separation of
// variables: t(h) = alpha / g * integral_{h0}^{h} dh' / F(h'), F = rho_B V - rho_eff V_im (kg).
// The box's F is linear (a logarithm); the sphere and the disc are integrated by GSL
// adaptive quadrature with the logarithmic singularity at h_eq subtracted and integrated
// in closed form. h(t) at the output points is a bracketed Brent root of t(h) = t; the
// events are t(h) at their depths. A reference for the ODE integrators, to quadrature
// accuracy (about 1e-12 relative in t). The linear model separates too: t = tau ln(x0 / x).
#pragma once

#include "liquefy/sinking/integrator.hpp"

namespace liquefy::sinking {

class ExactOverdampedIntegrator final : public Integrator {
 public:
  explicit ExactOverdampedIntegrator(const IntegratorOptions&) {}
  [[nodiscard]] std::string_view name() const override { return "exact-overdamped"; }
  [[nodiscard]] bool supports(const SinkingProblem& problem, const Schedule& schedule,
                              std::string* why) const override;
  void integrate(const SinkingProblem& problem, const Schedule& schedule,
                 IntegrationResult& out) override;
  using Integrator::integrate;
};

// s, the overdamped model's time to go from depth a to depth b (both on the path from h0
// towards h_eq or, without equilibrium, downward). Throws NumericalError if the quadrature fails.
double overdamped_travel_time(const SinkingProblem& problem, double a, double b);

}  // namespace liquefy::sinking
