// The error bounds of --model auto's ladder, derived below; SI units (m, s, kg, N).
// Notation: u(h) = g (m - rho_eff V_im(h)) / alpha, the overdamped velocity field (m/s);
// u'(h) = -g rho_eff S(h) / alpha <= 0 everywhere: the overdamped flow contracts, which
// both derivations use.
#include "liquefy/sinking/error_bounds.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "liquefy/core/units.hpp"

namespace liquefy::sinking {

double motion_scale(const SinkingParameters& p, double h0) {
  return p.h_eq ? std::abs(h0 - *p.h_eq) : physics::shape_height(p.shape);
}

double depth_scale(const SinkingParameters& p, double h0) {
  return std::max({physics::shape_height(p.shape), std::abs(h0), p.h_eq ? std::abs(*p.h_eq) : 0.0});
}

double ode_rtol(const SinkingParameters& p, double h0, double tolerance, double options_rtol) {
  const double d = motion_scale(p, h0);
  const double want = ode_error_share * tolerance * d / (ode_error_per_rtol * depth_scale(p, h0));
  return std::clamp(want, min_ode_rtol, std::max(options_rtol, min_ode_rtol));
}

double ode_error_bound(const SinkingParameters& p, double h0, double rtol) {
  const double d = motion_scale(p, h0);
  return d > 0.0 ? ode_error_per_rtol * rtol * depth_scale(p, h0) / d : 0.0;
}

double max_waterline_between(const physics::Shape& s, double a, double b) {
  const double lo = std::min(a, b), hi = std::max(a, b);
  double m = std::max(physics::waterline_area(s, lo), physics::waterline_area_below(s, hi));
  // Round shapes are widest at mid-height.
  if (s.kind != physics::ShapeKind::box && lo <= s.radius && s.radius <= hi) m = physics::max_waterline_area(s);
  return m;
}

// (a) Inertial eps x'' + x' = u(x), eps = m/alpha, from rest at h0; overdamped y' = u(y).
// Let w = x' - u(x), the departure from the slow manifold: eps w' = -w - eps u'(x) x',
// w(0) = -u(h0), so w(t) = -u(h0) e^{-t/eps} - integral_0^t e^{-(t-s)/eps} u'(x) x' ds.
// The error e = x - y obeys e' = (u(x) - u(y)) + w, and u decreasing makes the first term
// shrink |e|: |e(t)| <= integral_0^t |w| <= eps |u(h0)| + eps integral |u'(x)| |x'| ds.
// If x is monotone the last integral is the variation of u along x's path, |u(h0) - u(end)|
// <= |u(h0)| (u runs monotonically from u(h0) towards 0, or, sinking through, down to its
// fully immersed value, of the same sign). Hence
//     max_t |x - y| <= 2 eps |u(h0)| = 2 m |F(h0)| / alpha^2,   F the net force (N).
// (Linearized, the true lag is eps/tau |h0 - h_eq|: the bound is 2x sharp.) x is monotone
// sinking through (x' > 0 can never return to 0 while F > 0) and, with an equilibrium,
// when alpha^2 >= 4 m g rho_eff S on the path: x'/(x - h_eq) obeys a Riccati inequality whose
// lower root is real then, so x never crosses h_eq (the nonlinear twin of "no overshoot when
// c^2 >= 4 k"). Otherwise there is no bound.
double inertial_lag(const SinkingParameters& p, double h0) {
  const double d = motion_scale(p, h0);
  if (d == 0.0) return 0.0;
  if (p.h_eq && p.alpha * p.alpha < 4.0 * p.mass * p.g * p.rho_eff * max_waterline_between(p.shape, h0, *p.h_eq))
    return std::numeric_limits<double>::infinity();
  return 2.0 * p.mass * std::abs(net_force(p, h0)) / (p.alpha * p.alpha * d);
}

ErrorBound inertial_lag_bound(const SinkingParameters& p, double h0) {
  ErrorBound b;
  const double d = motion_scale(p, h0);
  if (d == 0.0) return {0.0, "at equilibrium: no motion"};
  b.value = inertial_lag(p, h0);
  if (!std::isfinite(b.value)) {
    const double k_max = p.g * p.rho_eff * max_waterline_between(p.shape, h0, *p.h_eq);
    b.why = "the inertial motion may overshoot h_eq (alpha^2 < 4 m g rho_eff max S = " +
            fmt(4.0 * p.mass * k_max / (p.alpha * p.alpha), 3) + " alpha^2): no lag bound";
    return b;
  }
  b.why =
      "inertial lag 2 (m/alpha) |h'(h0)| / D = " + fmt(b.value, 3) + " (m/alpha = " + fmt(p.mass / p.alpha, 3) + " s)";
  return b;
}

// (b) Linear z' = -(z - h_eq)/tau = u_lin(z), tau = alpha / (g rho_eff beta), beta = S(h_eq);
// overdamped y' = u(y). e = y - z: e' = -e/tau + r(y), r = u - u_lin
// = -(g rho_eff / alpha) G(h), G(h) = V_im(h) - V_im(h_eq) - beta (h - h_eq). So
// |e(t)| <= integral_0^t e^{-(t-s)/tau} |r(y(s))| ds <= tau max_path |r| = max_path |G| / beta,
// the path being [h0, h_eq], where y stays. G(h_eq) = G'(h_eq) = 0 and G' = S - beta, so
// |G| is largest at h0 or where S(h) = beta again: a sphere's and a disc's S is symmetric
// about the mid-height r, so that is the mirror depth 2 r - h_eq (a box's G is 0). Hence
//     max_t |y - z| / D <= max(|G(h0)|, |G(2r - h_eq)| if on the path) / (beta D)
//                       <= max |V_im''| D / (2 beta)  (Taylor).
// Requires beta = S(h_eq) itself (not the floor of make_parameters).
double linearization_error(const SinkingParameters& p, double h0) {
  if (!p.h_eq) return std::numeric_limits<double>::infinity();
  const double h_eq = *p.h_eq, d = std::abs(h0 - h_eq);
  if (d == 0.0) return 0.0;
  if (p.beta != physics::waterline_area_below(p.shape, h_eq)) return std::numeric_limits<double>::infinity();
  auto G = [&](double h) {
    return physics::immersed_volume(p.shape, h) - physics::immersed_volume(p.shape, h_eq) - p.beta * (h - h_eq);
  };
  double g = std::abs(G(h0));
  if (p.shape.kind != physics::ShapeKind::box) {
    const double mirror = 2.0 * p.shape.radius - h_eq;
    if ((mirror - h0) * (mirror - h_eq) < 0.0) g = std::max(g, std::abs(G(mirror)));
  }
  return g / (p.beta * d);
}

ErrorBound linearization_bound(const SinkingParameters& p, double h0) {
  ErrorBound b;
  if (!p.h_eq) return {b.value, "no equilibrium: nothing to linearize about"};
  const double h_eq = *p.h_eq, d = std::abs(h0 - h_eq);
  if (d == 0.0) return {0.0, "at equilibrium: no motion"};
  if (p.beta != physics::waterline_area_below(p.shape, h_eq))
    return {b.value, "beta is floored (the waterline closes at h_eq): the linearization breaks down"};
  b.value = linearization_error(p, h0);
  b.why = "curvature of V_im max_path |V_im(h) - V_im(h_eq) - beta (h - h_eq)| / (beta D) = " + fmt(b.value, 3);
  return b;
}

}  // namespace liquefy::sinking
