// --model auto's ladder as one decision: which rung, model and integrator a scene takes under a
// tolerance, the bound that justified it, and every rung weighed up to it, as values and enums
// only (no strings, no allocation). `sink` (choose_model in sink.hpp, which adds the reasons'
// words and --explain's lines) and `sink --batch`'s estimate (estimate.hpp) both read it, so the
// batch cannot drift from what `sink` runs. The bounds are error_bounds.hpp's, of D; SI units.
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>

#include "liquefy/core/names.hpp"
#include "liquefy/physics/thresholds.hpp"
#include "liquefy/sinking/integrator.hpp"

namespace liquefy::sinking {

// The rungs of --model auto's ladder, in order of cost.
enum class Rung { threshold_only, exact_overdamped, linear, overdamped_ode, inertial_ode };
inline constexpr auto rung_names =
    make_names(std::pair{Rung::threshold_only, "threshold-only"}, std::pair{Rung::exact_overdamped, "exact-overdamped"},
               std::pair{Rung::linear, "linear"}, std::pair{Rung::overdamped_ode, "overdamped-ode"},
               std::pair{Rung::inertial_ode, "inertial-ode"});

// What --integrator auto runs a model with: its closed form where that is exact and supports
// the schedule, else CVODE's BDF. The names are the registry's (registry.cpp).
enum class AutoIntegrator { closed_form, cvode_bdf };
inline constexpr auto auto_integrator_names = make_names(std::pair{AutoIntegrator::closed_form, "closed-form"},
                                                         std::pair{AutoIntegrator::cvode_bdf, "cvode-bdf"});

struct IntegratorPick {
  AutoIntegrator integrator = AutoIntegrator::cvode_bdf;
  // The closed form is exact for the model but refuses this schedule (a layer bottom on the
  // way, a box starting past its top): ClosedFormIntegrator::supports says why.
  bool closed_form_refused = false;
};

// --integrator auto for `problem` on `schedule`.
IntegratorPick pick_integrator(const SinkingProblem& problem, const Schedule& schedule);

// Why a rung cannot answer a scene at all (it is n/a, not rejected).
enum class NotApplicable {
  none,                      // it applies
  no_equilibrium,            // rho_B >= rho_eff: nothing to relax to
  closed_form_refuses,       // ClosedFormIntegrator::supports is false for the rung's model
  not_linear,                // a sphere or a disc: V_im is not linear, no closed form
  box_linear_is_overdamped,  // a box's linear model is its exact overdamped one
};

// One rung as the ladder weighed it.
struct RungWeight {
  Rung rung = Rung::threshold_only;
  double bound = std::numeric_limits<double>::infinity();  // 1, of D; not finite: no bound
  bool accepted = false;
  NotApplicable not_applicable = NotApplicable::none;
  [[nodiscard]] bool applies() const { return not_applicable == NotApplicable::none; }
  [[nodiscard]] std::optional<double> finite_bound() const;
};

struct LadderDecision {
  std::array<RungWeight, 5> weighed{};  // the rungs up to the pick, in order
  std::size_t count = 0;
  // The bounds' parts (of D): the inertial lag (a), the linearization (b, weighed only where
  // the linear rung applies, else inf) and the ODE share (c) at `rtol`, the ODE rungs' rtol.
  double lag = std::numeric_limits<double>::infinity();
  double linearization = std::numeric_limits<double>::infinity();
  double ode = 0.0;
  double rtol = 0.0;
  // The pick's model and its integrator; no model: threshold-only (rigid, dry), no integration.
  std::optional<Model> model;
  IntegratorPick integrator;

  [[nodiscard]] std::span<const RungWeight> rungs() const { return {weighed.data(), count}; }
  [[nodiscard]] const RungWeight& pick() const { return weighed[count - 1]; }
};

// The ladder for a scene (saturated medium or not, its regime) with parameters `p` on
// `schedule`: threshold-only for dry and rigid scenes (exact: nothing moves), else the exact
// overdamped closed form (box), the linear exponential, the overdamped ODE and the inertial
// ODE (closed form for a non-oscillating box), the first whose bound is within `tolerance`;
// the inertial one always, as nothing finer exists. options_rtol caps the ODE rungs' rtol
// (error_bounds.hpp, ode_rtol).
LadderDecision decide_ladder(bool saturated, physics::Regime regime, const SinkingParameters& p,
                             const Schedule& schedule, double tolerance, double options_rtol);

}  // namespace liquefy::sinking
