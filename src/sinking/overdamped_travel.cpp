// The overdamped travel time in closed form (sphere, box) or by a once-fitted Chebyshev series
// (disc), and its inverse by bracketed Newton steps; see overdamped_travel.hpp. SI units.
//
// Sphere. x = h / r, F = K r^3 p(x), K = pi rho_eff / 3, p(x) = x^3 - 3 x^2 + q with
// q = m / (K r^3) = 4 rho_B / rho_eff, so t = alpha / (g K r^2) * integral dx / p. With the
// equilibrium root e (0 < e < 2), p = (x - e)(x^2 + (e - 3) x + e (e - 3)): the other roots are
// x3,1 = ((3 - e) +- sqrt(3 (3 - e)(1 + e))) / 2, real and distinct from e except at e = 0 (x1 = e)
// and e = 2 (x3 = e). Write d1 = e - x1 > 0, d3 = x3 - e > 0, u = x - e. The residues of 1/p
// are A1 = 1 / (d1 (d1 + d3)) at x1, -1 / (d1 d3) at e and A3 = 1 / (d3 (d1 + d3)) at x3, summing
// to 0, so
//     integral dx / p = A1 ln |(u + d1) / u| + A3 ln |(u - d3) / u|,
// with no large residues left to cancel: near e = 2 (d3 -> 0, A3 ~ 1 / d3) the second log is
// log1p(d3 / |u|) on the way up to e, itself O(d3); near e = 0 the first is log1p(d1 / u) above e.
// d3 for e >= 1 is rationalized, 6 e (2 - e) / (sqrt(D) + 3 e - 3), and d1 = e (x3 + 3 - e) / x3
// by Vieta, so both keep their relative precision as they vanish.
//
// Disc. h = r (1 - cos(phi / 2)), V_im = r^2 (phi - sin phi) / 2, dh = r sin(phi / 2) dphi / 2:
// t = alpha / (g rho_eff r) * integral sin(phi / 2) / f(phi) dphi, f = Q - phi + sin phi,
// Q = 2 m / (rho_eff r^2). About the root phi_eq, with v = phi - phi_eq, m = (phi + phi_eq) / 2,
//     -f / v = 1 - cos(m) sinc(v / 2) = (1 - sinc(v / 2)) + 2 sinc(v / 2) sin^2(m / 2) > 0,
// a sum of two non-negative terms, so w = sin(phi / 2) (-v) / f is computed to rounding. The
// integrand is c / (phi_eq - phi) + R(phi), c = w(phi_eq) = 1 / (2 sin(phi_eq / 2)) and
// R = (c - w) / v smooth (the half-angle also removes V_im's square-root endpoint at h = 0),
// so t = scale (c s + integral R), R a Chebyshev series on the path.
//
// Inverse. s = ln(u0 / u): t(s) rises with slope dt/ds = scale w > 0, which tends to tau at
// h_eq; Newton from the linearized guess s = t / tau converges in a few steps, kept inside a
// bracket (for the sphere, from the extremes of dt/ds on the path: it is scale / ((u + d1)(d3 - u)),
// a concave denominator).
#include "liquefy/sinking/overdamped_travel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace liquefy::sinking {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// sum_{j < n} c_j T_j(y) by Clenshaw's recurrence.
double clenshaw(const double* c, int n, double y) {
  double b1 = 0.0, b2 = 0.0;
  for (int j = n - 1; j >= 1; --j) {
    const double b0 = 2.0 * y * b1 - b2 + c[j];
    b2 = b1;
    b1 = b0;
  }
  return y * b1 - b2 + c[0];
}

// 1 - sin(y) / y without cancellation for small y (series to y^10: relative error < 1e-15
// below 0.25, where the direct form would lose two digits).
double one_minus_sinc(double y) {
  const double y2 = y * y;
  if (std::abs(y) >= 0.25) return 1.0 - std::sin(y) / y;
  return y2 * (1.0 / 6 - y2 * (1.0 / 120 - y2 * (1.0 / 5040 - y2 * (1.0 / 362880 - y2 / 39916800.0))));
}

// The disc's w(phi) = sin(phi / 2) (phi_eq - phi) / f(phi), dimensionless, > 0 on (0, 2 pi).
double disc_w(double phi, double phi_eq) {
  const double v = phi - phi_eq, m = 0.5 * (phi + phi_eq);
  const double y = 0.5 * v;
  const double sinc = 1.0 - one_minus_sinc(y);
  const double sm = std::sin(0.5 * m);
  return std::sin(0.5 * phi) / (one_minus_sinc(y) + 2.0 * sinc * sm * sm);
}

