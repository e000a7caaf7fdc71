#include "liquefy/physics/isostasy.hpp"

#include <algorithm>
#include <cmath>

#include "liquefy/core/root_find.hpp"

namespace liquefy::physics {

namespace {

// The spherical cap of volume `target` (0 < target < V): pi/3 (3 r h^2 - h^3) = target is the
// cubic x^3 - 3 x^2 + q = 0 in x = h / r, q = 3 target / (pi r^3) in (0, 4). With x = 1 + 2 cos(t),
// cos(3 t) = 1 - q / 2 (Cardano's trigonometric form, three real roots), the root in (0, 2) is
// t = (A + 4 pi) / 3, A = acos(1 - q / 2); written as x = 2 sin^2(a / 2) + sqrt(3) sin(a), a = A / 3,
// it has no cancellation as x -> 0, and A = 2 asin(sqrt(q) / 2) or pi - 2 asin(sqrt(4 - q) / 2)
// keeps its precision at both double roots (q -> 0, q -> 4). One guarded Newton step on the
// cubic then takes it to rounding. Brent's root, at a tenth of its cost (sink --batch takes
// two per sphere row: h0 from the immersed fraction and h_eq).
double sphere_cap_depth(double r, double target) {
  const double q = 3.0 * target / (pi * r * r * r);
  const double A =
      q <= 2.0 ? 2.0 * std::asin(0.5 * std::sqrt(q)) : pi - 2.0 * std::asin(0.5 * std::sqrt(std::max(0.0, 4.0 - q)));
  const double a = A / 3.0, sa = std::sin(0.5 * a);
  double x = 2.0 * sa * sa + std::sqrt(3.0) * std::sin(a);
  const double dp = 3.0 * x * (x - 2.0);
  if (dp != 0.0) {
    const double step = ((x - 3.0) * x * x + q) / dp;
    if (std::abs(step) < 0.5 * std::min(x, 2.0 - x)) x -= step;
  }
  return std::clamp(x * r, 0.0, 2.0 * r);
}

}  // namespace

double depth_for_immersed_volume(const Shape& shape, double target_volume) {
  const double top = shape_height(shape);
  // The ends are exact; V_im is monotone in h, so the root inside is unique.
  if (target_volume <= 0.0) return 0.0;
  if (target_volume >= volume(shape)) return top;
  // A box's V_im = B L h is linear: the root is a division (what Brent finds to 1e-15, at a
  // fraction of the cost; sink --batch evaluates one per row).
  if (shape.kind == ShapeKind::box) return std::min(top, target_volume / (shape.width * shape.length));
  if (shape.kind == ShapeKind::sphere) return sphere_cap_depth(shape.radius, target_volume);
  return find_root([&](double h) { return immersed_volume(shape, h) - target_volume; }, 0.0, top, 1e-15 * top);
}

std::optional<double> isostatic_depth(const Shape& shape, double rho_b, double rho_eff) {
  // Neutral buoyancy first: within rounding of rho_eff, "no equilibrium" would send the
  // intruder through the layer at a speed set by the last digits of the densities.
  if (std::abs(rho_b - rho_eff) <= neutral_buoyancy_tolerance * rho_eff) return shape_height(shape);
  if (rho_b > rho_eff) return std::nullopt;
  return depth_for_immersed_volume(shape, isostatic_volume(shape, rho_b, rho_eff));
}

}  // namespace liquefy::physics
