// The overdamped model alpha h' = g (rho_B V - rho_eff V_im(h)) solved by separation of
// variables: t(h) = alpha / g * integral_{h0}^{h} dh' / F(h'), F = rho_B V - rho_eff V_im (kg).
// With an equilibrium, t(h) and h(t) are OverdampedTravel's (overdamped_travel.hpp): closed
// forms for the box and the sphere, a Chebyshev series fitted once for the disc, inverted by
// bracketed Newton steps. Elsewhere (sinking through, a disc near neutral or zero density) the
// sphere and the disc are integrated by GSL adaptive quadrature with the logarithmic
// singularity at h_eq subtracted, and h(t) is a bracketed Brent root of t(h) = t. The events
// are t(h) at their depths. A reference for the ODE integrators, to about 1e-12 relative in t.
// The linear model separates too: t = tau ln(x0 / x).
#pragma once

#include "liquefy/sinking/integrator.hpp"

namespace liquefy::sinking {

class ExactOverdampedIntegrator final : public Integrator {
 public:
  explicit ExactOverdampedIntegrator(const IntegratorOptions&) {}
  [[nodiscard]] std::string_view name() const override { return "exact-overdamped"; }
  [[nodiscard]] bool supports(const SinkingProblem& problem, const Schedule& schedule, std::string* why) const override;
  void integrate(const SinkingProblem& problem, const Schedule& schedule, IntegrationResult& out) override;
  using Integrator::integrate;
};

// s, the overdamped model's time to go from depth a to depth b (both on the path from h0
// towards h_eq or, without equilibrium, downward), by quadrature (the closed forms' test
// reference). Throws NumericalError if the quadrature fails.
double overdamped_travel_time(const SinkingProblem& problem, double a, double b);

}  // namespace liquefy::sinking