// Accepts a Newton step that stays well inside (lo, hi): a polish, never a jump to another root.
double polish(double x, double step, double lo, double hi) {
  const double next = x - step;
  return std::abs(step) < 0.5 * std::min(x - lo, hi - x) ? next : x;
}

// The disc's angle phi of depth h: 2 atan2(sin, cos) of the half-angle, well conditioned at
// every depth (2 acos(1 - h / r) loses half the digits near h = 0 and h = 2 r).
double disc_angle(double h, double r) { return 2.0 * std::atan2(std::sqrt(std::max(0.0, h * (2.0 * r - h))), r - h); }

// Disc fits are tried at these sizes; the first whose tail is below the tolerance wins.
// h0 within this fraction of the height of h_eq is at rest (as exact_overdamped.cpp has it):
// the motion would be rounding.
constexpr double at_rest = 1e-14;

constexpr int fit_sizes[] = {16, 32, 64};
// The fit's error in the integral of R, against c (so, in s, the log's own unit): 1e-12 of
// it moves a depth by 1e-12 of its distance to h_eq.
constexpr double fit_tolerance = 1e-12;

}  // namespace

OverdampedTravel OverdampedTravel::make(const SinkingParameters& p, double h0) {
  OverdampedTravel t;
  if (!p.h_eq) return t;
  const double H = physics::shape_height(p.shape), heq = *p.h_eq;
  if (!(heq > 0.0 && heq < H) || !(h0 >= 0.0 && h0 <= H) || !(p.alpha > 0.0) || !(p.rho_eff > 0.0)) return t;
  t.h0_ = h0;
  t.r_ = p.shape.radius;
  const double r = t.r_;
  switch (p.shape.kind) {
    case physics::ShapeKind::box: {
      // F = rho_eff B L (h_eq - h): t = tau ln(u0 / u).
      t.tau_ = p.alpha / (p.g * p.rho_eff * p.shape.width * p.shape.length);
      t.h_eq_ = heq;
      t.u0_ = std::abs(h0 - heq) <= at_rest * H ? 0.0 : h0 - heq;
      t.kind_ = Kind::box;
      return t;
    }
    case physics::ShapeKind::sphere: {
      const double K = pi * p.rho_eff / 3.0;
      const double q = p.mass / (K * r * r * r);
      double e = heq / r;
      for (int i = 0; i < 3; ++i) {
        const double de = 3.0 * e * (e - 2.0);
        if (de == 0.0) break;
        e = polish(e, ((e - 3.0) * e * e + q) / de, 0.0, 2.0);
      }
      const double sd = std::sqrt(3.0 * (3.0 - e) * (1.0 + e));
      const double x3 = 0.5 * ((3.0 - e) + sd);
      t.d1_ = e * (x3 + 3.0 - e) / x3;
      t.d3_ = e < 1.0 ? 0.5 * ((3.0 - 3.0 * e) + sd) : 6.0 * e * (2.0 - e) / (sd + 3.0 * e - 3.0);
      if (!(t.d1_ > 0.0 && t.d3_ > 0.0)) return t;
      const double d13 = t.d1_ + t.d3_;
      t.a1_ = 1.0 / (t.d1_ * d13);
      t.a3_ = 1.0 / (t.d3_ * d13);
      t.scale_ = p.alpha / (p.g * K * r * r);
      t.tau_ = t.scale_ / (t.d1_ * t.d3_);
      t.h_eq_ = e * r;
      t.u0_ = std::abs(h0 - t.h_eq_) <= at_rest * H ? 0.0 : (h0 - t.h_eq_) / r;
      t.kind_ = Kind::sphere;
      if (t.u0_ != 0.0) {
        const double u = t.u0_;
        t.g1_0_ = u < 0.0 ? std::log((t.d1_ + u) / -u) : std::log1p(t.d1_ / u);
        t.g3_0_ = u < 0.0 ? std::log1p(t.d3_ / -u) : std::log((t.d3_ - u) / u);
        if (!std::isfinite(t.g1_0_) || !std::isfinite(t.g3_0_)) t.kind_ = Kind::none;
      }
      return t;
    }
    case physics::ShapeKind::disc: {
      const double Q = 2.0 * p.mass / (p.rho_eff * r * r);
      double phi = disc_angle(heq, r);
      for (int i = 0; i < 3; ++i) {
        const double df = std::cos(phi) - 1.0;
        if (df == 0.0) break;
        phi = polish(phi, (Q - phi + std::sin(phi)) / df, 0.0, 2.0 * pi);
      }
      t.phi_eq_ = phi;
      t.c_ = 0.5 / std::sin(0.5 * phi);
      t.scale_ = p.alpha / (p.g * p.rho_eff * r);
      t.tau_ = t.scale_ * t.c_;
      t.h_eq_ = r * (1.0 - std::cos(0.5 * phi));
      const double phi0 = disc_angle(h0, r);
      t.u0_ = phi0 - phi;
      if (std::abs(h0 - t.h_eq_) <= at_rest * H) {
        t.u0_ = 0.0;
        t.kind_ = Kind::disc;
        return t;
      }
      t.mid_ = 0.5 * (phi0 + phi);
      t.half_ = 0.5 * std::abs(phi0 - phi);
      for (const int n : fit_sizes) {
        double samples[max_terms];
        for (int k = 0; k < n; ++k) {
          const double x = t.mid_ + t.half_ * std::cos(pi * (k + 0.5) / n);
          const double v = x - phi;
          samples[k] = (t.c_ - disc_w(x, phi)) / v;
        }
        // a_j = 2/n sum_k R(y_k) T_j(y_k), T_j(y_k) = cos(pi j (k + 1/2) / n) by the three-term
        // recurrence (n^2 multiply-adds instead of n^2 cosines; stable on [-1, 1]).
        for (int j = 0; j < n; ++j) t.coef_[j] = 0.0;
        for (int k = 0; k < n; ++k) {
          const double y = std::cos(pi * (k + 0.5) / n);
          double tm = 1.0, tj = y;
          t.coef_[0] += samples[k];
          t.coef_[1] += samples[k] * y;
          for (int j = 2; j < n; ++j) {
            const double tn = 2.0 * y * tj - tm;
            t.coef_[j] += samples[k] * tn;
            tm = tj;
            tj = tn;
          }
        }
        for (int j = 0; j < n; ++j) t.coef_[j] *= 2.0 / n;
        const double tail = std::abs(t.coef_[n - 1]) + std::abs(t.coef_[n - 2]);
        if (!std::isfinite(tail)) return t;
        if (t.half_ * tail > fit_tolerance * t.c_) continue;
        // The integral's coefficients (in y = (phi - mid) / half; times half below), from the
        // unhalved a_0; then a_0 halved for evaluating the series itself.
        t.icoef_[0] = 0.0;
        for (int j = 1; j <= n; ++j) {
          const double prev = t.coef_[j - 1], next = j + 1 < n ? t.coef_[j + 1] : 0.0;
          t.icoef_[j] = (prev - next) / (2.0 * j);
        }
        t.coef_[0] *= 0.5;
        t.n_ = n;
        t.kind_ = Kind::disc;
        t.int0_ = clenshaw(t.icoef_, n + 1, (phi0 - t.mid_) / t.half_);
        return t;
      }
      return t;  // no convergence: the caller integrates by quadrature
    }
  }
  return t;
}

