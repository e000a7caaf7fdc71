// The per-scene estimate behind `sink --batch`: regime, h_eq, t_half and the depth at the end
// of shaking through the cheapest adequate model, without building a trajectory and without
// allocating, where an analytic answer exists (rigid or dry: no sinking; a box footing in
// H.L. or G.E.L.: the closed form that `run_sink` would pick under --model auto; a sphere or
// a disc where the --tolerance ladder takes the linear model (its closed form) or the
// overdamped one (its travel time, overdamped_travel.hpp, where run_sink integrates the same
// model by CVODE)). Scenes that need an ODE (the inertial model, an underdamped box, a layer
// bottom on a box's way, sinking through) say so, and the caller runs `run_sink` for them. SI units.
#pragma once

#include <optional>
#include <string_view>

#include "liquefy/physics/scene.hpp"
#include "liquefy/physics/thresholds.hpp"
#include "liquefy/sinking/sink.hpp"

namespace liquefy::sinking {

enum class EstimatePath {
  rigid,              // Gamma < Gamma_HL: the intruder stays at h0
  dry,                // no buoyancy, no H.L. band: stays at h0
  closed_form,        // box footing, exact closed form (linear relaxation or damped oscillator),
                      // or a round intruder's linear model
  overdamped_travel,  // sphere or disc, the overdamped model's travel time inverted at t_end
  needs_integration,  // only an ODE answers: h_final, settlement and status are not set
};

struct SinkEstimate {
  EstimatePath path = EstimatePath::needs_integration;
  physics::Regime regime = physics::Regime::rigid;
  double gamma = 0, pgv = 0;                      // 1, m/s
  double h0 = 0;                                  // m
  std::optional<double> h_eq;                     // m, isostatic depth (saturated and rho_B <= rho_eff)
  std::optional<double> t_half;                   // s, linearized half-life (needs h_eq)
  double h_final = 0, settlement = 0, t_end = 0;  // m, m, s
  std::optional<Model> model;                     // closed_form: overdamped (= linear for a box), inertial or linear
  std::string_view integrator;                    // what answered: "closed-form" or "exact-overdamped"; empty: none
  IntegrationStatus status = IntegrationStatus::reached_end;
};

// What run_sink(scene, options) answers for h_final when the result's path is not
// needs_integration: to rounding on the closed forms; on overdamped_travel, the exact curve of
// the model that run_sink integrates by CVODE, so within that integration's error (the ladder's
// ODE share, 100 rtol h_scale). Requires scene.shaking. Explicit (non-auto) solver.model or
// solver.integrator options always give needs_integration: run_sink honours them.
SinkEstimate estimate_sink(const physics::Scene& scene, const SinkOptions& options);

}  // namespace liquefy::sinking
