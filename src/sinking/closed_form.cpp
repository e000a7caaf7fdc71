#include "liquefy/sinking/closed_form.hpp"

#include <algorithm>
#include <cmath>

#include "liquefy/core/error.hpp"
#include "liquefy/core/root_find.hpp"
#include "liquefy/sinking/events.hpp"

namespace liquefy::sinking {

double box_stiffness(const SinkingParameters& p) { return p.g * p.rho_eff * p.shape.width * p.shape.length; }

namespace {

bool box_non_oscillating(const SinkingParameters& p) { return p.alpha * p.alpha >= 4.0 * p.mass * box_stiffness(p); }

}  // namespace

DampedOscillator DampedOscillator::make(double m, double c, double k) {
  DampedOscillator o;
  const double disc = c * c - 4.0 * m * k;
  // Near critical damping the two-exponential form cancels; below 1e-8 relative
  // separation of the roots the critical form is accurate to ~1e-8.
  if (disc <= 1e-16 * c * c) {
    o.critical = true;
    o.r_slow = o.r_fast = -c / (2.0 * m);
    return o;
  }
  const double sq = std::sqrt(disc);
  // Stable quadratic roots: the small one from the product r1 r2 = k / m.
  o.r_fast = -(c + sq) / (2.0 * m);
  o.r_slow = k / (m * o.r_fast);
  return o;
}

double DampedOscillator::ratio(double t) const {
  if (critical) return (1.0 - r_slow * t) * std::exp(r_slow * t);
  return (r_fast * std::exp(r_slow * t) - r_slow * std::exp(r_fast * t)) / (r_fast - r_slow);
}

double DampedOscillator::velocity_ratio(double t) const {
  if (critical) return -r_slow * r_slow * t * std::exp(r_slow * t);
  return r_slow * r_fast * (std::exp(r_slow * t) - std::exp(r_fast * t)) / (r_fast - r_slow);
}

double DampedOscillator::time_to(double tol, double tau) const {
  auto measure = [&](double t) { return std::max(ratio(t), tau * std::abs(velocity_ratio(t))); };
  // x/x0 <= (|r_fast| / (|r_fast| - |r_slow|)) e^{r_slow t} (critical: (1 + |r| t) e^{r t}),
  // which brackets the crossing.
  // The bound is reached with equality, so widen it a little against rounding; the loop
  // terminates since the ratio decays exponentially.
  double hi = critical ? 1.0 / -r_slow : 1.05 * std::log(r_fast / ((r_fast - r_slow) * tol)) / -r_slow;
  while (measure(hi) > tol) hi *= 2.0;
  return find_root([&](double t) { return measure(t) - tol; }, 0.0, hi, 1e-15 * hi);
}

bool closed_form_is_exact(const SinkingProblem& problem) {
  const auto& p = problem.p;
  if (p.shape.kind != physics::ShapeKind::box || !p.h_eq) return false;
  return problem.model != Model::inertial || box_non_oscillating(p);
}

bool ClosedFormIntegrator::supports(const SinkingProblem& problem, const Schedule& schedule, std::string* why) const {
  auto fail = [&](const char* reason) {
    if (why) *why = reason;
    return false;
  };
  const auto& p = problem.p;
  if (!p.h_eq) return fail("there is no isostatic equilibrium (rho_B >= rho_eff): it sinks through");
  if (problem.model != Model::linear && p.shape.kind != physics::ShapeKind::box)
    return fail("only the linear model, or a box footing, has a closed form");
  if (problem.model == Model::inertial && !box_non_oscillating(p))
    return fail("the inertial box is underdamped (alpha^2 < 4 m k): it oscillates about h_eq");
  if (schedule.h0 > physics::shape_height(p.shape))
    return fail("the box starts fully immersed, where V_im is no longer linear");
  if (schedule.bottom_depth && *schedule.bottom_depth <= std::max(schedule.h0, *p.h_eq)) {
    if (why)
      *why = "the layer bottom at " + fmt(*schedule.bottom_depth) + " m lies on the way to h_eq = " + fmt(*p.h_eq) +
             " m (from h0 = " + fmt(schedule.h0) + " m)";
    return false;
  }
  return true;
}

ClosedFormCurve::ClosedFormCurve(const SinkingProblem& problem, const Schedule& schedule) {
  const auto& p = problem.p;
  h_eq_ = *p.h_eq;
  x0_ = schedule.h0 - h_eq_;
  tau_ = p.tau;
  oscillator_ = problem.model == Model::inertial;
  if (oscillator_) osc_ = DampedOscillator::make(p.mass, p.alpha, box_stiffness(p));
  t_stop_ = schedule.t_end;
  status_ = schedule.t_end_is_cap ? IntegrationStatus::time_cap : IntegrationStatus::reached_end;
  // Settling as events.hpp defines it, on the curve: x / x0 (and, for the oscillator, tau
  // |x' / x0|) down to the tolerance; the curve ends before the layer bottom (supports).
  const ScheduleEvents events(problem, schedule);
  if (events.watched(Event::settled)) {
    const double tol = *schedule.settle_tolerance;
    const double t_settle = events.at_rest() ? 0.0 : oscillator_ ? osc_.time_to(tol, tau_) : tau_ * std::log(1.0 / tol);
    if (t_settle <= t_stop_) t_stop_ = t_settle, status_ = ScheduleEvents::status(Event::settled);
  }
}

double ClosedFormCurve::depth(double t) const {
  return h_eq_ + x0_ * (oscillator_ ? osc_.ratio(t) : linear_ratio(t, tau_));
}

double ClosedFormCurve::velocity(double t) const {
  return x0_ * (oscillator_ ? osc_.velocity_ratio(t) : -linear_ratio(t, tau_) / tau_);
}

void ClosedFormIntegrator::integrate(const SinkingProblem& problem, const Schedule& schedule, IntegrationResult& out) {
  begin(problem, schedule, out);
  const ClosedFormCurve curve(problem, schedule);
  out.status = curve.status();
  const double t_stop = curve.t_stop();
  if (out.status == IntegrationStatus::settled) out.t_settled = t_stop;
  auto record = [&](double t) {
    out.t.push_back(t);
    out.h.push_back(curve.depth(t));
    out.v.push_back(curve.velocity(t));
  };
  const double dt = schedule.output_interval;
  for (long k = 0; static_cast<double>(k) * dt < t_stop * (1.0 - 1e-12); ++k) record(static_cast<double>(k) * dt);
  record(t_stop);
  out.t_reached = t_stop;
  // The box starts at most at its top (supports): full immersion only from the start.
  if (schedule.h0 >= physics::shape_height(problem.p.shape)) out.t_full_immersion = 0.0;
}

}  // namespace liquefy::sinking