double OverdampedTravel::series_integral(double phi) const {
  const double y = std::clamp((phi - mid_) / half_, -1.0, 1.0);
  return half_ * (clenshaw(icoef_, n_ + 1, y) - int0_);
}

double OverdampedTravel::series_value(double phi) const {
  const double y = std::clamp((phi - mid_) / half_, -1.0, 1.0);
  return clenshaw(coef_, n_, y);
}

double OverdampedTravel::time_of_u(double u) const {
  // h_eq itself, or past it by rounding (the disc's angle): approached, never reached.
  if (u == 0.0 || (u > 0.0) != (u0_ > 0.0)) return inf;
  switch (kind_) {
    case Kind::sphere: {
      const double g1 = u < 0.0 ? std::log((d1_ + u) / -u) : std::log1p(d1_ / u);
      const double g3 = u < 0.0 ? std::log1p(d3_ / -u) : std::log((d3_ - u) / u);
      return scale_ * (a1_ * (g1 - g1_0_) + a3_ * (g3 - g3_0_));
    }
    case Kind::disc: return scale_ * (c_ * std::log(u0_ / u) + series_integral(phi_eq_ + u));
    case Kind::box: return tau_ * std::log(u0_ / u);
    case Kind::none: break;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

OverdampedTravel::Eval OverdampedTravel::eval(double s) const {
  ++evals_;
  const double u = u0_ * std::exp(-s);
  Eval e;
  switch (kind_) {
    case Kind::sphere: {
      // dt/ds = scale / Q(u), Q = (u + d1)(d3 - u); d2t/ds2 = scale u Q'(u) / Q^2 (du/ds = -u).
      const double Q = (u + d1_) * (d3_ - u);
      e.t = u == 0.0 ? inf : time_of_u(u);
      e.rate = scale_ / Q;
      e.curvature = e.rate * u * (d3_ - d1_ - 2.0 * u) / Q;
      return e;
    }
    case Kind::disc:
      e.t = u == 0.0 ? inf : scale_ * (c_ * s + series_integral(phi_eq_ + u));
      e.rate = scale_ * (c_ - u * series_value(phi_eq_ + u));
      return e;
    default: e.t = tau_ * s, e.rate = tau_; return e;
  }
}

double OverdampedTravel::time_to(double h) const {
  if (u0_ == 0.0 || h == h0_) return 0.0;
  ++evals_;
  switch (kind_) {
    case Kind::sphere: return time_of_u((h - h_eq_) / r_);
    case Kind::disc: {
      return time_of_u(disc_angle(h, r_) - phi_eq_);
    }
    case Kind::box: return time_of_u(h - h_eq_);
    case Kind::none: break;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

double OverdampedTravel::depth_at(double t) const {
  if (u0_ == 0.0 || !(t > 0.0)) return h0_;
  double lo = 0.0, hi = inf;
  if (kind_ == Kind::box) {
    lo = hi = t / tau_;
  } else if (kind_ == Kind::sphere) {
    // dt/ds = scale / qq(u), qq concave: its extremes on [u0, 0] bound s = t / (dt/ds).
    auto qq = [&](double u) { return (u + d1_) * (d3_ - u); };
    const double vertex = 0.5 * (d3_ - d1_);
    const double q_min = std::min(qq(u0_), qq(0.0));
    double q_max = std::max(qq(u0_), qq(0.0));
    if ((vertex - u0_) * vertex < 0.0) q_max = qq(vertex);
    lo = t * q_min / scale_ * (1.0 - 1e-12);
    hi = t * q_max / scale_ * (1.0 + 1e-12);
  }
  // Halley's step where the curvature is known (sphere: cubic convergence, about three
  // evaluations from the linearized guess), Newton's elsewhere; bisection if a step leaves
  // the bracket.
  // Past about 745 tau the remaining distance exp(-s) underflows: at h_eq.
  if (u0_ * std::exp(-lo) == 0.0) return h_eq_;
  double s = std::clamp(t / tau_, lo, hi);
  for (int it = 0; it < 60 && lo < hi; ++it) {
    const Eval e = eval(s);
    const double f = e.t - t;
    if (f == 0.0) break;
    (f < 0.0 ? lo : hi) = s;
    const double newton = f / e.rate, halley = 1.0 - 0.5 * newton * e.curvature / e.rate;
    const bool cubic = e.curvature != 0.0 && halley > 0.5 && halley < 2.0;
    double next = s - (cubic ? newton / halley : newton);
    bool bisected = false;
    if (!(next > lo && next < hi)) next = std::isfinite(hi) ? 0.5 * (lo + hi) : 2.0 * std::max(s, 1.0), bisected = true;
    // t(s) is smooth on the scale of s = 1 (its derivatives over t' are O(1), near the double
    // roots too), so a step of eps leaves an error of about eps^3 (Halley) or eps^2 (Newton):
    // below 1e-18 past steps of 1e-6 and 1e-9.
    const double step = std::abs(next - s), scale = std::max(1.0, next);
    const bool done = step <= 4e-16 * scale || (!bisected && step <= (cubic ? 1e-6 : 1e-9) * scale);
    s = next;
    if (done) break;
  }
  const double u = u0_ * std::exp(-s);
  switch (kind_) {
    case Kind::sphere: return h_eq_ + r_ * u;
    case Kind::disc: {
      // h - h_eq = r (cos(phi_eq / 2) - cos(phi / 2)) = 2 r sin(m / 2) sin(v / 4), to rounding near h_eq.
      const double m = phi_eq_ + 0.5 * u;
      return h_eq_ + 2.0 * r_ * std::sin(0.5 * m) * std::sin(0.25 * u);
    }
    default: return h_eq_ + u;
  }
}

}  // namespace liquefy::sinking
