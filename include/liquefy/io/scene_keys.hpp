// The numeric keys of a scene's [medium], [intruder], [shaking] and [drag] tables with their
// units (SI) and allowed ranges, and the checks that relate two keys. One table, read by the
// TOML scene reader and by `sink --batch` (whose CSV columns override these keys row by row),
// so a value is allowed or refused by the same range, with the same words, in both.
#pragma once

#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "liquefy/core/units.hpp"
#include "liquefy/physics/scene.hpp"

namespace liquefy::io {

// An allowed interval; open or closed at each end. Non-finite values are never inside.
struct Range {
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  bool lo_open = true, hi_open = true;

  [[nodiscard]] constexpr bool contains(double x) const {
    const bool above = lo_open ? x > lo : x >= lo;
    const bool below = hi_open ? x < hi : x <= hi;
    return above && below && x - x == 0.0;  // x - x is NaN for +-inf and NaN
  }
  // "0 < porosity < 1", "friction > 0" is written "0 < friction".
  [[nodiscard]] std::string text(const std::string& key) const {
    std::string s;
    if (lo > -std::numeric_limits<double>::infinity()) s += fmt(lo) + (lo_open ? " < " : " <= ");
    s += key;
    if (hi < std::numeric_limits<double>::infinity()) s += std::string(hi_open ? " < " : " <= ") + fmt(hi);
    return s;
  }
};
inline constexpr double range_inf = std::numeric_limits<double>::infinity();
inline constexpr Range positive{0.0, range_inf, true, true};
inline constexpr Range non_negative{0.0, range_inf, false, true};
inline constexpr Range unit_open{0.0, 1.0, true, true};
inline constexpr Range unit_closed{0.0, 1.0, false, false};
// Intruder dimensions (m): from a micrometre-scale grain to a kilometre-scale structure.
// Beyond them V = 4/3 pi r^3 and the waterline areas under- or overflow into 0, inf or NaN.
inline constexpr Range dimension{1e-9, 1e6, false, false};
// s: the shaking durations a scene may ask for. Up to about four months, so that run lengths
// and output counts stay finite and representable; from a microsecond, below which the
// intruder moves nothing and CVODE cannot take a first step (tstop within rounding of 0).
inline constexpr Range duration_range{1e-6, 1e7, false, false};

// intruder.initial_depth (m) lies between resting on the surface and fully immersed.
inline Range initial_depth_range(const physics::Shape& shape) {
  return Range{0.0, physics::shape_height(shape), false, false};
}

struct NumberKey {
  std::string_view table, key;  // "medium", "porosity"
  std::string_view unit;        // "kg/m^3", "1" for a pure number
  Range range;                  // intruder.initial_depth: see initial_depth_range()
};

// Every numeric key of [medium], [intruder], [shaking] and [drag].
std::span<const NumberKey> scene_number_keys();
// The entry for table.key; nullptr if there is none.
const NumberKey* find_number_key(std::string_view table, std::string_view key);

// Checks between keys that each are in range: grains heavier than the pore fluid (when
// saturated), the intruder starting above the layer bottom. Each problem is the key at fault
// and "= value violates ..." (the reader adds the file and line, the batch its row).
struct KeyProblem {
  std::string key;      // "medium.fluid_density"
  std::string message;  // "= 1100 violates fluid_density < grain_density = 1050 (...)"
};
std::vector<KeyProblem> relation_problems(const physics::Medium& medium, double initial_depth);

}  // namespace liquefy::io
