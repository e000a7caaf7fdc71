// Intruder shapes: volume V, immersed volume V_im(h) and waterline area S(h) = dV_im/dh
// (DESIGN.md section 1, "Shapes"). h is the immersed depth, from the medium surface down
// to the intruder's lowest point, in m. Pure inline functions: they sit in the ODE
// right-hand sides.
#pragma once

#include <algorithm>
#include <cmath>

#include "liquefy/core/names.hpp"
#include "liquefy/core/units.hpp"

namespace liquefy::physics {

enum class ShapeKind { sphere, disc, box };
inline constexpr auto shape_names = make_names(std::pair{ShapeKind::sphere, "sphere"},
                                               std::pair{ShapeKind::disc, "disc"}, std::pair{ShapeKind::box, "box"});

// A sphere (3D, radius), a disc (2D, radius, all volumes per unit thickness: m^2 for "V"),
// or a box footing width x length x height (m).
struct Shape {
  ShapeKind kind = ShapeKind::sphere;
  double radius = 0.0;  // m, sphere and disc
  double width = 0.0;   // m, box
  double length = 0.0;  // m, box
  double height = 0.0;  // m, box

  static Shape sphere(double r) { return {ShapeKind::sphere, r, 0, 0, 0}; }
  static Shape disc(double r) { return {ShapeKind::disc, r, 0, 0, 0}; }
  static Shape box(double b, double l, double h) { return {ShapeKind::box, 0, b, l, h}; }
};

// Vertical extent (m): the depth at which the shape is fully immersed.
inline double shape_height(const Shape& s) { return s.kind == ShapeKind::box ? s.height : 2.0 * s.radius; }

// Total volume V: m^3 (sphere, box) or m^2 per unit thickness (disc).
inline double volume(const Shape& s) {
  switch (s.kind) {
    case ShapeKind::sphere: return 4.0 / 3.0 * pi * s.radius * s.radius * s.radius;
    case ShapeKind::disc: return pi * s.radius * s.radius;
    case ShapeKind::box: return s.width * s.length * s.height;
  }
  return 0.0;
}

// Immersed volume V_im(h); 0 above the surface, V once fully immersed.
inline double immersed_volume(const Shape& s, double h) {
  const double top = shape_height(s);
  if (h <= 0.0) return 0.0;
  if (h >= top) return volume(s);
  const double r = s.radius;
  switch (s.kind) {
    case ShapeKind::sphere: return pi / 3.0 * (3.0 * r * h * h - h * h * h);  // spherical cap
    case ShapeKind::disc:                                                     // circular segment of height h
      return r * r * std::acos((r - h) / r) - (r - h) * std::sqrt(std::max(0.0, 2.0 * r * h - h * h));
    case ShapeKind::box: return s.width * s.length * h;
  }
  return 0.0;
}

// Waterline area S(h) = dV_im/dh (m^2; m per unit thickness for the disc); 0 outside the shape.
inline double waterline_area(const Shape& s, double h) {
  if (h <= 0.0 || h >= shape_height(s)) return 0.0;
  const double r = s.radius;
  switch (s.kind) {
    case ShapeKind::sphere: return pi * (2.0 * r * h - h * h);
    case ShapeKind::disc: return 2.0 * std::sqrt(2.0 * r * h - h * h);
    case ShapeKind::box: return s.width * s.length;
  }
  return 0.0;
}

// S just below depth h, lim S(h - d) as d -> 0+: equal to S(h) inside the shape, and at its top
// the waterline the intruder had on the way there (a box's B L; 0 for round shapes). The
// waterline of an intruder floating exactly fully immersed (neutral buoyancy).
inline double waterline_area_below(const Shape& s, double h) {
  if (h <= 0.0 || h > shape_height(s)) return 0.0;
  const double r = s.radius;
  switch (s.kind) {
    case ShapeKind::sphere: return pi * std::max(0.0, 2.0 * r * h - h * h);
    case ShapeKind::disc: return 2.0 * std::sqrt(std::max(0.0, 2.0 * r * h - h * h));
    case ShapeKind::box: return s.width * s.length;
  }
  return 0.0;
}

// Largest waterline area (the shape's horizontal cross-section at its widest).
inline double max_waterline_area(const Shape& s) {
  switch (s.kind) {
    case ShapeKind::sphere: return pi * s.radius * s.radius;
    case ShapeKind::disc: return 2.0 * s.radius;
    case ShapeKind::box: return s.width * s.length;
  }
  return 0.0;
}

}  // namespace liquefy::physics
