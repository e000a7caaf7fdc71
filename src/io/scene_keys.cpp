#include "liquefy/io/scene_keys.hpp"

#include <algorithm>
#include <array>

namespace liquefy::io {
namespace {

constexpr std::array<NumberKey, 18> keys{{
    {"medium", "grain_density", "kg/m^3", positive},
    {"medium", "fluid_density", "kg/m^3", positive},
    {"medium", "porosity", "1", unit_open},
    {"medium", "friction", "1", positive},
    {"medium", "layer_thickness", "m", positive},
    {"intruder", "radius", "m", dimension},
    {"intruder", "width", "m", dimension},
    {"intruder", "length", "m", dimension},
    {"intruder", "height", "m", dimension},
    {"intruder", "density", "kg/m^3", positive},
    {"intruder", "immersed_fraction", "1", unit_closed},
    {"intruder", "initial_depth", "m", non_negative},  // and <= the height: initial_depth_range()
    {"shaking", "amplitude", "m", positive},
    {"shaking", "frequency", "Hz", positive},
    {"shaking", "duration", "s", duration_range},
    {"drag", "constant", "m", positive},
    {"drag", "pgv_exponent", "1", Range{0.0, 5.0, true, false}},
    {"drag", "pgv_reference", "m/s", positive},
}};

}  // namespace

std::span<const NumberKey> scene_number_keys() { return keys; }

const NumberKey* find_number_key(std::string_view table, std::string_view key) {
  const auto it = std::find_if(keys.begin(), keys.end(), [&](const NumberKey& k) { return k.table == table && k.key == key; });
  return it == keys.end() ? nullptr : &*it;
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

}  // namespace liquefy::io
