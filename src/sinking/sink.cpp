#include "liquefy/sinking/sink.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "liquefy/core/error.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/sinking/closed_form.hpp"
#include "liquefy/sinking/error_bounds.hpp"
#include "liquefy/sinking/step_integrator.hpp"

namespace liquefy::sinking {

using physics::Regime;

Problems SinkOptions::problems() const {
  Problems out = integrator_options.problems();
  if (model != "auto" && !model_names.parse(model))
    out.push_back({"", "model", "= '" + model + "' is not a model: one of auto | " + model_names.choices()});
  if (integrator != "auto" && !find_integrator(integrator))
    out.push_back(
        {"", "integrator", "= '" + integrator + "' is not an integrator: one of auto | " + integrator_choices()});
  if (!(settle_tolerance > 0.0 && settle_tolerance < 1.0))
    out.push_back({"", "settle_tolerance", "= " + fmt(settle_tolerance) + " violates 0 < settle_tolerance < 1"});
  if (!(tolerance >= min_tolerance && tolerance < 1.0))
    out.push_back({"", "tolerance", "= " + fmt(tolerance) + " violates " + fmt(min_tolerance) + " <= tolerance < 1"});
  if (output_points < 2 || output_points > max_output_points)
    out.push_back({"", "output_points",
                   "= " + std::to_string(output_points) +
                       " violates 2 <= output_points <= " + std::to_string(max_output_points)});
  if (!(max_time_factor >= 1.0 && max_time_factor <= max_max_time_factor))
    out.push_back({"", "max_time_factor",
                   "= " + fmt(max_time_factor) + " violates 1 <= max_time_factor <= " + fmt(max_max_time_factor)});
  return out;
}

SinkingParameters make_parameters(const physics::Scene& scene) {
  const auto& in = scene.intruder;
  SinkingParameters p;
  p.shape = in.shape;
  p.volume = physics::volume(in.shape);
  p.mass = in.density * p.volume;
  p.rho_eff = physics::effective_density(scene.medium);
  // A dry medium has no fluid to float in: no isostasy.
  if (scene.medium.saturated) p.h_eq = physics::isostatic_depth(in.shape, in.density, p.rho_eff);
  // beta = S(h_eq), the waterline the intruder has as it arrives at h_eq (a box floating just
  // fully immersed keeps B L). Where the waterline closes (a sphere or disc near neutral
  // buoyancy) S -> 0 and so would alpha, with m/alpha and the run's length without bound:
  // the linearization behind the drag law has broken down there, and run_sink says so.
  const double s_max = physics::max_waterline_area(in.shape);
  p.beta = p.h_eq ? physics::waterline_area_below(in.shape, *p.h_eq) : s_max;
  p.beta = std::max(p.beta, min_beta_fraction * s_max);
  const double pgv = scene.shaking ? scene.shaking->pgv() : 0.0;
  const double t_half = pgv > 0.0 ? physics::half_life(scene.drag, pgv) : 0.0;
  p.alpha = physics::drag_coefficient(p.beta, p.rho_eff, t_half);
  // eq. t12lettre: the linearized relaxation time, from alpha itself (one source of truth).
  p.tau = p.alpha / (p.beta * p.g * p.rho_eff);
  return p;
}

namespace {

std::string stop_reason(const SinkReport& r, const physics::Scene& scene, const SinkOptions& o) {
  const auto& res = r.result;
  switch (res.status) {
    case IntegrationStatus::settled: {
      if (res.t_settled && *res.t_settled == 0.0) return "already at equilibrium (h0 = h_eq): settled at t = 0 s";
      const bool inertial = r.choice.model == Model::inertial;
      return std::string("settled (|h - h_eq|") + (inertial ? " and tau |v|" : "") + " <= " + fmt(o.settle_tolerance) +
             " |h0 - h_eq|) at t = " + fmt(res.t_reached) + " s";
    }
    case IntegrationStatus::reached_bottom:
      return "reached the layer bottom (" + fmt(*scene.medium.layer_thickness) + " m) at t = " + fmt(res.t_reached) +
             " s";
    case IntegrationStatus::fully_immersed:
      return "fully immersed at t = " + fmt(res.t_reached) +
             " s; the scene gives no medium.layer_thickness, so it would keep sinking";
    case IntegrationStatus::time_cap:
      return "time cap: not settled by t = " + fmt(res.t_reached) +
             " s (solver.max_time_factor = " + fmt(o.max_time_factor) +
             " x max(t_half, 2 m/alpha) = " + fmt(std::max(r.drag_t_half, 2.0 * r.inertial_time)) + " s)";
    case IntegrationStatus::reached_end:
      if (scene.shaking->duration) return "shaking stopped at t = " + fmt(*scene.shaking->duration) + " s";
      return "reached t_end = " + fmt(res.t_reached) + " s";
    case IntegrationStatus::step_limit:
    case IntegrationStatus::failed: return res.message;
  }
  return "";
}

}  // namespace

Schedule make_schedule(const physics::Scene& scene, const SinkingParameters& p, const SinkOptions& options) {
  const auto& shaking = *scene.shaking;
  const double inertial_time = p.mass / p.alpha;
  const double drag_t_half = p.tau * ln2;
  const double height = physics::shape_height(scene.intruder.shape);
  Schedule s;
  s.h0 = scene.intruder.initial_depth;
  const auto& duration = shaking.duration;
  // The slowest relaxation of the linearized dynamics: tau for the overdamped and the
  // strongly damped inertial motion, the envelope 2 m/alpha of an underdamped oscillation.
  const double relaxation = std::max(p.tau, 2.0 * inertial_time);
  if (duration) {
    s.t_end = *duration;
  } else {
    s.t_end = options.max_time_factor * std::max(drag_t_half, 2.0 * inertial_time);
    s.t_end_is_cap = true;
  }
  if (!duration && p.h_eq) s.settle_tolerance = options.settle_tolerance;
  s.bottom_depth = scene.medium.layer_thickness;
  s.stop_at_full_immersion = !duration && !p.h_eq && !s.bottom_depth;
  // Expected span, for the output spacing only: the duration, the linearized settling
  // time, or the time to cross the remaining height at the initial overdamped speed.
  double span = 10.0 * relaxation;
  if (duration)
    span = *duration;
  else if (p.h_eq)
    span = relaxation * std::log(1.0 / options.settle_tolerance);
  else if (const double f0 = net_force(p, s.h0); f0 > 0.0 && s.h0 < height)
    span = (height - s.h0) * p.alpha / f0;
  // A run that goes on far beyond its expected span still records at most
  // max_recorded_points points.
  s.output_interval = std::max(std::min(span, s.t_end) / (options.output_points - 1), s.t_end / max_recorded_points);
  return s;
}

namespace {

// The largest h over the recorded points and, between two of them where v turns from + to -,
// on the cubic Hermite interpolant of (h, v): the peak of an overshoot that falls between
// output points.
void find_h_max(const IntegrationResult& res, double& h_max, double& t_max) {
  h_max = res.h.empty() ? 0.0 : res.h.front();
  t_max = res.t.empty() ? 0.0 : res.t.front();
  for (std::size_t i = 0; i < res.h.size(); ++i)
    if (res.h[i] > h_max) h_max = res.h[i], t_max = res.t[i];
  if (res.v.size() != res.h.size()) return;
  for (std::size_t i = 0; i + 1 < res.h.size(); ++i) {
    const double v0 = res.v[i], v1 = res.v[i + 1], h0 = res.h[i], h1 = res.h[i + 1], dt = res.t[i + 1] - res.t[i];
    if (!(v0 > 0.0 && v1 <= 0.0 && dt > 0.0)) continue;
    // dH/ds = a s^2 + b s + c on s in [0, 1].
    const double a = 6.0 * h0 + 3.0 * dt * v0 - 6.0 * h1 + 3.0 * dt * v1;
    const double b = -6.0 * h0 - 4.0 * dt * v0 + 6.0 * h1 - 2.0 * dt * v1;
    const double c = dt * v0;
    double roots[2];
    int n = 0;
    if (std::abs(a) < 1e-300) {
      if (b != 0.0) roots[n++] = -c / b;
    } else if (const double disc = b * b - 4.0 * a * c; disc >= 0.0) {
      const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
      roots[n++] = q / a;
      if (q != 0.0) roots[n++] = c / q;
    }
    for (int k = 0; k < n; ++k) {
      const double u = roots[k];
      if (!(u > 0.0 && u < 1.0)) continue;
      const double u2 = u * u, u3 = u2 * u;
      const double h =
          (2 * u3 - 3 * u2 + 1) * h0 + (u3 - 2 * u2 + u) * dt * v0 + (-2 * u3 + 3 * u2) * h1 + (u3 - u2) * dt * v1;
      if (h > h_max) h_max = h, t_max = res.t[i] + u * dt;
    }
  }
}

// The chosen model under a record's mobility, stretch by stretch (see run_sink in sink.hpp).
void integrate_record(Integrator& integrator, const SinkingProblem& problem, const Schedule& s,
                      const physics::Mobility& mob, RecordRun& info, IntegrationResult& out) {
  out.clear();
  const std::size_t n = mob.factor.size();
  const bool inertial = problem.model == Model::inertial;
  double h = s.h0, v = s.v0;
  out.t = {0.0};
  out.h = {h};
  out.v = {0.0};
  if (!inertial && mob.factor[0] > 0.0) {
    SinkingProblem first = problem;
    first.p.alpha = problem.p.alpha / mob.factor[0];
    first.p.tau = first.p.alpha / (first.p.beta * first.p.g * first.p.rho_eff);
    const double y[2] = {h, 0.0};
    double dy[2] = {0.0, 0.0};
    rhs(first, y, dy);
    out.v[0] = dy[0];
  }
  if (s.h0 >= physics::shape_height(problem.p.shape)) out.t_full_immersion = 0.0;
  out.status = IntegrationStatus::reached_end;
  IntegrationResult seg;
  info.mobility_min = *std::min_element(mob.factor.begin(), mob.factor.end());
  info.mobility_max = *std::max_element(mob.factor.begin(), mob.factor.end());
  for (std::size_t k0 = 0; k0 < n;) {
    const double m = mob.factor[k0];
    std::size_t k1 = k0 + 1;
    while (k1 < n && (m == 0.0 ? mob.factor[k1] == 0.0 : std::abs(mob.factor[k1] - m) <= 1e-9 * m)) ++k1;
    ++info.segments;
    const double ta = static_cast<double>(k0) * mob.dt, tb = static_cast<double>(k1) * mob.dt;
    if (m == 0.0) {
      // Rigid: the grains' friction holds the intruder.
      v = 0.0;
      for (std::size_t k = k0 + 1; k <= k1; ++k) {
        out.t.push_back(static_cast<double>(k) * mob.dt);
        out.h.push_back(h);
        out.v.push_back(0.0);
      }
      out.t_reached = tb;
      k0 = k1;
      continue;
    }
    SinkingProblem sp = problem;
    sp.p.alpha = problem.p.alpha / m;
    sp.p.tau = sp.p.alpha / (sp.p.beta * sp.p.g * sp.p.rho_eff);
    Schedule ss = s;
    ss.h0 = h;
    ss.v0 = inertial ? v : 0.0;
    ss.t_end = tb - ta;
    ss.t_end_is_cap = false;
    ss.output_interval = mob.dt;
    ss.settle_tolerance.reset();
    ss.stop_at_full_immersion = false;
    integrator.integrate(sp, ss, seg);
    for (std::size_t i = 1; i < seg.t.size(); ++i) {
      out.t.push_back(ta + seg.t[i]);
      out.h.push_back(seg.h[i]);
      out.v.push_back(seg.v[i]);
    }
    out.stats.steps += seg.stats.steps;
    out.stats.rhs_evals += seg.stats.rhs_evals;
    out.stats.jac_evals += seg.stats.jac_evals;
    out.stats.error_test_failures += seg.stats.error_test_failures;
    out.stats.nonlinear_failures += seg.stats.nonlinear_failures;
    if (seg.t_full_immersion && !out.t_full_immersion) out.t_full_immersion = ta + *seg.t_full_immersion;
    out.t_reached = ta + seg.t_reached;
    if (seg.status != IntegrationStatus::reached_end) {
      out.status = seg.status;
      out.message = seg.message;
      if (seg.t_bottom) out.t_bottom = ta + *seg.t_bottom;
      return;
    }
    h = seg.h.back();
    v = seg.v.back();
    k0 = k1;
  }
}

SinkReport run_sink_once(const physics::Scene& scene, const SinkOptions& options,
                         const physics::Mobility* mobility = nullptr) {
  if (!scene.shaking)
    throw ConfigError("", "shaking",
                      "is required by sink: add a [shaking] table with amplitude (m) and frequency (Hz)");
  if (auto problems = options.problems(); !problems.empty())
    throw ConfigError(prefixed(std::move(problems), "solver."));
  const auto& shaking = *scene.shaking;
  const auto& in = scene.intruder;
  SinkReport r;
  r.thresholds = physics::compute_thresholds(scene.medium, in.shape, in.density, in.initial_depth);
  r.gamma = shaking.gamma();
  r.pga = shaking.pga();
  r.pgv = shaking.pgv();
  r.regime = physics::classify(r.gamma, r.thresholds);
  r.h0 = in.initial_depth;
  r.saturated = scene.medium.saturated;
  r.pgv_exponent = scene.drag.pgv_exponent;
  r.drag_constant = scene.drag.constant;
  r.drag_constant_se = scene.drag.constant_se;
  r.drag_constant_interval = scene.drag.constant_interval;
  r.height = physics::shape_height(in.shape);
  r.h_max = r.h0;

  const SinkingParameters p = make_parameters(scene);
  r.h_eq = p.h_eq;
  r.drag_t_half = p.tau * ln2;
  if (p.h_eq) r.t_half = r.drag_t_half;
  r.alpha = p.alpha;
  r.beta = p.beta;
  r.inertial_time = p.mass / p.alpha;
  r.sinks_through = scene.medium.saturated && !p.h_eq;

  // The schedule first: whether the closed form can answer depends on it (a layer bottom on
  // the way to h_eq, a box starting past its top).
  Schedule s = make_schedule(scene, p, options);
  if (mobility) {
    if (mobility->factor.empty() || !(mobility->dt > 0.0))
      throw ConfigError("", "record", "has no samples to drive the sinking (a mobility needs at least one interval)");
    if (!scene.shaking->duration ||
        std::abs(*scene.shaking->duration - mobility->duration()) > 1e-9 * mobility->duration())
      throw ConfigError("", "record", "the scene's shaking must last the record (" + fmt(mobility->duration()) + " s)");
    for (double m : mobility->factor)
      if (!(std::isfinite(m) && m >= 0.0))
        throw ConfigError("", "record", "mobility factor " + fmt(m) + " violates 0 <= m < inf");
    // The record's own grid: a point at every sample.
    s.output_interval = mobility->dt;
    r.record =
        RecordRun{mobility->source, mobility->law, mobility->duration(), mobility->dt, mobility->fluid_time(), 0, 0, 0};
  }

  if (mobility) {
    // The ladder at the least damping of the run, where the inertial lag is largest.
    const double m_max = *std::max_element(mobility->factor.begin(), mobility->factor.end());
    SinkingParameters worst = p;
    if (m_max > 0.0) {
      worst.alpha = p.alpha / m_max;
      worst.tau = worst.alpha / (worst.beta * worst.g * worst.rho_eff);
    }
    r.choice = choose_model(scene, r.regime, worst, s, options);
    if (r.choice.model == Model::inertial && r.choice.method == Method::closed_form) {
      if (options.integrator != "auto")
        throw ConfigError(options.integrator_origin.where, options.integrator_origin.key,
                          "= 'closed-form' cannot take a record with the inertial model: its damped oscillator starts "
                          "from rest, and a record restarts the motion with a velocity at each change of drag "
                          "(use cvode-bdf, or --model overdamped)");
      r.choice.integrator = auto_integrator_names.name(AutoIntegrator::cvode_bdf);
      r.choice.method = Method::adaptive;
      r.choice.reason +=
          "; under a record the inertial box restarts with a velocity, which the closed form does not take: cvode-bdf";
      // The rung's bound was the closed form's (0): CVODE's is its integration share.
      if (r.choice.rung) r.choice.bound = ode_error_bound(worst, s.h0, r.choice.integrator_options.rtol);
    }
  } else {
    r.choice = choose_model(scene, r.regime, p, s, options);
  }
  if (r.choice.model && r.choice.method == Method::fixed_step) {
    // Equal steps no longer than the requested one, landing on each output time (step_integrator.cpp).
    const double requested = requested_fixed_step(r.choice.integrator_options, s);
    const double interval = std::min(s.output_interval, s.t_end);
    const double n_sub = std::ceil(interval / requested - 1e-9);
    const double used = n_sub <= 1.0 ? interval : interval / n_sub;
    r.choice.fixed_step = used;
    const double asked = r.choice.integrator_options.fixed_step;
    if (asked > 0.0 && std::abs(used - asked) > 1e-9 * asked)
      r.notes.push_back("solver.fixed_step = " + fmt(asked) + " s was " +
                        (asked > interval ? "cut to the output interval " + fmt(used) + " s"
                                          : "shortened to " + fmt(used) + " s, to divide the output interval " +
                                                fmt(interval) + " s") +
                        ": " + r.choice.integrator + " steps land on every output time");
    if (r.choice.rung) {
      r.choice.bound.reset();
      r.choice.no_bound = r.choice.integrator + " at a fixed step of " + fmt(used, 3) +
                          " s: the ladder's bounds hold for an adaptive integrator at rtol (or a closed form), "
                          "not for a fixed step; measure its error with `liquefy chart work-precision`";
    }
  }

  if (r.regime == Regime::gel && scene.medium.saturated)
    r.notes.push_back(
        "G.E.L.: Gamma >= Gamma_GEL_im, the intruder slides too; the drag law is calibrated in the "
        "H.L. band, so this result is outside the calibrated range (the paper finds final depths of "
        "0.7-1 of isostatic, sometimes rising)");
  if (r.gamma > 1.0) r.notes.push_back("Gamma > 1: grains leave contact (ballistic jumps)");
  // C matters only where the intruder moves.
  if (r.choice.model)
    if (auto note = physics::drag_scale_note(scene.drag, in.shape)) r.notes.push_back(*note);

  const double v_inf = physics::isostatic_volume(in.shape, in.density, p.rho_eff);
  const double v0 = physics::immersed_volume(in.shape, r.h0);

  if (!r.choice.model) {
    // Rigid or dry: the intruder does not move; the answer is the thresholds.
    const double t_end = shaking.duration.value_or(0.0);
    auto& res = r.result;
    res.t = {0.0};
    if (t_end > 0.0) res.t.push_back(t_end);
    res.h.assign(res.t.size(), r.h0);
    res.v.assign(res.t.size(), 0.0);
    res.status = IntegrationStatus::reached_end;
    res.t_reached = t_end;
    r.chi.assign(res.t.size(), physics::normalized_emerged_volume(in.shape, v_inf, v0, r.h0));
    r.h_final = r.h0;
    r.t_end = t_end;
    r.stop_reason = "no integration: " + r.choice.reason;
    if (r.record) {
      r.record->mobility_min = *std::min_element(mobility->factor.begin(), mobility->factor.end());
      r.record->mobility_max = *std::max_element(mobility->factor.begin(), mobility->factor.end());
    }
    return r;
  }
  if (r.sinks_through)
    r.notes.push_back("rho_B > rho_eff: there is no isostatic equilibrium, the intruder sinks through the layer");
  if (p.h_eq && std::abs(in.density - p.rho_eff) <= physics::neutral_buoyancy_tolerance * p.rho_eff)
    r.notes.push_back("rho_B = rho_eff (within a relative " + fmt(physics::neutral_buoyancy_tolerance) +
                      "): neutral buoyancy, h_eq is the full height (fully immersed)");
  if (p.h_eq) {
    const double s_eq = physics::waterline_area_below(in.shape, *p.h_eq);
    const double s_max = physics::max_waterline_area(in.shape);
    if (s_eq < min_beta_fraction * s_max)
      r.notes.push_back("beta = S(h_eq) = " + fmt(s_eq) + " is below " + fmt(min_beta_fraction) +
                        " of the largest cross-section " + fmt(s_max) +
                        ": the waterline closes at h_eq and the drag alpha (proportional to beta) nearly vanishes; "
                        "beta is floored at " +
                        fmt(p.beta) + ", and the results are unreliable");
  }

  const SinkingProblem problem{*r.choice.model, p};
  auto integrator = make_integrator(r.choice.integrator, r.choice.integrator_options, options.integrator_origin.key);
  if (std::string why; !integrator->supports(problem, s, &why)) {
    // Under auto the closed form is only picked where it supports the schedule, and CVODE
    // solves every model but the linear one without equilibrium: the explicit choice is at fault.
    const std::string model = std::string(model_names.name(problem.model));
    if (options.integrator != "auto")
      throw ConfigError(options.integrator_origin.where, options.integrator_origin.key,
                        "= '" + options.integrator + "' cannot solve the " + model + " model of this scene: " + why);
    throw ConfigError(
        options.model_origin.where, options.model_origin.key,
        "= '" + options.model + "' cannot be solved for this scene (integrator " + r.choice.integrator + "): " + why);
  }
  if (mobility)
    integrate_record(*integrator, problem, s, *mobility, *r.record, r.result);
  else
    integrator->integrate(problem, s, r.result);
  r.integrated = true;

  r.chi.reserve(r.result.h.size());
  for (double h : r.result.h) r.chi.push_back(physics::normalized_emerged_volume(in.shape, v_inf, v0, h));
  r.h_final = r.result.h.back();
  r.settlement = r.h_final - r.h0;
  find_h_max(r.result, r.h_max, r.t_h_max);
  r.t_end = r.result.t_reached;
  r.stop_reason = stop_reason(r, scene, options);
  if (mobility && r.result.status == IntegrationStatus::reached_end)
    r.stop_reason = "the record ended at t = " + fmt(r.t_end) + " s";
  if (r.result.t_full_immersion && r.sinks_through)
    r.notes.push_back("fully immersed at t = " + fmt(*r.result.t_full_immersion) + " s");
  if (r.result.status == IntegrationStatus::time_cap) {
    std::string where;
    if (p.h_eq && *p.h_eq != r.h0)
      where = " (|h - h_eq| = " + fmt(std::abs(r.h_final - *p.h_eq) / std::abs(*p.h_eq - r.h0), 3) + " of |h0 - h_eq|)";
    r.notes.push_back("time cap: the intruder had not settled when the run stopped" + where +
                      "; h_final is not a final depth: raise solver.max_time_factor or give shaking.duration");
  }
  return r;
}

}  // namespace

physics::Scene drag_interval_scene(const physics::Scene& scene, double sign) {
  physics::Scene other = scene;
  const auto& d = scene.drag;
  other.drag.constant_se.reset();
  other.drag.constant_interval.reset();
  const double c = d.constant_interval ? (sign < 0.0 ? d.constant_interval->first : d.constant_interval->second)
                                       : d.constant + sign * drag_interval_se * d.constant_se.value_or(0.0);
  other.drag.constant = std::clamp(c, min_interval_drag_constant, 1e6);
  return other;
}

namespace {

SinkReport run_sink_with(const physics::Scene& scene, const SinkOptions& options, const physics::Mobility* mobility) {
  SinkReport r = run_sink_once(scene, options, mobility);
  const auto& se = scene.drag.constant_se;
  if (!scene.drag.uncertain() || !is_success(r.result.status)) return r;
  if (!r.choice.model || scene.drag.exact()) {
    // No motion (rigid, dry), or C exact: the interval is the value.
    r.settlement_low = r.settlement_high = r.settlement;
    return r;
  }
  double lo = r.settlement, hi = r.settlement;
  const double c = scene.drag.constant;
  for (const double sign : {-1.0, 1.0}) {
    const physics::Scene other = drag_interval_scene(scene, sign);
    SinkReport o;
    try {
      o = run_sink_once(other, options, mobility);
    } catch (const ConfigError&) {
      o.result.status = IntegrationStatus::failed;
    }
    if (!is_success(o.result.status)) {
      r.notes.push_back("settlement interval: the run at C = " + fmt(other.drag.constant) + " m failed (" +
                        std::string(status_names.name(o.result.status)) + "), no interval");
      return r;
    }
    lo = std::min(lo, o.settlement);
    hi = std::max(hi, o.settlement);
  }
  r.settlement_low = lo;
  r.settlement_high = hi;
  if (!scene.drag.constant_interval && c - drag_interval_se * *se < min_interval_drag_constant)
    r.notes.push_back("C - " + fmt(drag_interval_se) + " s.e. = " + fmt(c - drag_interval_se * *se) +
                      " m is not a drag constant: the interval's low end of C is taken at " +
                      fmt(min_interval_drag_constant) + " m");
  return r;
}

}  // namespace

SinkReport run_sink(const physics::Scene& scene, const SinkOptions& options) {
  return run_sink_with(scene, options, nullptr);
}

SinkReport run_sink(const physics::Scene& scene, const SinkOptions& options, const physics::Mobility& mobility) {
  return run_sink_with(scene, options, &mobility);
}

std::string SinkReport::brief() const {
  std::ostringstream os;
  os << physics::regime_names.name(regime) << ": h0 = " << fmt(h0) << " m -> h_final = " << fmt(h_final)
     << " m (settlement " << fmt(settlement) << " m) at t = " << fmt(t_end) << " s ["
     << (choice.model ? model_names.name(*choice.model) : "none") << ", " << choice.integrator << "]";
  return os.str();
}

std::string SinkReport::summary() const {
  std::ostringstream os;
  auto opt = [](const std::optional<double>& x, const char* unit) {
    return x ? fmt(*x) + " " + unit : std::string("none");
  };
  std::string h_eq_note = "  (isostatic: V_im = V rho_B / rho_eff)";
  if (!saturated)
    h_eq_note = "  (dry: no isostasy)";
  else if (!h_eq)
    h_eq_note = "  (rho_B > rho_eff: no equilibrium)";
  // eq. tdemi2 and its PGV-exponent generalization; the half-life is that of the linearized
  // approach, which the nonlinear models reach asymptotically near h_eq.
  const std::string law =
      pgv_exponent == 1.0 ? "C / PGV" : "(C/PGV) (PGV/pgv_reference)^(1-n), n = " + fmt(pgv_exponent);
  os << "regime       " << physics::regime_names.name(regime) << "  (Gamma = " << fmt(gamma, 4)
     << "; Gamma_HL = " << fmt(thresholds.gamma_hl, 4) << ", Gamma_GEL_im = " << fmt(thresholds.gamma_gel_immersed, 4)
     << ")\n";
  os << "shaking      PGA = " << fmt(pga, 4) << " m/s^2 (" << fmt(gamma, 4) << " g), PGV = " << fmt(pgv, 4) << " m/s\n";
  if (record)
    os << "record       " << record->source << ": law " << record->law << ", " << fmt(record->duration, 4)
       << " s at dt = " << fmt(record->dt) << " s; fluid (mobility > 0) for " << fmt(record->fluid_time, 4)
       << " s; mobility " << fmt(record->mobility_min, 3) << " .. " << fmt(record->mobility_max, 3)
       << " (alpha = alpha_0 / m), "
       << (integrated ? std::to_string(record->segments) + " stretches of constant drag"
                      : std::string("not integrated"))
       << "\n";
  os << "h0           " << fmt(h0) << " m\n";
  os << "h_eq         " << opt(h_eq, "m") << h_eq_note << "\n";
  os << "t_half       " << opt(t_half, "s") << (t_half ? "  (linearized, asymptotic half-life: " + law + ")" : "")
     << "\n";
  os << "h_final      " << fmt(h_final) << " m  (" << stop_reason << ")\n";
  os << "h_max        " << fmt(h_max) << " m at t = " << fmt(t_h_max) << " s  (deepest point; ";
  if (result.t_full_immersion)
    os << "fully immersed, h = H = " << fmt(height) << " m, at t = " << fmt(*result.t_full_immersion) << " s)\n";
  else
    os << "never fully immersed: H = " << fmt(height) << " m)\n";
  os << "settlement   " << fmt(settlement) << " m  (h_final - h0"
     << (settlement < 0.0 ? "; negative: uplift, the intruder rose" : "") << ")\n";
  if (settlement_low && settlement_high && drag_constant_interval)
    os << "interval     settlement " << fmt(*settlement_low) << " .. " << fmt(*settlement_high)
       << " m  (the smallest and largest at C = " << fmt(drag_constant_interval->first) << ", " << fmt(drag_constant)
       << " and " << fmt(drag_constant_interval->second) << " m: C's 95 % interval over seeds)\n";
  else if (settlement_low && settlement_high)
    os << "interval     settlement " << fmt(*settlement_low) << " .. " << fmt(*settlement_high) << " m  (C -+ "
       << fmt(drag_interval_se) << " s.e.: the smallest and largest at C - " << fmt(drag_interval_se)
       << " s.e., C, C + " << fmt(drag_interval_se) << " s.e.)\n";
  os << "drag         C = " << fmt(drag_constant) << " m";
  if (drag_constant_se) os << " +- " << fmt(*drag_constant_se) << " m (1 s.e.)";
  if (drag_constant_interval)
    os << " [" << fmt(drag_constant_interval->first) << ", " << fmt(drag_constant_interval->second)
       << "] m (95 % over seeds)";
  os << ", " << drag_source;
  if (drag_source == "default") os << " (the paper's: its 2D DEM, a 12 mm disc on 2 mm grains)";
  if (!drag_origin.empty()) os << " (" << drag_origin << ")";
  os << "\n";
  os << "model        " << (choice.model ? model_names.name(*choice.model) : "none") << ", integrator "
     << choice.integrator << ": " << choice.reason << "\n";
  if (choice.rung && !choice.no_bound.empty())
    os << "accuracy     no error bound: " << choice.no_bound << " (tolerance " << fmt(choice.tolerance)
       << " not checked)\n";
  else if (choice.rung)
    // Only the inertial ODE can exceed the tolerance: when rtol is at its floor (a motion D
    // too small against the depths for double precision), and then it is the best there is.
    os << "accuracy     error bound " << (choice.bound ? fmt(*choice.bound, 3) : "none")
       << (choice.bound && *choice.bound <= choice.tolerance ? " <= tolerance " : " > tolerance ")
       << fmt(choice.tolerance) << "  (E = max_t |h - h_inertial| / " << (h_eq ? "|h0 - h_eq|" : "H")
       << "; --explain: every rung)\n";
  if (integrated && result.t_settled && *result.t_settled == 0.0)
    os << "cost         already at equilibrium: no time steps\n";
  else if (integrated && choice.method == Method::closed_form)
    os << "cost         closed form: evaluated at " << result.t.size() << " points, no time steps\n";
  else if (integrated)
    os << "cost         " << result.stats.steps << " steps, " << result.stats.rhs_evals << " rhs, "
       << result.stats.jac_evals << " Jacobian evaluations\n";
  for (const auto& n : notes) os << "note         " << n << "\n";
  return os.str();
}

std::string SinkReport::explanation() const {
  if (choice.ladder.empty()) return "";
  std::ostringstream os;
  os << "ladder       tolerance " << fmt(choice.tolerance)
     << " on E = max_t |h(t) - h_inertial(t)| / D, D = " << (h_eq ? "|h0 - h_eq|" : "the intruder height")
     << "; rungs in order of cost, the first within it wins\n";
  for (const auto& v : choice.ladder) {
    const std::string name(rung_names.name(v.rung));
    const std::string verdict = v.accepted ? "accepted" : v.applies ? "rejected" : "n/a";
    const std::string bound = v.bound ? fmt(*v.bound, 3) : "-";
    os << "  " << name << std::string(18 - name.size(), ' ') << verdict << std::string(10 - verdict.size(), ' ')
       << "E <= " << bound << std::string(bound.size() < 11 ? 11 - bound.size() : 1, ' ') << v.why;
    if (v.bound && !v.accepted) os << " > " << fmt(choice.tolerance);
    os << "\n";
  }
  if (choice.rung && choice.rung != Rung::threshold_only)
    os << "  integration at rtol = " << fmt(choice.integrator_options.rtol)
       << ", atol = " << fmt(choice.integrator_options.atol) << " m\n";
  return os.str();
}

}  // namespace liquefy::sinking
