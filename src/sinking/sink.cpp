#include "liquefy/sinking/sink.hpp"

#include <cmath>
#include <sstream>

#include "liquefy/core/error.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/sinking/closed_form.hpp"

namespace liquefy::sinking {

using physics::Regime;

std::vector<std::string> SinkOptions::problems() const {
  std::vector<std::string> out = integrator_options.problems();
  if (model != "auto" && !model_names.parse(model))
    out.push_back("model = '" + model + "' is not a model: one of auto | " + model_names.choices());
  if (integrator != "auto" && !find_integrator(integrator)) {
    std::string names = "auto";
    for (const auto& e : integrator_registry()) names += " | " + std::string(e.name);
    out.push_back("integrator = '" + integrator + "' is not an integrator: one of " + names);
  }
  if (!(settle_tolerance > 0.0 && settle_tolerance < 1.0))
    out.push_back("settle_tolerance = " + fmt(settle_tolerance) + " violates 0 < settle_tolerance < 1");
  if (output_points < 2) out.push_back("output_points = " + std::to_string(output_points) + " violates output_points >= 2");
  if (!(max_time_factor >= 1.0)) out.push_back("max_time_factor = " + fmt(max_time_factor) + " violates max_time_factor >= 1");
  return out;
}

SinkingParameters make_parameters(const physics::Scene& scene) {
  const auto& in = scene.intruder;
  SinkingParameters p;
  p.shape = in.shape;
  p.volume = physics::volume(in.shape);
  p.mass = in.density * p.volume;
  p.rho_eff = physics::effective_density(scene.medium);
  p.g = standard_gravity;
  // A dry medium has no fluid to float in: no isostasy.
  if (scene.medium.saturated) p.h_eq = physics::isostatic_depth(in.shape, in.density, p.rho_eff);
  p.beta = p.h_eq ? physics::waterline_area(in.shape, *p.h_eq) : physics::max_waterline_area(in.shape);
  const double pgv = scene.shaking ? scene.shaking->pgv() : 0.0;
  const double t_half = pgv > 0.0 ? physics::half_life(scene.drag, pgv) : 0.0;
  p.alpha = physics::drag_coefficient(p.beta, p.rho_eff, t_half);
  p.tau = t_half / ln2;  // = alpha / (beta g rho_eff)
  return p;
}

ModelChoice choose_model(const physics::Scene& scene, Regime regime, const SinkingParameters& p,
                         const SinkOptions& options) {
  ModelChoice c;
  if (!scene.medium.saturated) {
    c.integrator = "none";
    c.reason = "dry medium: no buoyancy carries the grains, there is no H.L. band and no sinking";
    return c;
  }
  if (regime == Regime::rigid) {
    c.integrator = "none";
    c.reason = "rigid: Gamma < Gamma_HL, no contact slides, the intruder stays at h0";
    return c;
  }
  const double t_half = p.tau * ln2;
  const double inertial_ratio = p.mass / p.alpha / t_half;
  if (options.model != "auto") {
    c.model = *model_names.parse(options.model);
    c.reason = "model '" + options.model + "' requested";
  } else if (inertial_ratio < 0.01) {
    c.model = Model::overdamped;
    c.reason = "inertial time m/alpha = " + fmt(100.0 * inertial_ratio, 3) +
               " % of t_half < 1 %: inertia is negligible";
  } else {
    c.model = Model::inertial;
    c.reason = "inertial time m/alpha = " + fmt(100.0 * inertial_ratio, 3) +
               " % of t_half >= 1 %: inertia matters";
  }
  if (options.integrator != "auto") {
    c.integrator = options.integrator;
    c.reason += "; integrator '" + options.integrator + "' requested";
  } else if (*c.model == Model::linear || closed_form_is_exact({*c.model, p})) {
    c.integrator = "closed-form";
    c.reason += *c.model == Model::linear ? "; the linear model has a closed form"
                                          : "; the box footing's V_im is linear: the closed form is exact";
  } else {
    c.integrator = "cvode-bdf";
  }
  return c;
}

namespace {

std::string stop_reason(const SinkReport& r, const physics::Scene& scene, const SinkOptions& o) {
  const auto& res = r.result;
  switch (res.status) {
    case IntegrationStatus::settled:
      return "settled (|h - h_eq| and tau |v| <= " + fmt(o.settle_tolerance) + " |h0 - h_eq|) at t = " +
             fmt(res.t_reached) + " s";
    case IntegrationStatus::reached_bottom:
      return "reached the layer bottom (" + fmt(*scene.medium.layer_thickness) + " m) at t = " +
             fmt(res.t_reached) + " s";
    case IntegrationStatus::fully_immersed:
      return "fully immersed at t = " + fmt(res.t_reached) +
             " s; the scene gives no medium.layer_thickness, so it would keep sinking";
    case IntegrationStatus::reached_end:
      if (scene.shaking->duration) return "shaking stopped at t = " + fmt(*scene.shaking->duration) + " s";
      return "not settled by the time cap t = " + fmt(res.t_reached) + " s (" +
             fmt(o.max_time_factor) + " drag half-lives)";
    case IntegrationStatus::step_limit:
    case IntegrationStatus::failed: return res.message;
  }
  return "";
}

}  // namespace

SinkReport run_sink(const physics::Scene& scene, const SinkOptions& options) {
  if (!scene.shaking)
    throw ConfigError("", "shaking", "is required by sink: add a [shaking] table with amplitude (m) and frequency (Hz)");
  if (auto problems = options.problems(); !problems.empty()) {
    std::vector<ConfigProblem> ps;
    for (auto& m : problems) ps.push_back({"", "solver.", std::move(m)});
    throw ConfigError(std::move(ps));
  }
  const auto& shaking = *scene.shaking;
  const auto& in = scene.intruder;
  SinkReport r;
  r.thresholds = physics::compute_thresholds(scene.medium, in.shape, in.density, in.initial_depth);
  r.gamma = shaking.gamma();
  r.pga = shaking.pga();
  r.pgv = shaking.pgv();
  r.regime = physics::classify(r.gamma, r.thresholds);
  r.h0 = in.initial_depth;

  const SinkingParameters p = make_parameters(scene);
  r.h_eq = p.h_eq;
  r.drag_t_half = p.tau * ln2;
  if (p.h_eq) r.t_half = r.drag_t_half;
  r.alpha = p.alpha;
  r.beta = p.beta;
  r.inertial_time = p.mass / p.alpha;
  r.sinks_through = scene.medium.saturated && !p.h_eq;
  r.choice = choose_model(scene, r.regime, p, options);

  if (r.regime == Regime::gel && scene.medium.saturated)
    r.notes.push_back("G.E.L.: Gamma >= Gamma_GEL_im, the intruder slides too; the drag law is calibrated in the "
                      "H.L. band, so this result is outside the calibrated range (the paper finds final depths of "
                      "0.7-1 of isostatic, sometimes rising)");
  if (r.gamma > 1.0) r.notes.push_back("Gamma > 1: grains leave contact (ballistic jumps)");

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
    return r;
  }
  if (r.sinks_through)
    r.notes.push_back("rho_B >= rho_eff: there is no isostatic equilibrium, the intruder sinks through the layer");

