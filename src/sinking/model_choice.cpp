// --model auto's ladder: the decision (values and enums) and, for `sink`'s report and
// --explain, its reasons in words. SI units.
#include "liquefy/sinking/model_choice.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "liquefy/core/error.hpp"
#include "liquefy/sinking/closed_form.hpp"
#include "liquefy/sinking/error_bounds.hpp"
#include "liquefy/sinking/sink.hpp"

namespace liquefy::sinking {

using physics::Regime;

std::optional<double> RungWeight::finite_bound() const {
  return std::isfinite(bound) ? std::optional<double>(bound) : std::nullopt;
}

IntegratorPick pick_integrator(const SinkingProblem& problem, const Schedule& schedule) {
  if (problem.model != Model::linear && !closed_form_is_exact(problem)) return {AutoIntegrator::cvode_bdf, false};
  if (ClosedFormIntegrator({}).supports(problem, schedule, nullptr)) return {AutoIntegrator::closed_form, false};
  return {AutoIntegrator::cvode_bdf, true};
}

// Bounds add by the triangle inequality: a model's distance to the inertial curve through the
// overdamped one.
LadderDecision decide_ladder(bool saturated, Regime regime, const SinkingParameters& p, const Schedule& schedule,
                             double tolerance, double options_rtol) {
  LadderDecision d;
  const double inf = std::numeric_limits<double>::infinity();
  const double h0 = schedule.h0;
  // (c) The ODE rungs' share of the bound: rtol from the tolerance (the options' where that
  // is tighter).
  d.rtol = ode_rtol(p, h0, tolerance, options_rtol);
  auto weigh = [&](Rung rung, double bound, NotApplicable na = NotApplicable::none) {
    const bool ok = bound <= tolerance;  // an infinite or NaN bound never is
    d.weighed[d.count++] = {rung, bound, ok, na};
    return ok;
  };
  auto take = [&](Model model) {
    d.model = model;
    d.integrator = pick_integrator({model, p}, schedule);
  };
  // Threshold-only is the model's own answer (exact) for rigid and dry scenes; elsewhere the
  // intruder moves by about D, which staying at h0 misses entirely.
  if (!saturated || regime == Regime::rigid) {
    weigh(Rung::threshold_only, 0.0);
    return d;
  }
  weigh(Rung::threshold_only, inf);
  d.lag = inertial_lag(p, h0);
  d.ode = ode_error_bound(p, h0, d.rtol);
  const bool box = p.shape.kind == physics::ShapeKind::box;
  if (box && closed_form_is_exact({Model::overdamped, p}) &&
      ClosedFormIntegrator({}).supports({Model::overdamped, p}, schedule, nullptr)) {
    if (weigh(Rung::exact_overdamped, d.lag)) return take(Model::overdamped), d;
  } else {
    weigh(Rung::exact_overdamped, inf,
          !box     ? NotApplicable::not_linear
          : p.h_eq ? NotApplicable::closed_form_refuses
                   : NotApplicable::no_equilibrium);
  }
  if (box) {
    weigh(Rung::linear, inf, NotApplicable::box_linear_is_overdamped);
  } else if (p.h_eq && ClosedFormIntegrator({}).supports({Model::linear, p}, schedule, nullptr)) {
    d.linearization = linearization_error(p, h0);
    const bool finite = std::isfinite(d.linearization) && std::isfinite(d.lag);
    if (weigh(Rung::linear, finite ? d.linearization + d.lag : inf)) return take(Model::linear), d;
  } else {
    weigh(Rung::linear, inf, p.h_eq ? NotApplicable::closed_form_refuses : NotApplicable::no_equilibrium);
  }
  if (weigh(Rung::overdamped_ode, std::isfinite(d.lag) ? d.lag + d.ode : inf)) return take(Model::overdamped), d;
  // The reference model itself: only its integration errs, exactly (closed form) or within
  // the ODE share; always accepted, as nothing finer exists.
  take(Model::inertial);
  weigh(Rung::inertial_ode, d.integrator.integrator == AutoIntegrator::closed_form ? 0.0 : d.ode);
  d.weighed[d.count - 1].accepted = true;
  return d;
}

namespace {

// The closed form's own words for refusing `problem` on `schedule`.
std::string closed_form_refusal(const SinkingProblem& problem, const Schedule& schedule) {
  std::string why;
  (void)ClosedFormIntegrator({}).supports(problem, schedule, &why);
  return why;
}

// What each weighed rung's bound is made of, or why it does not apply: --explain's lines.
std::vector<RungVerdict> verdicts(const LadderDecision& d, const physics::Scene& scene, Regime regime,
                                  const SinkingParameters& p, const Schedule& schedule) {
  std::vector<RungVerdict> out;
  const double h0 = schedule.h0;
  // The words of the bounds, built only where a rung past threshold-only was weighed.
  ErrorBound lag;
  if (d.count > 1) lag = inertial_lag_bound(p, h0);
  for (const RungWeight& w : d.rungs()) {
    std::string why;
    switch (w.rung) {
      case Rung::threshold_only:
        why = !scene.medium.saturated
                  ? "dry medium: no buoyancy carries the grains, there is no H.L. band and no sinking"
              : regime == Regime::rigid
                  ? "rigid: Gamma < Gamma_HL, no contact slides, the intruder stays at h0"
                  : std::string(physics::regime_names.name(regime)) + ": Gamma >= Gamma_HL, the intruder sinks";
        break;
      case Rung::exact_overdamped:
        if (w.not_applicable == NotApplicable::not_linear)
          why = std::string(physics::shape_names.name(p.shape.kind)) +
                ": V_im is not linear, no closed form (quadrature and a root per point cost more than the ODE)";
        else if (!w.applies())
          why = "the closed form cannot solve this scene (" +
                (w.not_applicable == NotApplicable::no_equilibrium
                     ? std::string("no equilibrium")
                     : closed_form_refusal({Model::overdamped, p}, schedule)) +
                ")";
        else
          why = "box: V_im linear, the closed form is the exact overdamped curve; " + lag.why;
        break;
      case Rung::linear:
        if (w.not_applicable == NotApplicable::box_linear_is_overdamped)
          why = "a box's linear model is its exact overdamped one (above)";
        else if (w.not_applicable == NotApplicable::no_equilibrium)
          why = "no equilibrium (rho_B >= rho_eff): nothing to relax to";
        else if (!w.applies())
          why = "the closed form cannot solve this scene (" + closed_form_refusal({Model::linear, p}, schedule) + ")";
        else
          why = linearization_bound(p, h0).why + " + " + lag.why;
        break;
      case Rung::overdamped_ode:
      case Rung::inertial_ode: {
        const std::string integration =
            "integration " + fmt(ode_error_per_rtol) + " rtol h_scale / D = " + fmt(d.ode, 3);
        if (w.rung == Rung::overdamped_ode)
          why = lag.why + " + " + integration;
        else if (d.integrator.integrator == AutoIntegrator::closed_form)
          why = "the reference model, solved exactly (box, damped oscillator)";
        else
          why = "the reference model; " + integration;
        break;
      }
    }
    out.push_back({w.rung, w.finite_bound(), w.accepted, w.applies(), std::move(why)});
  }
  return out;
}

}  // namespace

ModelChoice choose_model(const physics::Scene& scene, Regime regime, const SinkingParameters& p,
                         const Schedule& schedule, const SinkOptions& options) {
  ModelChoice c;
  c.tolerance = options.tolerance;
  c.integrator_options = options.integrator_options;
  const LadderDecision d =
      decide_ladder(scene.medium.saturated, regime, p, schedule, options.tolerance, options.integrator_options.rtol);
  // Rigid and dry scenes need no integration whatever the options: the thresholds answer.
  if (!d.model) {
    c.ladder = verdicts(d, scene, regime, p, schedule);
    c.rung = Rung::threshold_only;
    c.bound = 0.0;
    c.integrator = "none";
    c.reason = c.ladder.back().why;
    return c;
  }
  IntegratorPick pick = d.integrator;
  if (options.model != "auto") {
    c.model = *model_names.parse(options.model);
    c.reason = "model '" + options.model + "' requested";
    pick = pick_integrator({*c.model, p}, schedule);
  } else {
    c.ladder = verdicts(d, scene, regime, p, schedule);
    const RungVerdict& rung = c.ladder.back();
    c.rung = rung.rung;
    c.bound = rung.bound;
    c.model = d.model;
    c.reason = std::string(rung_names.name(rung.rung)) + ": " + rung.why;
    // atol on the scale of the motion, as the default rtol x H would swamp a motion D << H.
    auto& io = c.integrator_options;
    io.rtol = d.rtol;
    const double dm = motion_scale(p, schedule.h0);
    if (dm > 0.0) io.atol = std::min(absolute_tolerance(io, {*c.model, p}), io.rtol * dm);
  }
  if (options.integrator != "auto") {
    c.integrator = options.integrator;
    if (const IntegratorEntry* e = find_integrator(c.integrator)) c.method = e->method;
    c.reason += "; integrator '" + options.integrator + "' requested";
    return c;
  }
  c.integrator = auto_integrator_names.name(pick.integrator);
  c.method = pick.integrator == AutoIntegrator::closed_form ? Method::closed_form : Method::adaptive;
  if (pick.integrator == AutoIntegrator::closed_form)
    c.reason += *c.model == Model::linear ? "; the linear model has a closed form"
                                          : "; the box footing's V_im is linear: the closed form is exact";
  else if (pick.closed_form_refused)
    // The closed form is exact here, but only on a schedule it supports (no layer bottom on
    // the way, not starting past the box's top).
    c.reason +=
        "; the closed form cannot solve this scene (" + closed_form_refusal({*c.model, p}, schedule) + "): cvode-bdf";
  return c;
}

}  // namespace liquefy::sinking
