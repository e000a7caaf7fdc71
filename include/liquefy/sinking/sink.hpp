// The sinking of an intruder in a shaken scene, end to end: regime from the thresholds,
// the cheapest model that answers the scene, the integration, and a report.
// "Only H.L. sinks" (DESIGN.md section 1): rigid and dry scenes are answered without
// integrating; G.E.L. scenes are integrated and flagged as outside the calibrated range.
#pragma once

#include "liquefy/core/error.hpp"

#include <optional>
#include <string>
#include <vector>

#include "liquefy/physics/mobility.hpp"
#include "liquefy/physics/scene.hpp"
#include "liquefy/physics/thresholds.hpp"
#include "liquefy/sinking/integrator.hpp"
#include "liquefy/sinking/model_choice.hpp"

namespace liquefy::sinking {

// Where a solver choice was made, so that a choice that cannot solve the scene is reported
// against the place the user set it: the scene file's line (or the --set flag) and the TOML
// key, or no place and the command-line flag.
struct OptionOrigin {
  std::string where;  // "models/x.toml:30:14", "--set solver.integrator=closed-form", or ""
  std::string key;    // "solver.integrator", "--integrator"
};

// Upper bounds of the [solver] fields that size a run (memory and time), checked by
// SinkOptions::problems() and the scene reader alike.
inline constexpr int max_output_points = 1000000;
inline constexpr double max_max_time_factor = 1e6;
// No run records more points than this, whatever the spacing asks (about 0.3 GB).
inline constexpr double max_recorded_points = 1e7;
// beta = S(h_eq) below this fraction of the largest cross-section: the drag (alpha
// proportional to beta) nearly vanishes; beta is floored here and the report warns.
inline constexpr double min_beta_fraction = 1e-3;

// --model auto's accuracy (SinkOptions::tolerance): the range it may take. Below the floor
// the ODE rungs' rtol (1e-3 x tolerance, error_bounds.hpp) would pass 1e-11, where CVODE's
// steps stop resolving in double precision.
inline constexpr double min_tolerance = 1e-8;

// The settlement interval of a drag constant with a standard error: the settlement at
// C - k s.e., C and C + k s.e. with k = drag_interval_se, its smallest and largest (C - k s.e.
// floored at min_interval_drag_constant, the scene's lower limit of drag.constant).
inline constexpr double drag_interval_se = 2.0;
inline constexpr double min_interval_drag_constant = 1e-9;
// The scene at one end of that interval: C + sign x drag_interval_se s.e. or, when the drag
// has a measured interval (DragLaw::constant_interval), that interval's low (sign < 0) or high
// end; floored at min_interval_drag_constant and capped at 1e6 m (the scene's range of
// drag.constant), with no s.e. or interval of its own. The one rule for sink and its batch.
physics::Scene drag_interval_scene(const physics::Scene& scene, double sign);

struct SinkOptions {
  std::string model = "auto";                               // auto | inertial | overdamped | linear
  std::string integrator = "auto";                          // auto: closed-form where it is exact, else cvode-bdf
  OptionOrigin model_origin{"", "solver.model"};            // where `model` was set
  OptionOrigin integrator_origin{"", "solver.integrator"};  // where `integrator` was set
  IntegratorOptions integrator_options;
  // 1: without a shaking duration, shaking lasts until the intruder has settled:
  // |h - h_eq| <= settle_tolerance |h0 - h_eq|, and for the inertial model tau |v| too.
  double settle_tolerance = 1e-3;
  // Points over the expected span (duration or settling), 2 .. max_output_points.
  int output_points = 201;
  // Without a duration, give up after this many relaxation times max(t_half, 2 m/alpha)
  // (never an endless run): status time_cap. 1 .. max_max_time_factor.
  double max_time_factor = 1e3;
  // 1, the accuracy --model auto must meet: the picked model's curve h(t) within
  //   max_t |h(t) - h_inertial(t)| <= tolerance x D,  D = |h0 - h_eq| (the intruder height
  // without an equilibrium), against the inertial model from the same h0, on the run's span;
  // the final depth h_final = h(t_end) is on that curve, so within it too (where the run
  // ends when settling is settle_tolerance's business). min_tolerance <= tolerance < 1;
  // tighter picks dearer models and tighter ODE tolerances. Unused with an explicit model.
  // The default is the accuracy of the rule auto used before the ladder (overdamped when
  // m/alpha < 1 % of t_half): its lag bound 2 (m/alpha)/tau is 1.4e-2 at that threshold.
  double tolerance = 2e-2;