  const double height = physics::shape_height(in.shape);
  Schedule s;
  s.h0 = r.h0;
  const auto& duration = shaking.duration;
  s.t_end = duration ? *duration : options.max_time_factor * r.drag_t_half;
  if (!duration && p.h_eq) s.settle_tolerance = options.settle_tolerance;
  s.bottom_depth = scene.medium.layer_thickness;
  s.stop_at_full_immersion = !duration && !p.h_eq && !s.bottom_depth;
  // Expected span, for the output spacing only: the duration, the linearized settling
  // time, or the time to cross the remaining height at the initial overdamped speed.
  double span = 10.0 * r.drag_t_half;
  if (duration) span = *duration;
  else if (p.h_eq) span = p.tau * std::log(1.0 / options.settle_tolerance);
  else if (const double f0 = net_force(p, s.h0); f0 > 0.0 && s.h0 < height) span = (height - s.h0) * p.alpha / f0;
  s.output_interval = std::min(span, s.t_end) / (options.output_points - 1);

  const SinkingProblem problem{*r.choice.model, p};
  auto integrator = make_integrator(r.choice.integrator, options.integrator_options);
  if (std::string why; !integrator->supports(problem, s, &why))
    throw ConfigError("", "--integrator " + r.choice.integrator,
                      "cannot solve the " + std::string(model_names.name(problem.model)) + " model of this scene: " + why);
  integrator->integrate(problem, s, r.result);
  r.integrated = true;

  r.chi.reserve(r.result.h.size());
  for (double h : r.result.h) r.chi.push_back(physics::normalized_emerged_volume(in.shape, v_inf, v0, h));
  r.h_final = r.result.h.back();
  r.settlement = r.h_final - r.h0;
  r.t_end = r.result.t_reached;
  r.stop_reason = stop_reason(r, scene, options);
  if (r.result.t_full_immersion && r.sinks_through)
    r.notes.push_back("fully immersed at t = " + fmt(*r.result.t_full_immersion) + " s");
  return r;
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
  os << "regime       " << physics::regime_names.name(regime) << "  (Gamma = " << fmt(gamma, 4)
     << "; Gamma_HL = " << fmt(thresholds.gamma_hl, 4) << ", Gamma_GEL_im = "
     << fmt(thresholds.gamma_gel_immersed, 4) << ")\n";
  os << "shaking      PGA = " << fmt(pga, 4) << " m/s^2 (" << fmt(gamma, 4) << " g), PGV = " << fmt(pgv, 4)
     << " m/s\n";
  os << "h0           " << fmt(h0) << " m\n";
  os << "h_eq         " << opt(h_eq, "m") << (h_eq ? "  (isostatic: V_im = V rho_B / rho_eff)" : "  (rho_B >= rho_eff: no equilibrium)") << "\n";
  os << "t_half       " << opt(t_half, "s") << (t_half ? "  (C / PGV^n)" : "") << "\n";
  os << "h_final      " << fmt(h_final) << " m  (" << stop_reason << ")\n";
  os << "settlement   " << fmt(settlement) << " m  (h_final - h0)\n";
  os << "model        " << (choice.model ? model_names.name(*choice.model) : "none") << ", integrator "
     << choice.integrator << ": " << choice.reason << "\n";
  if (integrated && result.stats.steps == 0)
    os << "cost         closed form: evaluated at " << result.t.size() << " points, no time steps\n";
  else if (integrated)
    os << "cost         " << result.stats.steps << " steps, " << result.stats.rhs_evals << " rhs, "
       << result.stats.jac_evals << " Jacobian evaluations\n";
  for (const auto& n : notes) os << "note         " << n << "\n";
  return os.str();
}

}  // namespace liquefy::sinking
