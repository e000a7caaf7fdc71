// Closed-form solutions of the sinking models, where they exist:
//  - the linear model, h(t) = h_eq + (h0 - h_eq) exp(-t / tau)   (eq. eq_decroissance_exp);
//  - the box footing, whose V_im(h) = B L h is linear, so the overdamped model *is* the linear
//    one (beta = B L) and the inertial one is a damped oscillator
//    m x'' + alpha x' + k x = 0, x = h - h_eq, k = g rho_eff B L, starting at rest.
// The oscillator is solved here for the non-oscillating case (alpha^2 >= 4 m k) only: an
// underdamped box would overshoot h_eq and may leave [0, H], where V_im stops being linear.
#pragma once

#include <cmath>

#include "liquefy/sinking/integrator.hpp"

namespace liquefy::sinking {

// Displacement from h_eq over its initial value, x(t)/x0, and velocity over x0 (1/s),
// for the linear relaxation of time tau (s).
inline double linear_ratio(double t, double tau) { return std::exp(-t / tau); }

// The critically or over-damped oscillator m x'' + c x' + k x = 0 from rest at x0:
// x(t)/x0 and x'(t)/x0. Requires c^2 >= 4 m k.
struct DampedOscillator {
  double r_slow = 0.0;  // 1/s, the root of m r^2 + c r + k = 0 nearer zero
  double r_fast = 0.0;  // 1/s
  bool critical = false;

  static DampedOscillator make(double m, double c, double k);
  [[nodiscard]] double ratio(double t) const;
  [[nodiscard]] double velocity_ratio(double t) const;
  // When max(x/x0, tau |x'/x0|) falls to `tol` (0 < tol < 1): the settling criterion of
  // Schedule. x/x0 falls monotonically from 1; the velocity term rises from 0 and decays.
  [[nodiscard]] double time_to(double tol, double tau) const;
};

// The closed form's curve for a problem it supports on a schedule (ClosedFormIntegrator::
// supports): h(t), h'(t), and where the run stops, the schedule's end or settling if that
// comes first, with its status. What the integrator records, and what sink --batch's estimate
// (estimate.cpp) reads at the end without the points before it.
class ClosedFormCurve {
 public:
  ClosedFormCurve(const SinkingProblem& problem, const Schedule& schedule);
  [[nodiscard]] double depth(double t) const;              // m
  [[nodiscard]] double velocity(double t) const;           // m/s
  [[nodiscard]] double t_stop() const { return t_stop_; }  // s
  [[nodiscard]] IntegrationStatus status() const { return status_; }

 private:
  // The linear model and the overdamped box relax with tau; the inertial box oscillator with
  // the roots of m r^2 + alpha r + k = 0.
  bool oscillator_ = false;
  DampedOscillator osc_;
  double h_eq_ = 0.0, x0_ = 0.0, tau_ = 0.0;  // m, m, s
  double t_stop_ = 0.0;
  IntegrationStatus status_ = IntegrationStatus::reached_end;
};

class ClosedFormIntegrator final : public Integrator {
 public:
  explicit ClosedFormIntegrator(const IntegratorOptions&) {}
  [[nodiscard]] std::string_view name() const override { return "closed-form"; }
  [[nodiscard]] bool supports(const SinkingProblem& problem, const Schedule& schedule, std::string* why) const override;
  void integrate(const SinkingProblem& problem, const Schedule& schedule, IntegrationResult& out) override;
  using Integrator::integrate;
};

// Whether the closed form solves `problem` exactly (not as an approximation): the box footing
// with an equilibrium, overdamped or non-oscillating inertial.
bool closed_form_is_exact(const SinkingProblem& problem);
// Spring constant of a box footing's buoyancy, k = g rho_eff B L (N/m).
double box_stiffness(const SinkingParameters& p);

}  // namespace liquefy::sinking