  // Problems with the options, one string each, "name = value violates constraint".
  [[nodiscard]] Problems problems() const;
};

// Parameters of the sinking equation for a scene with shaking. Without an equilibrium
// (rho_B > rho_eff) beta is the largest cross-section, so alpha keeps its PGV scaling; where
// the waterline closes at h_eq (neutral buoyancy, rho_B -> rho_eff) beta is floored at
// min_beta_fraction of it. tau = alpha / (beta g rho_eff), derived from alpha.
SinkingParameters make_parameters(const physics::Scene& scene);

// What run_sink integrates for a scene with shaking: from h0 until the duration, or until
// settled (capped at max_time_factor relaxation times), with the layer bottom and full
// immersion events and options.output_points over the expected span. The charts use it to
// solve exactly what `sink` solves.
Schedule make_schedule(const physics::Scene& scene, const SinkingParameters& p, const SinkOptions& options);

// One rung as the ladder weighed it (model_choice.hpp's RungWeight, in words).
struct RungVerdict {
  Rung rung = Rung::threshold_only;
  std::optional<double> bound;  // 1, its error bound (SinkOptions::tolerance's E); none: no bound
  bool accepted = false;
  bool applies = true;  // false: the rung cannot answer this scene at all (n/a)
  std::string why;      // what the bound is made of, or why it does not apply
};

// What --model auto (or the user) picked, and why.
struct ModelChoice {
  std::optional<Model> model;    // none: the answer needs no integration
  std::string integrator;        // registry name, or "none"
  std::optional<Method> method;  // the integrator's kind (its registry row); none: "none"
  std::string reason;
  // Under --model auto: the rung picked, the bound that justified it (<= tolerance), and
  // every rung weighed up to it. Empty with an explicit model.
  std::optional<Rung> rung;
  std::optional<double> bound;
  // Why the rung's bound does not hold for the integrator that runs (a fixed-step method: the
  // ODE rungs' bound is that of an adaptive integrator at rtol); bound is then none. Empty: it holds.
  std::string no_bound;
  // s, the largest step a fixed-step integrator (euler, rk4) takes: solver.fixed_step (or a
  // tenth of the output interval), cut so that it divides the output interval; absent otherwise.
  std::optional<double> fixed_step;
  double tolerance = 0.0;
  std::vector<RungVerdict> ladder;
  // What the integrator runs with: the options', with rtol and atol tightened to the
  // tolerance on the ODE rungs.
  IntegratorOptions integrator_options;
};

// The cheapest model that answers the scene on `schedule` within options.tolerance: the
// ladder of decide_ladder (model_choice.hpp) with its reasons in words. An explicit model or
// integrator is honoured; run_sink checks that it can solve the scene. In model_choice.cpp.
ModelChoice choose_model(const physics::Scene& scene, physics::Regime regime, const SinkingParameters& p,
                         const Schedule& schedule, const SinkOptions& options);

// A run under a recorded motion (run_sink with a mobility): what drove it.
struct RecordRun {
  std::string source, law;                    // the record, the record law's name
  double duration = 0, dt = 0;                // s, the record's length and sample interval (the output grid)
  double fluid_time = 0;                      // s, with mobility > 0
  long segments = 0;                          // stretches of constant drag integrated one after another
  double mobility_min = 0, mobility_max = 0;  // 1, the factor's range (alpha = alpha_0 / m)
};

struct SinkReport {
  physics::Thresholds thresholds;
  physics::Regime regime = physics::Regime::rigid;
  double gamma = 0, pga = 0, pgv = 0;  // 1, m/s^2, m/s
  double h0 = 0;                       // m
  std::optional<double> h_eq;          // m, isostatic depth
  // s, the linearized (asymptotic) half-life of the approach to h_eq (needs h_eq).
  std::optional<double> t_half;
  // s, the drag law's time scale (C/PGV) (PGV/pgv_reference)^(1-n); t_half where h_eq exists.
  double drag_t_half = 0;
  double pgv_exponent = 1;             // 1, n of the drag law
  double alpha = 0, beta = 0;          // kg/s, m^2
  double inertial_time = 0;            // s, m / alpha
  double h_final = 0, settlement = 0;  // m
  // m and s: the deepest point of the run and when it was first reached (the recorded points,
  // refined on the cubic Hermite interpolant of (h, v) between them); h0 at 0 without motion.
  double h_max = 0, t_h_max = 0;
  double height = 0;  // m, the intruder's height (full immersion at h = height)
  // The drag constant C (m) of the run, its standard error (m) and where it came from: source
  // "default" (physics::paper_drag_constant), "scene", "calibration" (`sink --batch`: also
  // "column"), origin the file:line, --set flag or calibration file. run_sink sets the value
  // and the s.e.; the caller, which knows the files, the source and origin.
  double drag_constant = 0;
  std::optional<double> drag_constant_se;
  std::optional<std::pair<double, double>> drag_constant_interval;  // m, DragLaw::constant_interval
  std::string drag_source = "default", drag_origin;
  // m, with drag_constant_se: min and max of the settlement at C -+ drag_interval_se s.e. and C
  // (with drag_constant_interval: at its two ends and C).
  std::optional<double> settlement_low, settlement_high;
  bool sinks_through = false;  // no equilibrium: rho_B > rho_eff
  bool saturated = true;       // false: dry medium, no isostasy
  bool integrated = false;
  ModelChoice choice;
  IntegrationResult result;  // trajectory (t, h, v), events, statistics
  std::vector<double> chi;   // 1, normalized emerged volume at each output point
  double t_end = 0;          // s, when the sinking stopped
  std::string stop_reason;
  std::vector<std::string> notes;   // warnings and context for the user
  std::optional<RecordRun> record;  // a run under a record; absent for a sine

