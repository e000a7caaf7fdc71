#include "liquefy/sinking/estimate.hpp"

#include <cmath>
#include <limits>

#include "liquefy/sinking/closed_form.hpp"
#include "liquefy/sinking/error_bounds.hpp"
#include "liquefy/sinking/overdamped_travel.hpp"

namespace liquefy::sinking {
namespace {

// ClosedFormIntegrator::integrate's last point, without the points before it: the box's
// linear relaxation or damped oscillator, or a round intruder's linear model.
void closed_form_estimate(SinkEstimate& e, const SinkingProblem& problem, const Schedule& s) {
  const auto& p = problem.p;
  e.path = EstimatePath::closed_form;
  e.model = problem.model;
  e.integrator = "closed-form";
  const double x0 = s.h0 - *p.h_eq;
  const bool oscillator = problem.model == Model::inertial;
  const DampedOscillator osc = oscillator ? DampedOscillator::make(p.mass, p.alpha, box_stiffness(p)) : DampedOscillator{};
  double t_stop = s.t_end;
  e.status = s.t_end_is_cap ? IntegrationStatus::time_cap : IntegrationStatus::reached_end;
  if (s.settle_tolerance) {
    const double tol = *s.settle_tolerance;
    const double t_settle = x0 == 0.0 ? 0.0 : oscillator ? osc.time_to(tol, p.tau) : p.tau * std::log(1.0 / tol);
    if (t_settle <= t_stop) t_stop = t_settle, e.status = IntegrationStatus::settled;
  }
  e.h_final = *p.h_eq + x0 * (oscillator ? osc.ratio(t_stop) : linear_ratio(t_stop, p.tau));
  e.settlement = e.h_final - e.h0;
  e.t_end = t_stop;
}

// The ladder of choose_model (sink.cpp, walk_ladder) for a sphere or a disc, by the rungs'
// values alone: the linear closed form where its bound plus the lag is within the tolerance and
// the closed form supports the schedule, else the overdamped model where the lag plus the ODE
// share is (run_sink integrates it by CVODE; here its travel time answers exactly), else the
// inertial ODE (needs_integration). The same decision as the ladder's, kept in step by
// tests/physics/test_round_batch.cpp, which compares the two on random scenes.
void round_estimate(SinkEstimate& e, const SinkingParameters& p, const Schedule& s, const SinkOptions& options,
                    double lag) {
  const double tol = options.tolerance, h0 = s.h0;
  if (!std::isfinite(lag)) return;
  if (ClosedFormIntegrator({}).supports({Model::linear, p}, s, nullptr) && linearization_error(p, h0) + lag <= tol)
    return closed_form_estimate(e, {Model::linear, p}, s);
  const double rtol = ode_rtol(p, h0, tol, options.integrator_options.rtol);
  if (!(lag + ode_error_bound(p, h0, rtol) <= tol)) return;
  const OverdampedTravel travel = OverdampedTravel::make(p, h0);
  if (!travel.ok()) return;

  // ExactOverdampedIntegrator::integrate's last point: the first event on the path, else t_end.
  const double h_end = travel.h_end(), dir = h_end >= h0 ? 1.0 : -1.0;
  auto on_path = [&](double x) { return dir * (x - h0) >= 0.0 && dir * (h_end - x) > 0.0; };
  double t_stop = s.t_end, h_stop = std::numeric_limits<double>::quiet_NaN();
  e.status = s.t_end_is_cap ? IntegrationStatus::time_cap : IntegrationStatus::reached_end;
  auto stop_at = [&](double t, double h, IntegrationStatus status) {
    if (t <= t_stop) t_stop = t, h_stop = h, e.status = status;
  };
  if (s.settle_tolerance) {
    const double d = std::abs(*p.h_eq - h0);
    const double h_s = *p.h_eq - dir * *s.settle_tolerance * d;
    if (d <= 1e-14 * physics::shape_height(p.shape)) stop_at(0.0, h0, IntegrationStatus::settled);
    else if (on_path(h_s)) stop_at(travel.time_to(h_s), h_s, IntegrationStatus::settled);
  }
  if (s.bottom_depth && on_path(*s.bottom_depth))
    stop_at(travel.time_to(*s.bottom_depth), *s.bottom_depth, IntegrationStatus::reached_bottom);
  e.path = EstimatePath::overdamped_travel;
  e.model = Model::overdamped;
  e.integrator = "exact-overdamped";
  e.h_final = std::isnan(h_stop) ? travel.depth_at(t_stop) : h_stop;
  e.settlement = e.h_final - e.h0;
  e.t_end = t_stop;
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
  // The same order as choose_model: dry first, then rigid; neither moves.
  if (!scene.medium.saturated) {
    e.path = EstimatePath::dry;
    return e;
  }
  // make_parameters allocates nothing for a box (V_im is linear, so h_eq is a division); a
  // round intruder's h_eq is a Brent root. run_sink reports h_eq and t_half for rigid scenes too.
  const SinkingParameters p = make_parameters(scene);
  e.h_eq = p.h_eq;
  if (p.h_eq) e.t_half = p.tau * ln2;
  if (e.regime == physics::Regime::rigid) {
    e.path = EstimatePath::rigid;
    return e;
  }
  if (options.model != "auto" || options.integrator != "auto" || !p.h_eq) return e;
  const Schedule s = make_schedule(scene, p, options);
  const double lag = inertial_lag(p, in.initial_depth);
  if (in.shape.kind != physics::ShapeKind::box) {
    round_estimate(e, p, s, options, lag);
    return e;
  }
  // The model choose_model's ladder takes for a box: the exact overdamped curve where the
  // inertial lag bound is within the tolerance, else the inertial one (both closed forms).
  const SinkingProblem problem{lag <= options.tolerance ? Model::overdamped : Model::inertial, p};
  if (!closed_form_is_exact(problem)) return e;
  if (!ClosedFormIntegrator({}).supports(problem, s, nullptr)) return e;
  closed_form_estimate(e, problem, s);
  return e;
}

}  // namespace liquefy::sinking
