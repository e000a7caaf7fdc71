#include "run_model.hpp"

#include <algorithm>
#include <cmath>

#include "liquefy/core/error.hpp"
#include "liquefy/physics/drag.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/sinking/sink.hpp"

namespace liquefy::fit::detail {

sinking::SinkingParameters parameters_for(const ReferenceRun& run, const DragModel& d) {
  physics::Scene scene = run.scene;
  scene.drag.constant = d.constant;
  scene.drag.pgv_exponent = d.pgv_exponent;
  scene.drag.pgv_reference = d.pgv_reference;
  sinking::SinkingParameters p = sinking::make_parameters(scene);
  if (d.final_depth_factor != 1.0) {
    if (!p.h_eq)
      throw ConfigError(run.name, "final_depth_factor",
                        "needs an isostatic equilibrium (rho_B < rho_eff), the run has none");
    const double t_half = p.tau * ln2;
    const double height = physics::shape_height(p.shape);
    // Within the shape: V_im must lie strictly between 0 and V for an equilibrium to exist.
    const double h_target = std::clamp(d.final_depth_factor * *p.h_eq, 1e-9 * height, (1.0 - 1e-9) * height);
    p.rho_eff = p.mass / physics::immersed_volume(p.shape, h_target);
    p.h_eq = h_target;
    const double s_max = physics::max_waterline_area(p.shape);
    p.beta = std::max(physics::waterline_area_below(p.shape, h_target), sinking::min_beta_fraction * s_max);
    p.alpha = physics::drag_coefficient(p.beta, p.rho_eff, t_half);
    p.tau = p.alpha / (p.beta * p.g * p.rho_eff);
  }
  return p;
}

double time_scale(const DragModel& d, double pgv) {
  return d.constant / pgv * std::pow(pgv / d.pgv_reference, 1.0 - d.pgv_exponent);
}

namespace {

// Cubic Hermite on [a, b] from values and derivatives at both ends, at fraction s.
double hermite(double ya, double da, double yb, double db, double dt, double s) {
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * ya + (s3 - 2 * s2 + s) * dt * da + (-2 * s3 + 3 * s2) * yb + (s3 - s2) * dt * db;
}
double hermite_slope(double ya, double da, double yb, double db, double dt, double s) {
  const double s2 = s * s;
  return ((6 * s2 - 6 * s) * ya + (3 * s2 - 4 * s + 1) * dt * da + (-6 * s2 + 6 * s) * yb +
          (3 * s2 - 2 * s) * dt * db) /
         dt;
}

// The ODE parameters' motion with the factor: central differences of parameters_for, which is
// algebraic in the factor (immersed volume and waterline at factor x h_iso), so the step only
// needs to clear rounding: relative error ~1e-10.
ParameterMotion factor_motion(const ReferenceRun& run, const DragModel& d) {
  const double step = 1e-6 * std::max(d.final_depth_factor, 1e-3);
  DragModel up = d, down = d;
  up.final_depth_factor += step;
  down.final_depth_factor -= step;
  const auto a = parameters_for(run, up), b = parameters_for(run, down);
  const double hu = a.h_eq.value_or(0.0), hd = b.h_eq.value_or(0.0);
  return {(a.alpha - b.alpha) / (2 * step), (a.rho_eff - b.rho_eff) / (2 * step), (hu - hd) / (2 * step),
          (a.tau - b.tau) / (2 * step)};
}

}  // namespace

RunModel::RunModel(const ReferenceRun& run, sinking::Model model, const sinking::IntegratorOptions& integrator,
                   std::vector<double> times)
    : run_(&run), model_(model), integrator_(integrator), pgv_(run.scene.shaking->pgv()), times_(std::move(times)) {
  if (times_.size() != run.trajectory.t.size())
    throw ConfigError(run.name, "t_s", "needs one model time per time (internal: fit::model_times)");
  if (!rescaled() && times_ != run.trajectory.t)
    throw ConfigError(run.name, "model", "= inertial cannot take a time warp (a record law): overdamped or linear");
  const auto& in = run.scene.intruder;
  h0_ = in.initial_depth;
  v_inf_ = physics::isostatic_volume(in.shape, in.density, physics::effective_density(run.scene.medium));
  v0_ = physics::immersed_volume(in.shape, h0_);
  for (double t : run.trajectory.t)
    if (t > 0.0) positive_t_.push_back(t);
  if (!rescaled() && positive_t_.size() > 2u * static_cast<std::size_t>(inertial_grid_points)) {
    const double t_end = positive_t_.back();
    for (int j = 1; j <= inertial_grid_points; ++j) {
      const double u = static_cast<double>(j) / inertial_grid_points;
      grid_.push_back(t_end * u * u);
    }
    grid_.back() = t_end;
  }
}

std::vector<ParameterMotion> RunModel::motions(const DragModel& d, unsigned derivatives) const {
  const auto p = parameters_for(*run_, d);
  std::vector<ParameterMotion> m;
  // alpha and tau are proportional to t_half, which is proportional to C and varies with n as
  // (PGV / pgv_reference)^(1 - n).
  if (derivatives & d_constant) m.push_back({p.alpha / d.constant, 0.0, 0.0, p.tau / d.constant});
  if (derivatives & d_exponent) {
    const double l = -std::log(pgv_ / d.pgv_reference);
    m.push_back({p.alpha * l, 0.0, 0.0, p.tau * l});
  }
  if (derivatives & d_factor) m.push_back(factor_motion(*run_, d));
  return m;
}

void RunModel::solve(const sinking::SinkingProblem& problem, std::span<const double> times,
                     std::span<const ParameterMotion> m, Sensitivities& out, const DragModel& d) {
  try {
    solve_with_sensitivities(problem, h0_, times, m, integrator_.rtol, integrator_.max_steps, out);
  } catch (const NumericalError& e) {
    // Which run, at which C: the fit's message names both (as the registry's Evaluator does).
    throw NumericalError("cvodes", "solve", "failed", e.t_reached(),
                         std::string(e.what()) + " (run " + run_->name + ", C = " + fmt(d.constant) + " m)");
  }
}

void RunModel::solve_reference(const DragModel& d, bool with_factor, double t_end_needed) {
  // Room for t_half to shrink by 1.5 before the next solve; one that grows fourfold (the run
  // then covering less than a sixth of the span) re-solves too, or the grid would be coarse.
  ref_span_ = 1.5 * t_end_needed;
  ref_t_.resize(reference_points + 1);  // from tau = 0, at rest
  for (int j = 0; j <= reference_points; ++j) ref_t_[static_cast<std::size_t>(j)] = ref_span_ * j / reference_points;
  const sinking::SinkingProblem problem{model_, parameters_for(*run_, d)};
  const auto m = motions(d, with_factor ? d_factor : 0u);
  solve(problem, ref_t_, m, ref_, d);
  ++solves_;
  have_reference_ = true;
  ref_factor_ = d.final_depth_factor;
  ref_t_half_ = time_scale(d, pgv_);
  ref_has_factor_ = with_factor;
}

const Response& RunModel::at(const DragModel& d, unsigned derivatives) {
  const auto& t = run_->trajectory.t;
  const std::size_t nq = t.size();
  const auto& shape = run_->scene.intruder.shape;
  const double den = v_inf_ - v0_;
  const bool settled = std::abs(den) <= 1e-14 * physics::volume(shape);  // chi = 0 throughout
  out_.chi.assign(nq, 0.0);
  for (std::size_t k = 0; k < 3; ++k) {
    if (derivatives & (1u << k))
      out_.d[k].assign(nq, 0.0);
    else
      out_.d[k].clear();
  }
  auto chi_of = [&](double h) { return physics::normalized_emerged_volume(shape, v_inf_, v0_, h); };
  // d chi / dh = -S(h) / (V_im(inf) - V_im(h0)).
  auto dchi_dh = [&](double h) { return settled ? 0.0 : -physics::waterline_area(shape, h) / den; };

  if (rescaled()) {
    const double t_half = time_scale(d, pgv_);
    const bool want_factor = derivatives & d_factor;
    // The model's time: the run's, or under a record the law's warp of it (non-decreasing).
    const auto& tm = times_;
    const double t_end = tm.empty() ? 0.0 : tm.back();
    if (!(t_end > 0.0)) {
      // Never mobile (a record law that kept the medium rigid throughout): chi(h0) at rest,
      // and C, n and the factor change nothing.
      for (std::size_t q = 0; q < nq; ++q) out_.chi[q] = chi_of(h0_);
      return out_;
    }
    // The run's end in the reference's time: t t_ref / t_half.
    const double needed = have_reference_ ? t_end * ref_t_half_ / t_half : 0.0;
    if (!have_reference_ || ref_factor_ != d.final_depth_factor || (want_factor && !ref_has_factor_) ||
        needed > ref_span_ || needed < ref_span_ / 6.0)
      solve_reference(d, want_factor, t_end);
    const double ratio = ref_t_half_ / t_half;
    const double dt = ref_span_ / reference_points;
    const double l = std::log(pgv_ / d.pgv_reference);
    for (std::size_t q = 0; q < nq; ++q) {
      if (tm[q] <= 0.0) {
        out_.chi[q] = chi_of(h0_);
        continue;
      }
      const double tau = tm[q] * ratio;
      // Interval [tau_j, tau_j+1] of the reference grid.
      const double x = tau / dt;
      const auto j = static_cast<std::size_t>(std::clamp(std::floor(x), 0.0, reference_points - 1.0));
      const double s = std::clamp(x - static_cast<double>(j), 0.0, 1.0);
      const double ha = ref_.h[j], da = ref_.dh[j];
      const double hb = ref_.h[j + 1], db = ref_.dh[j + 1];
      const double h = hermite(ha, da, hb, db, dt, s);
      const double hdot_ref = hermite_slope(ha, da, hb, db, dt, s);  // dh/dtau
      out_.chi[q] = chi_of(h);
      const double g = dchi_dh(h);
      // chi(t) = X(t t_ref / t_half): d/dC = X'(tau) (-tau / C); d/dn = X'(tau) tau ln(PGV / pgv_ref).
      if (derivatives & d_constant) out_.d[0][q] = g * hdot_ref * (-tau / d.constant);
      if (derivatives & d_exponent) out_.d[1][q] = g * hdot_ref * tau * l;
      if (want_factor) {
        out_.d[2][q] = g * hermite(ref_.s[0][j], ref_.ds[0][j], ref_.s[0][j + 1], ref_.ds[0][j + 1], dt, s);
      }
    }
    return out_;
  }

  // Inertial: a solve at this point unless it is the last one asked.
  const bool same = have_last_ && d.constant == last_.constant && d.pgv_exponent == last_.pgv_exponent &&
                    d.pgv_reference == last_.pgv_reference && d.final_depth_factor == last_.final_depth_factor &&
                    (derivatives & ~last_derivatives_) == 0u;
  if (!same) {
    const sinking::SinkingProblem problem{model_, parameters_for(*run_, d)};
    solve(problem, grid_.empty() ? positive_t_ : grid_, motions(d, derivatives), direct_, d);
    ++solves_;
    have_last_ = true;
    last_ = d;
    last_derivatives_ = derivatives;
  }
  // direct_'s sensitivities are in the order C, n, factor of last_derivatives_.
  std::array<int, 3> column{-1, -1, -1};
  for (int k = 0, c = 0; k < 3; ++k)
    if (last_derivatives_ & (1u << k)) column[static_cast<std::size_t>(k)] = c++;
  std::size_t p = 0;
  for (std::size_t q = 0; q < nq; ++q) {
    if (t[q] <= 0.0) {
      out_.chi[q] = chi_of(h0_);
      continue;
    }
    if (grid_.empty()) {  // solved at the run's own times
      const double h = direct_.h[p];
      out_.chi[q] = chi_of(h);
      const double g = dchi_dh(h);
      for (std::size_t k = 0; k < 3; ++k)
        if (derivatives & (1u << k)) out_.d[k][q] = g * direct_.s[static_cast<std::size_t>(column[k])][p];
      ++p;
      continue;
    }
    // On the grid: [grid_[p - 1], grid_[p]] holds t (p = 0: from rest at t = 0, where h' and
    // the sensitivities and their slopes are 0).
    while (p + 1 < grid_.size() && grid_[p] < t[q]) ++p;
    const double a = p ? grid_[p - 1] : 0.0, b = grid_[p], dt = b - a;
    const double s = std::clamp((t[q] - a) / dt, 0.0, 1.0);
    const double ha = p ? direct_.h[p - 1] : h0_, da = p ? direct_.dh[p - 1] : 0.0;
    const double h = hermite(ha, da, direct_.h[p], direct_.dh[p], dt, s);
    out_.chi[q] = chi_of(h);
    const double g = dchi_dh(h);
    for (std::size_t k = 0; k < 3; ++k) {
      if (!(derivatives & (1u << k))) continue;
      const auto c = static_cast<std::size_t>(column[k]);
      const double sa = p ? direct_.s[c][p - 1] : 0.0, sda = p ? direct_.ds[c][p - 1] : 0.0;
      out_.d[k][q] = g * hermite(sa, sda, direct_.s[c][p], direct_.ds[c][p], dt, s);
    }
  }
  return out_;
}

}  // namespace liquefy::fit::detail