  [[nodiscard]] std::string brief() const;    // one line
  [[nodiscard]] std::string summary() const;  // the full human-readable report
  // --explain: every rung the ladder weighed, its bound and verdict (empty without a ladder).
  [[nodiscard]] std::string explanation() const;
};

// Throws ConfigError for a scene without shaking, bad options, or an explicit model or
// integrator that cannot solve the scene (named by its OptionOrigin).
SinkReport run_sink(const physics::Scene& scene, const SinkOptions& options);

// Under a recorded motion: `scene.shaking` is the record's equivalent sine (A = PGV^2 / PGA,
// w = PGA / PGV, lasting the record: io's scene reader makes it) and `mobility` the record
// law's factor on the record's grid (physics/mobility.hpp, motion/record_law.hpp). The
// regime is the peak's (Gamma = PGA / g); the model and integrator are chosen as for the
// sine, the ladder's bounds weighed at the least damping of the run (alpha_0 / max m). The
// chosen model is integrated stretch by stretch of constant mobility (consecutive factors
// within a relative 1e-9 are one stretch: h moves by under 1e-9 of D for it), each from the
// state the last one ended in, with a point at every sample of the record; a mobility of 0
// holds the intruder (h constant, v = 0). Mobility 1 everywhere is run_sink's sine run.
// An integrator that cannot restart from a velocity (closed-form's inertial box starts from
// rest) is refused when named, and replaced by cvode-bdf under auto.
SinkReport run_sink(const physics::Scene& scene, const SinkOptions& options, const physics::Mobility& mobility);

}  // namespace liquefy::sinking
