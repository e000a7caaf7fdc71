#include "liquefy/sinking/exact_overdamped.hpp"
#include "liquefy/sinking/events.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "liquefy/core/error.hpp"
#include "liquefy/core/root_find.hpp"
#include "liquefy/sinking/overdamped_travel.hpp"

namespace liquefy::sinking {
namespace {

// F(h) = m - rho_eff V_im(h), kg: the net downward force over g.
double mass_excess(const SinkingParameters& p, double h) {
  return p.mass - p.rho_eff * physics::immersed_volume(p.shape, h);
}

// The root of F near h_eq: p.h_eq is a root to Brent's tolerance; the singular part of 1/F
// must be subtracted at F's own root, or a pole of tiny residue is left in the remainder.
double exact_root(const SinkingParameters& p) {
  const double heq = *p.h_eq, H = physics::shape_height(p.shape);
  const double d = 1e-9 * H;
  const double lo = std::max(0.0, heq - d), hi = std::min(H, heq + d);
  if (hi <= lo || (mass_excess(p, lo) < 0.0) == (mass_excess(p, hi) < 0.0)) return heq;
  return find_root([&](double h) { return mass_excess(p, h); }, lo, hi, 0.0, 1e-15);
}

struct Integrand {
  const SinkingParameters* p;
  double root = 0.0;  // m, h_eq (F's root)
  double k = 0.0;     // kg/m, -dF/dh at the root = rho_eff S(h_eq); 0: nothing subtracted
  long* evals;
};

// 1/F minus its pole k^-1 / (root - h): smooth across the root. GSL's qags (C) calls it, so
// nothing may unwind out of it: it is arithmetic only, and noexcept keeps it so.
double remainder(double h, void* data) noexcept {
  const auto* in = static_cast<const Integrand*>(data);
  ++*in->evals;
  const double f = 1.0 / mass_excess(*in->p, h);
  return in->k > 0.0 ? f - 1.0 / (in->k * (in->root - h)) : f;
}

struct WorkspaceFree {
  void operator()(gsl_integration_workspace* w) const { gsl_integration_workspace_free(w); }
};

// integral_a^b dh / F(h) (s^0 m / kg); a and b on one side of the root.
double inverse_force_integral(const SinkingProblem& problem, double a, double b, long* evals) {
  const auto& p = problem.p;
  const double H = physics::shape_height(p.shape);
  if (a == b) return 0.0;
  // Past full immersion V_im = V: F is constant.
  double total = 0.0;
  auto inside = [&](double x) { return std::clamp(x, 0.0, H); };
  const double a_in = inside(a), b_in = inside(b);
  const double f_full = p.mass - p.rho_eff * physics::volume(p.shape);
  total += ((b - b_in) - (a - a_in)) / (b > H || a > H ? f_full : mass_excess(p, 0.0));
  if (a_in == b_in) return total;
  if (p.shape.kind == physics::ShapeKind::box) {
    // F = m - rho_eff B L h: integral = -ln(F(b) / F(a)) / (rho_eff B L).
    const double k = p.rho_eff * p.shape.width * p.shape.length;
    return total - std::log(mass_excess(p, b_in) / mass_excess(p, a_in)) / k;
  }
  Integrand in{&p, 0.0, 0.0, evals};
  if (p.h_eq) {
    in.root = exact_root(p);
    in.k = p.rho_eff * physics::waterline_area(p.shape, in.root);
    if (in.k > 0.0) total += std::log((in.root - a_in) / (in.root - b_in)) / in.k;
  }
  std::unique_ptr<gsl_integration_workspace, WorkspaceFree> w(gsl_integration_workspace_alloc(200));
  if (!w) throw NumericalError("gsl qags", "gsl_integration_workspace_alloc", "NULL", std::string());
  gsl_function f{&remainder, &in};
  double result = 0.0, abserr = 0.0;
  // qags: the disc's S(h) has a square-root endpoint singularity at h = 0 (and so the
  // remainder's derivative), which its extrapolation handles.
  // An error e in this integral moves the h solved for by about |F| e (dh/dt = g F / alpha,
  // dt = alpha e / g), so it is wanted to 1e-13 H / max |F| in absolute terms. Near the
  // root the remainder is a small difference of large terms whose rounding alone would stop
  // a relative test, while the depth it gives is exact to rounding.
  const double H_over_f = H / std::max(std::abs(mass_excess(p, a_in)), std::abs(mass_excess(p, b_in)));
  const int st = gsl_integration_qags(&f, a_in, b_in, 1e-13 * H_over_f, 1e-13, 200, w.get(), &result, &abserr);
  // Rounding may stop qags short of that but well inside what a reference needs.
  if (st != GSL_SUCCESS && !(st == GSL_EROUND && abserr <= 1e-10 * H_over_f))
    throw NumericalError("gsl qags", "gsl_integration_qags", gsl_strerror(st),
                         "integral of 1 / F over [" + fmt(a_in) + ", " + fmt(b_in) + "] m");
  return total + result;
}

// s, the time from depth a to depth b; the linear model h' = (h_eq - h) / tau separates too.
double travel_time(const SinkingProblem& problem, double a, double b, long* evals) {
  const auto& p = problem.p;
  if (problem.model == Model::linear) return p.tau * std::log((*p.h_eq - a) / (*p.h_eq - b));
  return p.alpha / p.g * inverse_force_integral(problem, a, b, evals);
}

}  // namespace

double overdamped_travel_time(const SinkingProblem& problem, double a, double b) {
  long evals = 0;
  return travel_time(problem, a, b, &evals);
}

bool ExactOverdampedIntegrator::supports(const SinkingProblem& problem, const Schedule& schedule,
                                         std::string* why) const {
  auto fail = [&](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  const auto& p = problem.p;
  if (problem.model == Model::inertial)
    return fail("exact-overdamped solves the first-order (overdamped, linear) models only");
  if (problem.model == Model::linear && !p.h_eq)
    return fail("the linear model needs an isostatic equilibrium (rho_B < rho_eff)");
  if (problem.model == Model::linear) return true;
  if (p.h_eq && physics::waterline_area_below(p.shape, *p.h_eq) <= 0.0)
    return fail("the waterline closes at h_eq (S(h_eq) = 0): t(h) is not a logarithm there");
  if (p.h_eq && schedule.h0 > physics::shape_height(p.shape) && *p.h_eq >= physics::shape_height(p.shape))
    return fail("it starts past full immersion with h_eq at the top: F = 0 there, no motion to integrate");
  return true;
}

void ExactOverdampedIntegrator::integrate(const SinkingProblem& problem, const Schedule& schedule,
                                          IntegrationResult& out) {
  begin(problem, schedule, out);
  const auto& p = problem.p;
  const double H = physics::shape_height(p.shape);
  const double h0 = schedule.h0;
  long evals = 0;
  // The closed form (sphere, box) or the disc's fitted series where they answer; GSL
  // quadrature and Brent elsewhere (no equilibrium, a closed waterline, a disc within about
  // 1 % of neutral or of zero density).
  const OverdampedTravel fast = problem.model == Model::overdamped ? OverdampedTravel::make(p, h0) : OverdampedTravel{};
  auto travel = [&](double a, double b) {
    return fast.ok() ? fast.time_to(b) - fast.time_to(a) : travel_time(problem, a, b, &evals);
  };
  auto speed = [&](double h) {  // m/s, h'(h); sized for any model, though only first-order ones come here
    double y[2] = {h, 0.0}, dy[2] = {0.0, 0.0};
    rhs(problem, y, dy);
    return dy[0];
  };

  // Where the path ends: h_eq (approached, never reached), or nowhere (sinking through).
  const double inf = std::numeric_limits<double>::infinity();
  const double limit =
      fast.ok() ? fast.h_end()
      : p.h_eq  ? (p.shape.kind == physics::ShapeKind::box || problem.model == Model::linear ? *p.h_eq : exact_root(p))
                : inf;
  const double dir = p.h_eq ? (limit >= h0 ? 1.0 : -1.0) : 1.0;
  const ScheduleEvents events(problem, schedule);
  const bool at_rest = events.at_rest();

  try {
    const PathStop stop = stop_on_path(events, schedule, limit, dir, [&](double h) { return travel(h0, h); });
    const double t_stop = stop.t, h_stop = stop.h;
    out.status = schedule.t_end_is_cap ? IntegrationStatus::time_cap : IntegrationStatus::reached_end;
    out.t_full_immersion = stop.t_full_immersion;
    if (stop.event) events.mark(*stop.event, t_stop, out);

    // h(t) by Brent on t(h) = t, marching from the previous point: the speed |h'| falls
    // along the path (|F| shrinks towards h_eq, and is constant past full immersion), so
    // h lies between h_prev and h_prev + h'(h_prev) dt.
    double t_prev = 0.0, h_prev = h0;
    auto depth_at = [&](double t) {
      if (at_rest) return h0;
      if (fast.ok()) return fast.depth_at(t);
      const double dt = t - t_prev;
      double hi = h_prev + speed(h_prev) * dt * (1.0 + 1e-9) + dir * 1e-15 * H;
      // Clamped just short of the root, where t(h) is infinite.
      const double cap = limit - dir * 1e-15 * std::max(H, std::abs(limit));
      if (dir * (hi - cap) > 0.0) hi = cap;
      auto g = [&](double h) { return travel(h_prev, h) - dt; };
      if (g(hi) <= 0.0) return hi;  // at h_eq to rounding
      return find_root(g, h_prev, hi, 1e-15 * H, 1e-15);
    };
    auto record = [&](double t, double h) {
      out.t.push_back(t);
      out.h.push_back(h);
      out.v.push_back(speed(h));
      ++out.stats.steps;
      t_prev = t, h_prev = h;
    };
    record(0.0, h0);
    --out.stats.steps;  // the initial point is not solved for
    const double dt_out = schedule.output_interval;
    for (long k = 1; static_cast<double>(k) * dt_out < t_stop * (1.0 - 1e-12); ++k) {
      const double t = static_cast<double>(k) * dt_out;
      record(t, depth_at(t));
    }
    if (t_stop > 0.0) record(t_stop, std::isnan(h_stop) ? depth_at(t_stop) : h_stop);
    out.t_reached = t_stop;
  } catch (const NumericalError& e) {
    out.status = IntegrationStatus::failed;
    out.message = std::string("exact-overdamped: ") + e.what();
    out.t_reached = out.t.empty() ? 0.0 : out.t.back();
    if (out.t.empty()) out.t = {0.0}, out.h = {h0}, out.v = {speed(h0)};
  }
  out.stats.rhs_evals = evals + (fast.ok() ? fast.evaluations() : 0);
}

}  // namespace liquefy::sinking
