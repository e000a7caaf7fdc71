#include "liquefy/sinking/estimate.hpp"

#include <cmath>
#include <limits>

#include "liquefy/sinking/closed_form.hpp"
#include "liquefy/sinking/events.hpp"
#include "liquefy/sinking/model_choice.hpp"
#include "liquefy/sinking/overdamped_travel.hpp"

namespace liquefy::sinking {
namespace {

// ClosedFormIntegrator::integrate's last point, without the points before it: the box's
// linear relaxation or damped oscillator, or a round intruder's linear model.
void closed_form_estimate(SinkEstimate& e, const SinkingProblem& problem, const Schedule& s) {
  const ClosedFormCurve curve(problem, s);
  e.path = EstimatePath::closed_form;
  e.model = problem.model;
  e.integrator = auto_integrator_names.name(AutoIntegrator::closed_form);
  e.status = curve.status();
  e.t_end = curve.t_stop();
  e.h_final = curve.depth(e.t_end);
  e.settlement = e.h_final - e.h0;
}

// A sphere's or a disc's overdamped model, which run_sink integrates by CVODE: its travel time
// answers exactly. ExactOverdampedIntegrator::integrate's last point: the first event on the
// path, else t_end.
void travel_estimate(SinkEstimate& e, const SinkingParameters& p, const Schedule& s) {
  const OverdampedTravel travel = OverdampedTravel::make(p, s.h0);
  if (!travel.ok()) return;
  const SinkingProblem problem{Model::overdamped, p};
  const ScheduleEvents events(problem, s);
  const double dir = travel.h_end() >= s.h0 ? 1.0 : -1.0;
  const PathStop stop = stop_on_path(events, s, travel.h_end(), dir, [&](double h) { return travel.time_to(h); });
  e.path = EstimatePath::overdamped_travel;
  e.model = Model::overdamped;
  e.integrator = "exact-overdamped";
  e.status = stop.event       ? ScheduleEvents::status(*stop.event)
             : s.t_end_is_cap ? IntegrationStatus::time_cap
                              : IntegrationStatus::reached_end;
  e.h_final = std::isnan(stop.h) ? travel.depth_at(stop.t) : stop.h;
  e.settlement = e.h_final - e.h0;
  e.t_end = stop.t;
}

}  // namespace

SinkEstimate estimate_sink(const physics::Scene& scene, const SinkOptions& options) {
  const auto& shaking = *scene.shaking;
  const auto& in = scene.intruder;
  SinkEstimate e;
  e.gamma = shaking.gamma();
  e.pgv = shaking.pgv();
  e.h0 = in.initial_depth;
  e.h_final = e.h0;
  e.t_end = shaking.duration.value_or(0.0);
  const auto thresholds = physics::compute_thresholds(scene.medium, in.shape, in.density, in.initial_depth);
  e.regime = physics::classify(e.gamma, thresholds);
  // make_parameters allocates nothing for a box (V_im is linear, so h_eq is a division); a
  // round intruder's h_eq is a Brent root. run_sink reports h_eq and t_half for rigid scenes too
  // (a dry medium has neither).
  const SinkingParameters p = make_parameters(scene);
  e.h_eq = p.h_eq;
  if (p.h_eq) e.t_half = p.tau * ln2;
  const Schedule s = make_schedule(scene, p, options);
  // choose_model's decision, without its words: threshold-only (rigid, dry) whatever the options.
  const LadderDecision d =
      decide_ladder(scene.medium.saturated, e.regime, p, s, options.tolerance, options.integrator_options.rtol);
  if (!d.model) {
    e.path = scene.medium.saturated ? EstimatePath::rigid : EstimatePath::dry;
    return e;
  }
  // run_sink honours explicit options; without an equilibrium the intruder sinks through,
  // which only an ODE follows.
  if (options.model != "auto" || options.integrator != "auto" || !p.h_eq) return e;
  if (d.integrator.integrator == AutoIntegrator::closed_form)
    closed_form_estimate(e, {*d.model, p}, s);
  else if (d.model == Model::overdamped && in.shape.kind != physics::ShapeKind::box)
    travel_estimate(e, p, s);
  return e;
}

}  // namespace liquefy::sinking
