// Drag laws: the dissipative coefficient alpha (kg/s; kg/(m s) per unit thickness for the
// disc) of the sinking equation, from the shaking. The paper's law scales the half-life as
// 1/PGV: t_half = C / PGV (eq. tdemi2), alpha = beta g rho_eff t_half / ln 2 (eq. t12lettre).
#pragma once

#include <cmath>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "liquefy/core/units.hpp"
#include "liquefy/physics/shape.hpp"

namespace liquefy::physics {

// m, the paper's C = T0 V0 = 1.7 s x 0.012 m/s: its 2D DEM (a 12 mm disc on 2 mm grains),
// consistent with its lab cell (a 40 mm sphere on mm beads). The default of DragLaw::constant.
inline constexpr double paper_drag_constant = 0.02;
// m, the intruder sizes (largest extent: 2 r for a sphere or disc, max(B, L, H) for a box) the
// paper's C was measured at, 24 mm (DEM disc) to 40 mm (lab sphere), widened by a factor of
// 10 each way: the paper's C used on an intruder outside [lo, hi] is an extrapolation in scale
// (drag_scale_note). A simple rule, not a validity proof: inside it C is still the paper's.
inline constexpr double paper_intruder_size_lo = 0.0024, paper_intruder_size_hi = 0.4;

struct DragLaw {
  std::string_view law = "pgv";           // registry name, see drag_laws()
  double constant = paper_drag_constant;  // m, C: t_half = C / PGV when pgv_exponent = 1
  double pgv_exponent = 1.0;              // 1, n: t_half = (C / PGV) (PGV / pgv_reference)^(1 - n)
  double pgv_reference = 0.01;            // m/s, where the law with n != 1 still gives C / PGV
  // m, one standard error of C (scene drag.constant_se, or a calibration's); absent: unknown.
  // Given, sink reports a settlement interval at C -+ 2 s.e. Last, so that positional
  // initialization {law, constant, pgv_exponent, pgv_reference} keeps its meaning.
  std::optional<double> constant_se;
  // m, a measured 95 % interval of C, lo <= hi: a calibration's bootstrap over seeds, which
  // holds the realizations' scatter that one fit's s.e. does not (on the DEM ensemble some 200
  // s.e. wide). Given, sink's settlement interval spans it instead of C -+ 2 s.e.
  std::optional<std::pair<double, double>> constant_interval;

  // Whether sink reports a settlement interval: C has an s.e. or an interval.
  [[nodiscard]] bool uncertain() const { return constant_se.has_value() || constant_interval.has_value(); }
  // Whether that uncertainty is nil (an s.e. of 0, or an interval of one point): C exact.
  [[nodiscard]] bool exact() const {
    return constant_interval ? constant_interval->first == constant_interval->second : constant_se.value_or(0.0) == 0.0;
  }
};

struct DragLawInfo {
  std::string_view name;
  std::string_view description;
};
// The registry of drag laws a scene may name in [drag] law.
std::span<const DragLawInfo> drag_laws();

// The intruder's largest extent (m): 2 r for a sphere or disc, max(B, L, H) for a box.
inline double intruder_size(const Shape& s) {
  if (s.kind == ShapeKind::box) return std::fmax(s.width, std::fmax(s.length, s.height));
  return 2.0 * s.radius;
}

// A note when C is the paper's value (paper_drag_constant) and the intruder's size lies outside
// [paper_intruder_size_lo, paper_intruder_size_hi]; none otherwise (another C: its source says
// where it came from).
std::optional<std::string> drag_scale_note(const DragLaw& d, const Shape& s);

// Half-life of the linearized sinking (s) for a shaking of peak ground velocity pgv (m/s).
inline double half_life(const DragLaw& d, double pgv) {
  return d.constant / pgv * std::pow(pgv / d.pgv_reference, 1.0 - d.pgv_exponent);
}

// alpha = beta g rho_eff t_half / ln 2, from eq. t12lettre solved for alpha.
inline double drag_coefficient(double beta, double rho_eff, double t_half) {
  return beta * standard_gravity * rho_eff * t_half / ln2;
}

}  // namespace liquefy::physics
