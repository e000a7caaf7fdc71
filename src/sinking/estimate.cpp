#include "liquefy/sinking/estimate.hpp"

#include <cmath>

#include "liquefy/sinking/closed_form.hpp"
#include "liquefy/sinking/error_bounds.hpp"

namespace liquefy::sinking {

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
  // The closed form is what choose_model picks where it is exact: a box with an equilibrium.
  if (in.shape.kind != physics::ShapeKind::box) return e;
  if (options.model != "auto" || options.integrator != "auto" || !p.h_eq) return e;
  // The model choose_model's ladder takes for a box: the exact overdamped curve where the
  // inertial lag bound is within the tolerance, else the inertial one (both closed forms).
  const SinkingProblem problem{inertial_lag(p, in.initial_depth) <= options.tolerance ? Model::overdamped : Model::inertial, p};
  if (!closed_form_is_exact(problem)) return e;
  const Schedule s = make_schedule(scene, p, options);
  if (!ClosedFormIntegrator({}).supports(problem, s, nullptr)) return e;

  // ClosedFormIntegrator::integrate's last point, without the points before it.
  e.path = EstimatePath::closed_form;
  e.model = problem.model;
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
  return e;
}

}  // namespace liquefy::sinking
