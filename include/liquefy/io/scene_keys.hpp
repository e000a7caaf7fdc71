// The keys of a scene file, every table, with their units (SI), allowed ranges and setters,
// and the checks that relate two keys. One table, read by the TOML scene reader (and so by
// `--set`, whose overrides it reads) and by `sink --batch` (whose CSV columns override these
// keys row by row), so a value is allowed or refused by the same range, with the same words,
// in both; the README's key table is checked against it (tests/unit/io/test_scene_keys.cpp).
#pragma once

#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "liquefy/core/units.hpp"
#include "liquefy/dem/bed.hpp"
#include "liquefy/physics/scene.hpp"
#include "liquefy/sinking/sink.hpp"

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

// intruder.initial_depth (m) lies between resting on the surface and fully immersed.
inline Range initial_depth_range(const physics::Shape& shape) {
  return Range{0.0, physics::shape_height(shape), false, false};
}

// The allowed ranges of the scene's physical fields, in SI units: wide enough for any lab
// cell or building, narrow enough that every product and quotient downstream (masses,
// half-lives, drag coefficients, run lengths) stays finite. Open ends exclude the bound.
namespace scene_limits {
struct Limit {
  double lo, hi;
  bool lo_open, hi_open;
};
// kg/m^3: grains, pore fluid, intruder; from a light gas to four times osmium. At 0+ the
// buoyancy ratio rho_w / rho_B overflows and the drag (proportional to rho_eff) vanishes.
inline constexpr Limit density{1e-3, 1e5, false, false};
inline constexpr Limit friction{0.0, 10.0, true, false};  // 1: tan of a repose angle up to 84 degrees
// m: from a micrometre-scale grain to a kilometre-scale structure. Beyond them
// V = 4/3 pi r^3 and the waterline areas under- or overflow into 0, inf or NaN.
inline constexpr Limit dimension{1e-9, 1e6, false, false};
// m and Hz: PGV = A 2 pi f stays >= 6e-15 m/s, so the drag half-life C / PGV and its
// PGV power stay finite (at 0+ they overflow into an infinite drag).
inline constexpr Limit amplitude{1e-12, 1e3, false, false};
inline constexpr Limit frequency{1e-3, 1e4, false, false};
inline constexpr double gamma_max = 1e3;  // 1: Gamma = A (2 pi f)^2 / g
// s: up to about four months, so that run lengths and output counts stay finite; from a
// microsecond, below which the intruder moves nothing and CVODE cannot take a first step.
inline constexpr Limit duration{1e-6, 1e7, false, false};
// m, C and m/s: at 0+ the half-life C / PGV (PGV / pgv_reference)^(1 - n) underflows to 0
// or overflows and the trajectory turns NaN.
inline constexpr Limit drag_constant{1e-9, 1e6, false, false};
inline constexpr Limit pgv_reference{1e-9, 1e3, false, false};
}  // namespace scene_limits
// deg, medium.friction_angle_deg (instead of medium.friction): tan(84 deg) = 9.5 <= 10.
inline constexpr double max_friction_angle_deg = 84.0;
inline constexpr Range limit(scene_limits::Limit l) { return {l.lo, l.hi, l.lo_open, l.hi_open}; }
inline constexpr Range dimension = limit(scene_limits::dimension);      // m, intruder sizes
inline constexpr Range duration_range = limit(scene_limits::duration);  // s, shaking durations

// What a key holds, as TOML types it.
enum class KeyType { number, integer, boolean, string };
// The intruder shapes a key applies to: any, sphere and disc (round), or box. The reader
// refuses a key for another shape, and a batch over the scene offers no column for it.
enum class ShapeFit { any, round, box };
[[nodiscard]] constexpr bool fits(ShapeFit f, physics::ShapeKind kind) {
  return f == ShapeFit::any || (f == ShapeFit::box) == (kind == physics::ShapeKind::box);
}

// One key of a scene file: where it lives, what it holds, the range the reader and the batch
// check, and whether a batch column may set it. The README's key table lists every one.
struct KeyInfo {
  std::string_view table = {}, key = {};  // "medium", "porosity"
  KeyType type = KeyType::number;
  std::string_view unit = {};  // "kg/m^3", "1" for a pure number, "" for a boolean or a string
  Range range = {};            // numbers, and integers (closed ends); intruder.initial_depth: see initial_depth_range()
  bool required = false;       // missing is a problem (for the shapes it fits)
  ShapeFit shapes = ShapeFit::any;
  // The key given in its place: then a required key is not read, and an optional one given
  // as well is refused ("and medium.friction both given: give one").
  std::string_view instead_of = {};
  // The key of the table this one applies with only ("record" for shaking.scale): given
  // without it, it is refused.
  std::string_view only_with = {};
  bool batch = false;  // a `sink --batch` column, named table.key_unit (batch.cpp)
};

// How the reader stores a value it has read and range-checked; the argument is the key's
// type. std::monostate: the reader maps the key by hand, since its meaning depends on other
// keys (intruder.shape, [shaking]'s three forms, the initial depth's two).
template <class T>
using Setter = std::variant<std::monostate, void (*)(T&, double), void (*)(T&, long), void (*)(T&, bool)>;

template <class T>
struct Key : KeyInfo {
  Setter<T> set = {};
};

// The keys of [medium], [intruder], [shaking] and [drag], set on a physics::Scene; of
// [solver], on sinking::SinkOptions; of [dem], on dem::DemScene (its grains and contacts:
// the medium and the intruder it takes from the scene). In the order the reader reads them
// and a batch lists its columns.
std::span<const Key<physics::Scene>> scene_keys();
std::span<const Key<sinking::SinkOptions>> solver_keys();
std::span<const Key<dem::DemScene>> dem_keys();
// Every key of the three, for the checks that need no setter (unknown keys, the README).
std::vector<const KeyInfo*> all_keys();
// The scene file's tables, in the order of the keys.
std::vector<std::string_view> key_tables();
// The entry for table.key; nullptr if there is none.
const KeyInfo* find_key(std::string_view table, std::string_view key);

// Checks between keys that each are in range: grains heavier than the pore fluid (when
// saturated), the intruder starting above the layer bottom. Each problem is the key at fault
// and "= value violates ..." (the reader adds the file and line, the batch its row).
struct KeyProblem {
  std::string key;      // "medium.fluid_density"
  std::string message;  // "= 1100 violates fluid_density < grain_density = 1050 (...)"
};
// Gamma = A (2 pi f)^2 / g within scene_limits::gamma_max, or the problem (key shaking.amplitude).
std::optional<KeyProblem> gamma_problem(double amplitude, double frequency);
std::vector<KeyProblem> relation_problems(const physics::Medium& medium, double initial_depth);
// A saturated scene whose Gamma_GEL_im = mu (1 - V_im(h0) rho_w / (V rho_B)) is negative: the
// pore fluid's buoyancy on the immersed part alone exceeds the intruder's weight, so it cannot
// rest at h0 (often a density in g/cm^3). The problem is keyed intruder.density.
std::optional<KeyProblem> buoyancy_problem(const physics::Medium& medium, const physics::Intruder& intruder);
// Values allowed but plausible only in another unit: a density below 100 kg/m^3 (g/cm^3?),
// a frequency above 50 Hz (rad/s?), an amplitude above 1 m (mm?). Each: key, "= value ...".
inline constexpr double min_plausible_density = 100.0;   // kg/m^3
inline constexpr double max_plausible_frequency = 50.0;  // Hz
inline constexpr double max_plausible_amplitude = 1.0;   // m
std::optional<std::string> unit_warning(std::string_view table, std::string_view key, double x);

}  // namespace liquefy::io
