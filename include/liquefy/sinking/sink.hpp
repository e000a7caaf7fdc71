// The sinking of an intruder in a shaken scene, end to end: regime from the thresholds,
// the cheapest model that answers the scene, the integration, and a report.
// "Only H.L. sinks" (DESIGN.md section 1): rigid and dry scenes are answered without
// integrating; G.E.L. scenes are integrated and flagged as outside the calibrated range.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "liquefy/physics/scene.hpp"
#include "liquefy/physics/thresholds.hpp"
#include "liquefy/sinking/integrator.hpp"

namespace liquefy::sinking {

struct SinkOptions {
  std::string model = "auto";       // auto | inertial | overdamped | linear
  std::string integrator = "auto";  // auto: closed-form where it is exact, else cvode-bdf
  IntegratorOptions integrator_options;
  // 1: without a shaking duration, shaking lasts until the intruder has settled:
  // max(|h - h_eq|, tau |v|) <= settle_tolerance |h0 - h_eq|.
  double settle_tolerance = 1e-3;
  int output_points = 201;          // points over the expected span (duration or settling)
  // Without a duration, give up after this many drag half-lives (never an endless run).
  double max_time_factor = 1e3;

  [[nodiscard]] std::vector<std::string> problems() const;
};

// Parameters of the sinking equation for a scene with shaking. Without an equilibrium
// (rho_B >= rho_eff) beta is the largest cross-section, so alpha keeps its PGV scaling.
SinkingParameters make_parameters(const physics::Scene& scene);

// What --model auto (or the user) picked, and why.
struct ModelChoice {
  std::optional<Model> model;  // none: the answer needs no integration
  std::string integrator;      // registry name, or "none"
  std::string reason;
};

// The cheapest model that answers the scene: no integration for rigid or dry; the closed
// form when it is exact (box footing); the overdamped ODE when the inertial time m/alpha is
// under 1 % of t_half; else the inertial ODE. An explicit model or integrator is honoured
// (and checked: a ConfigError says why it cannot solve the scene).
ModelChoice choose_model(const physics::Scene& scene, physics::Regime regime,
                         const SinkingParameters& p, const SinkOptions& options);

struct SinkReport {
  physics::Thresholds thresholds;
  physics::Regime regime = physics::Regime::rigid;
  double gamma = 0, pga = 0, pgv = 0;  // 1, m/s^2, m/s
  double h0 = 0;                       // m
  std::optional<double> h_eq;          // m, isostatic depth
  std::optional<double> t_half;        // s, of the exponential approach (needs h_eq)
  double drag_t_half = 0;              // s, C / PGV^n: the drag law's time scale
  double alpha = 0, beta = 0;          // kg/s, m^2
  double inertial_time = 0;            // s, m / alpha
  double h_final = 0, settlement = 0;  // m
  bool sinks_through = false;          // no equilibrium: rho_B >= rho_eff
  bool integrated = false;
  ModelChoice choice;
  IntegrationResult result;            // trajectory (t, h, v), events, statistics
  std::vector<double> chi;             // 1, normalized emerged volume at each output point
  double t_end = 0;                    // s, when the sinking stopped
  std::string stop_reason;
  std::vector<std::string> notes;      // warnings and context for the user

  [[nodiscard]] std::string brief() const;    // one line
  [[nodiscard]] std::string summary() const;  // the full human-readable report
};

SinkReport run_sink(const physics::Scene& scene, const SinkOptions& options);

}  // namespace liquefy::sinking
