// The overdamped model's travel time t(h) = alpha / g * integral_{h0}^{h} dh' / F(h'),
// F = rho_B V - rho_eff V_im (kg), and its inverse h(t), without quadrature per point: for
// sink --batch (one per row, allocation-free) and the exact-overdamped integrator.
//  - sphere: F = (pi rho_eff / 3) r^3 p(h / r), p(x) = x^3 - 3 x^2 + q, a cubic whose real
//    root e = h_eq / r is known; deflated by it, the other two roots are exact
//    (x = ((3 - e) +- sqrt(3 (3 - e)(1 + e))) / 2, no cancellation near the double roots
//    e -> 0 and e -> 2), and 1/p in partial fractions integrates to logarithms, arranged so
//    that no two large terms cancel (derivation in overdamped_travel.cpp);
//  - disc: in the angle phi (h = r (1 - cos(phi / 2)), V_im = r^2 (phi - sin phi) / 2) the
//    integrand is smooth; what is left of it after its pole at h_eq is subtracted is fitted
//    once per problem by a Chebyshev series on the path, whose integral is exact;
//  - box: F is linear, t(h) a logarithm.
// h(t) is a bracketed Newton iteration in s = ln(|h0 - h_eq| / |h - h_eq|), in which t(s) is
// smooth and nearly linear (slope tau at h_eq); depths near h_eq keep their relative precision.
// Only with an equilibrium strictly inside the shape with an open waterline (S(h_eq) > 0);
// elsewhere, or where the disc's series does not converge (rho_B within about 1 % of 0 or of
// rho_eff), ok() is false and the caller integrates by quadrature or ODE. SI units.
#pragma once

#include "liquefy/sinking/model.hpp"

namespace liquefy::sinking {

class OverdampedTravel {
 public:
  // The travel time of the overdamped model of `p` from depth h0 (m, 0 <= h0 <= H).
  static OverdampedTravel make(const SinkingParameters& p, double h0);

  // Whether the closed form (or the disc's series) answers; if not, nothing else may be called.
  [[nodiscard]] bool ok() const { return kind_ != Kind::none; }
  [[nodiscard]] double h0() const { return h0_; }
  // m, the equilibrium the path tends to (h_eq polished to F's own root).
  [[nodiscard]] double h_end() const { return h_eq_; }
  // s, from h0 to depth h, which must lie on the path from h0 towards h_eq (h_eq itself: inf).
  [[nodiscard]] double time_to(double h) const;
  // m, the depth at time t >= 0 s (h0 at rest, h_eq once exp(-t / tau) underflows).
  [[nodiscard]] double depth_at(double t) const;
  // Evaluations of t(s) so far (the cost, as an integrator's rhs count).
  [[nodiscard]] long evaluations() const { return evals_; }
  // Chebyshev terms of the disc's fit (0 for the other shapes): its cost, and the test's handle.
  [[nodiscard]] int terms() const { return n_; }

  static constexpr int max_terms = 64;

 private:
  enum class Kind { none, box, sphere, disc };
  struct Eval {
    double t = 0.0, rate = 0.0, curvature = 0.0;  // s: t, dt/ds and d2t/ds2 (0: not known)
  };
  [[nodiscard]] Eval eval(double s) const;                 // at ln(|u0| / |u|) = s
  [[nodiscard]] double time_of_u(double u) const;          // sphere: u = x - e; disc: u = phi - phi_eq
  [[nodiscard]] double series_integral(double phi) const;  // disc: integral of the fit from phi0
  [[nodiscard]] double series_value(double phi) const;     // disc: the fit itself

  Kind kind_ = Kind::none;
  double h0_ = 0.0, h_eq_ = 0.0, r_ = 0.0;  // m
  double scale_ = 0.0;                      // s: t = scale_ * (dimensionless integral)
  double tau_ = 0.0;                        // s, dt/ds at h_eq
  double u0_ = 0.0;                         // h0 - h_eq in the shape's variable (x = h / r, phi, or h for a box)
  // sphere: e - x1, x3 - e and the residues of 1/p at x1 and x3.
  double d1_ = 0.0, d3_ = 0.0, a1_ = 0.0, a3_ = 0.0, g1_0_ = 0.0, g3_0_ = 0.0;
  // disc: phi_eq, the pole's residue c = 1 / (2 sin(phi_eq / 2)), the fit's interval
  // [mid - half, mid + half] and its Chebyshev coefficients (value and integral).
  double phi_eq_ = 0.0, c_ = 0.0, mid_ = 0.0, half_ = 0.0, int0_ = 0.0;
  int n_ = 0;
  double coef_[max_terms] = {};
  double icoef_[max_terms + 1] = {};
  mutable long evals_ = 0;
};

}  // namespace liquefy::sinking
