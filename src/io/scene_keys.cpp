#include "liquefy/io/scene_keys.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace liquefy::io {
namespace {

constexpr std::array<NumberKey, 19> keys{{
    {"medium", "grain_density", "kg/m^3", limit(scene_limits::density)},
    {"medium", "fluid_density", "kg/m^3", limit(scene_limits::density)},
    {"medium", "porosity", "1", unit_open},
    {"medium", "friction", "1", limit(scene_limits::friction)},
    {"medium", "layer_thickness", "m", positive},
    {"intruder", "radius", "m", dimension},
    {"intruder", "width", "m", dimension},
    {"intruder", "length", "m", dimension},
    {"intruder", "height", "m", dimension},
    {"intruder", "density", "kg/m^3", limit(scene_limits::density)},
    {"intruder", "immersed_fraction", "1", unit_closed},
    {"intruder", "initial_depth", "m", non_negative},  // and <= the height: initial_depth_range()
    {"shaking", "amplitude", "m", limit(scene_limits::amplitude)},
    {"shaking", "frequency", "Hz", limit(scene_limits::frequency)},
    {"shaking", "duration", "s", duration_range},
    {"drag", "constant", "m", limit(scene_limits::drag_constant)},
    {"drag", "constant_se", "m", Range{0.0, scene_limits::drag_constant.hi, false, false}},
    {"drag", "pgv_exponent", "1", Range{0.0, 5.0, true, false}},
    {"drag", "pgv_reference", "m/s", limit(scene_limits::pgv_reference)},
}};

// [shaking] keys that are not the sine's: not batch columns (shaking.record and
// shaking.target_pga_g are the batch's own, batch.cpp).
constexpr std::array<NumberKey, 7> shaking_keys{{
    // An engineer's two numbers instead of amplitude and frequency (their implied sine is then
    // checked against the amplitude and frequency ranges, and Gamma = PGA <= gamma_max).
    {"shaking", "pga", "g", Range{0.0, scene_limits::gamma_max, true, false}},
    {"shaking", "pgv", "m/s", Range{1e-9, 1e3, false, false}},
    // A record's scaling and window (shaking.record).
    {"shaking", "scale", "1", Range{0.0, 1e6, true, false}},
    {"shaking", "target_pga", "g", Range{0.0, scene_limits::gamma_max, true, false}},
    {"shaking", "start", "s", Range{}},
    {"shaking", "end", "s", Range{}},
    {"shaking", "record_dt", "s", Range{0.0, 1e3, true, false}},
}};

}  // namespace

std::span<const NumberKey> scene_number_keys() { return keys; }

std::span<const NumberKey> shaking_record_keys() { return shaking_keys; }

const NumberKey* find_number_key(std::string_view table, std::string_view key) {
  const auto same = [&](const NumberKey& k) { return k.table == table && k.key == key; };
  if (const auto it = std::find_if(keys.begin(), keys.end(), same); it != keys.end()) return &*it;
  const auto it = std::find_if(shaking_keys.begin(), shaking_keys.end(), same);
  return it == shaking_keys.end() ? nullptr : &*it;
}

std::optional<KeyProblem> gamma_problem(double amplitude, double frequency) {
  const double gamma = amplitude * std::pow(2.0 * pi * frequency, 2) / standard_gravity;
  if (gamma <= scene_limits::gamma_max) return std::nullopt;
  return KeyProblem{"shaking.amplitude", "= " + fmt(amplitude) + " m at " + fmt(frequency) + " Hz gives Gamma = A (2 pi f)^2 / g = " +
                                             fmt(gamma, 4) + ", violates Gamma <= " + fmt(scene_limits::gamma_max)};
}

std::vector<KeyProblem> relation_problems(const physics::Medium& m, double initial_depth) {
  std::vector<KeyProblem> out;
  if (m.saturated && m.fluid_density >= m.grain_density)
    out.push_back({"medium.fluid_density", "= " + fmt(m.fluid_density) + " violates fluid_density < grain_density = " +
                                               fmt(m.grain_density) + " (grains must sink in the pore fluid)"});
  if (m.layer_thickness && initial_depth >= *m.layer_thickness)
    out.push_back({"intruder.initial_depth", "= " + fmt(initial_depth) +
                                                 " m violates initial_depth < medium.layer_thickness = " +
                                                 fmt(*m.layer_thickness) + " m"});
  return out;
}

std::optional<KeyProblem> buoyancy_problem(const physics::Medium& m, const physics::Intruder& in) {
  if (!m.saturated) return std::nullopt;
  const double ratio = physics::immersed_volume(in.shape, in.initial_depth) * m.fluid_density /
                       (physics::volume(in.shape) * in.density);
  if (!(ratio > 1.0)) return std::nullopt;
  return KeyProblem{"intruder.density", "= " + fmt(in.density) + " kg/m^3 gives Gamma_GEL_im = mu (1 - V_im(h0) rho_w / (V rho_B)) = " +
                                            fmt(m.friction * (1.0 - ratio), 4) + " < 0: the pore fluid's buoyancy on the immersed part "
                                            "alone is " + fmt(ratio, 4) + " times the intruder's weight, so it cannot rest at h0 = " +
                                            fmt(in.initial_depth) + " m (densities are in kg/m^3: a value in g/cm^3?)"};
}

std::optional<std::string> unit_warning(std::string_view table, std::string_view key, double x) {
  const std::string name = std::string(table) + "." + std::string(key);
  if (key.ends_with("density") && x < min_plausible_density)
    return name + " = " + fmt(x) + " kg/m^3 is below " + fmt(min_plausible_density) +
           " kg/m^3: allowed, but densities are in kg/m^3 (a value in g/cm^3?)";
  if (table == "shaking" && key == "frequency" && x > max_plausible_frequency)
    return name + " = " + fmt(x) + " Hz is above " + fmt(max_plausible_frequency) +
           " Hz: allowed, but earthquake shaking is below it (an angular frequency in rad/s? f = omega / (2 pi))";
  if (table == "shaking" && key == "amplitude" && x > max_plausible_amplitude)
    return name + " = " + fmt(x) + " m is above " + fmt(max_plausible_amplitude) +
           " m: allowed, but amplitudes are in m (a value in mm or cm?)";
  return std::nullopt;
}

}  // namespace liquefy::io
