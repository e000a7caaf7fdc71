// The per-scene estimate behind `sink --batch`: regime, h_eq, t_half and the depth at the end
// of shaking through the cheapest adequate model, without building a trajectory and without
// allocating, where an analytic answer exists (rigid or dry: no sinking; a box footing in
// H.L. or G.E.L.: the closed form that `run_sink` would pick under --model auto). Scenes that
// need an ODE (round intruders, an underdamped box, a layer bottom on the way, sinking
// through) say so, and the caller runs `run_sink` for them. SI units.
#pragma once

#include <optional>

#include "liquefy/physics/scene.hpp"
#include "liquefy/physics/thresholds.hpp"
#include "liquefy/sinking/sink.hpp"

namespace liquefy::sinking {

enum class EstimatePath {
  rigid,              // Gamma < Gamma_HL: the intruder stays at h0
  dry,                // no buoyancy, no H.L. band: stays at h0
  closed_form,        // box footing, exact closed form (linear relaxation or damped oscillator)
  needs_integration,  // only an ODE answers: h_final, settlement and status are not set
};

struct SinkEstimate {
  EstimatePath path = EstimatePath::needs_integration;
  physics::Regime regime = physics::Regime::rigid;
  double gamma = 0, pgv = 0;     // 1, m/s
  double h0 = 0;                 // m
  std::optional<double> h_eq;    // m, isostatic depth (saturated and rho_B <= rho_eff)
  std::optional<double> t_half;  // s, linearized half-life (needs h_eq)
  double h_final = 0, settlement = 0, t_end = 0;  // m, m, s
  std::optional<Model> model;    // closed_form: overdamped (= linear for a box) or inertial
  IntegrationStatus status = IntegrationStatus::reached_end;
};

// What run_sink(scene, options) answers for h_final, to rounding, when the result's path is
// not needs_integration. Requires scene.shaking. Explicit (non-auto) solver.model or
// solver.integrator options always give needs_integration: run_sink honours them.
SinkEstimate estimate_sink(const physics::Scene& scene, const SinkOptions& options);

}  // namespace liquefy::sinking
