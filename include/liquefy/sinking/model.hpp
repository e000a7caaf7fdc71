// The reduced-order sinking models (DESIGN.md section 1, "Sinking dynamics"):
//   inertial   (eq. equadiff):        rho_B V h'' = g (rho_B V - rho_eff V_im(h)) - alpha h'
//   overdamped (eq. equadiff_approx): alpha h'    = g (rho_B V - rho_eff V_im(h))
//   linear     (eq. eq_decroissance_exp): h' = (h_eq - h) / tau, tau = alpha / (beta g rho_eff)
// The state is y = (h) or y = (h, v) with h the immersed depth (m, downward) and v = h'.
// Right-hand sides and Jacobians are inline and allocation-free: integrators call them in
// their inner loop.
#pragma once

#include <optional>

#include "liquefy/core/names.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/physics/shape.hpp"

namespace liquefy::sinking {

enum class Model { inertial, overdamped, linear };
inline constexpr auto model_names =
    make_names(std::pair{Model::inertial, "inertial"}, std::pair{Model::overdamped, "overdamped"},
               std::pair{Model::linear, "linear"});

inline int model_dimension(Model m) { return m == Model::inertial ? 2 : 1; }

// Everything a right-hand side needs, derived once from a scene.
struct SinkingParameters {
  physics::Shape shape;
  double volume = 0.0;          // m^3 (m^2 per unit thickness for a disc)
  double mass = 0.0;            // kg, rho_B V
  double rho_eff = 0.0;         // kg/m^3
  double alpha = 0.0;           // kg/s, drag coefficient
  double g = standard_gravity;  // m/s^2
  // m, isostatic depth; absent without an equilibrium (rho_B > rho_eff, or a dry medium).
  std::optional<double> h_eq;
  // m^2, S(h_eq) (the waterline just below it), or the largest cross-section without
  // equilibrium; never below a floor where the waterline closes (see make_parameters).
  double beta = 0.0;
  double tau = 0.0;  // s, alpha / (beta g rho_eff): relaxation time of the linear model
};

struct SinkingProblem {
  Model model = Model::inertial;
  SinkingParameters p;
};

// Net downward force (N): weight minus buoyancy of the effective fluid.
inline double net_force(const SinkingParameters& p, double h) {
  return p.g * (p.mass - p.rho_eff * physics::immersed_volume(p.shape, h));
}

inline void rhs(const SinkingProblem& prob, const double* y, double* dy) {
  const auto& p = prob.p;
  switch (prob.model) {
    case Model::inertial:
      dy[0] = y[1];
      dy[1] = (net_force(p, y[0]) - p.alpha * y[1]) / p.mass;
      return;
    case Model::overdamped: dy[0] = net_force(p, y[0]) / p.alpha; return;
    case Model::linear: dy[0] = (*p.h_eq - y[0]) / p.tau; return;
  }
}

// Row-major Jacobian d(dy)/dy: 1x1 or 2x2. dF/dh = -g rho_eff S(h).
inline void jacobian(const SinkingProblem& prob, const double* y, double* jac) {
  const auto& p = prob.p;
  const double dforce = -p.g * p.rho_eff * physics::waterline_area(p.shape, y[0]);
  switch (prob.model) {
    case Model::inertial:
      jac[0] = 0.0;
      jac[1] = 1.0;
      jac[2] = dforce / p.mass;
      jac[3] = -p.alpha / p.mass;
      return;
    case Model::overdamped: jac[0] = dforce / p.alpha; return;
    case Model::linear: jac[0] = -1.0 / p.tau; return;
  }
}

}  // namespace liquefy::sinking
