#include "liquefy/io/scene_keys.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace liquefy::io {
namespace {

using dem::DemScene;
using physics::Scene;
using sinking::SinkOptions;
using KT = KeyType;
constexpr Range density = limit(scene_limits::density);
// The [shaking] keys of a record's scaling and window and of an engineer's PGA and PGV.
constexpr Range pga_g{0.0, scene_limits::gamma_max, true, false};

// The batch's rows always shake; a scene without [shaking] gets one on its first key.
physics::Shaking& shaking(Scene& s) { return s.shaking ? *s.shaking : s.shaking.emplace(); }

// Unary + turns each capture-free lambda into the setter's function pointer.
const std::array<Key<Scene>, 34> scene_table{{
    {{.table = "medium", .key = "grain_density", .unit = "kg/m^3", .range = density, .required = true, .batch = true},
     +[](Scene& s, double x) { s.medium.grain_density = x; }},
    {{.table = "medium", .key = "fluid_density", .unit = "kg/m^3", .range = density, .batch = true},
     +[](Scene& s, double x) { s.medium.fluid_density = x; }},
    {{.table = "medium", .key = "porosity", .unit = "1", .range = unit_open, .required = true, .batch = true},
     +[](Scene& s, double x) { s.medium.porosity = x; }},
    // The friction as tan of the repose angle, or the angle itself in degrees: one of them.
    {{.table = "medium",
      .key = "friction",
      .unit = "1",
      .range = limit(scene_limits::friction),
      .required = true,
      .instead_of = "friction_angle_deg",
      .batch = true},
     +[](Scene& s, double x) { s.medium.friction = x; }},
    {{.table = "medium",
      .key = "friction_angle_deg",
      .unit = "deg",
      .range = Range{0.0, max_friction_angle_deg, true, false},
      .instead_of = "friction"},
     +[](Scene& s, double x) { s.medium.friction = std::tan(x * pi / 180.0); }},
    {{.table = "medium", .key = "layer_thickness", .unit = "m", .range = positive, .batch = true},
     +[](Scene& s, double x) { s.medium.layer_thickness = x; }},
    {{.table = "medium", .key = "saturated", .type = KT::boolean, .batch = true},
     +[](Scene& s, bool b) { s.medium.saturated = b; }},
    // The shape is read first (it decides which sizes apply): by hand.
    {{.table = "intruder", .key = "shape", .type = KT::string, .required = true}, {}},
    // Sizes: width, length, height before radius, the order the reader refuses them in.
    {{.table = "intruder",
      .key = "width",
      .unit = "m",
      .range = dimension,
      .required = true,
      .shapes = ShapeFit::box,
      .batch = true},
     +[](Scene& s, double x) { s.intruder.shape.width = x; }},
    {{.table = "intruder",
      .key = "length",
      .unit = "m",
      .range = dimension,
      .required = true,
      .shapes = ShapeFit::box,
      .batch = true},
     +[](Scene& s, double x) { s.intruder.shape.length = x; }},
    {{.table = "intruder",
      .key = "height",
      .unit = "m",
      .range = dimension,
      .required = true,
      .shapes = ShapeFit::box,
      .batch = true},
     +[](Scene& s, double x) { s.intruder.shape.height = x; }},
    {{.table = "intruder",
      .key = "radius",
      .unit = "m",
      .range = dimension,
      .required = true,
      .shapes = ShapeFit::round,
      .batch = true},
     +[](Scene& s, double x) { s.intruder.shape.radius = x; }},
    {{.table = "intruder", .key = "density", .unit = "kg/m^3", .range = density, .required = true, .batch = true},
     +[](Scene& s, double x) { s.intruder.density = x; }},
    // Either gives h0, once the shape is known: by hand (and <= the height: initial_depth_range()).
    {{.table = "intruder", .key = "immersed_fraction", .unit = "1", .range = unit_closed, .batch = true}, {}},
    {{.table = "intruder", .key = "initial_depth", .unit = "m", .range = non_negative, .batch = true}, {}},
    // [shaking] comes in three forms (a sine, a PGA and PGV, a record): read by hand. The
    // sine's setters serve the batch, whose rows always shake.
    {{.table = "shaking", .key = "amplitude", .unit = "m", .range = limit(scene_limits::amplitude), .batch = true},
     +[](Scene& s, double x) { shaking(s).amplitude = x; }},
    {{.table = "shaking", .key = "frequency", .unit = "Hz", .range = limit(scene_limits::frequency), .batch = true},
     +[](Scene& s, double x) { shaking(s).frequency = x; }},
    {{.table = "shaking", .key = "duration", .unit = "s", .range = duration_range, .batch = true},
     +[](Scene& s, double x) { shaking(s).duration = x; }},
    // drag.law is checked against the registry: by hand.
    {{.table = "drag", .key = "law", .type = KT::string}, {}},
    {{.table = "drag", .key = "constant", .unit = "m", .range = limit(scene_limits::drag_constant), .batch = true},
     +[](Scene& s, double x) { s.drag.constant = x; }},
    {{.table = "drag",
      .key = "constant_se",
      .unit = "m",
      .range = Range{0.0, scene_limits::drag_constant.hi, false, false},
      .batch = true},
     +[](Scene& s, double x) { s.drag.constant_se = x; }},
    {{.table = "drag", .key = "pgv_exponent", .unit = "1", .range = Range{0.0, 5.0, true, false}, .batch = true},
     +[](Scene& s, double x) { s.drag.pgv_exponent = x; }},
    {{.table = "drag",
      .key = "pgv_reference",
      .unit = "m/s",
      .range = limit(scene_limits::pgv_reference),
      .batch = true},
     +[](Scene& s, double x) { s.drag.pgv_reference = x; }},
    // A record (its path relative to the scene's directory, or in a batch to the batch
    // file's), its reading, scaling and window; record and target_pga are the last two
    // columns of a batch.
    {{.table = "shaking", .key = "record", .type = KT::string, .batch = true}, {}},
    {{.table = "shaking", .key = "record_format", .type = KT::string, .only_with = "record"}, {}},
    {{.table = "shaking", .key = "record_units", .type = KT::string, .only_with = "record"}, {}},
    {{.table = "shaking",
      .key = "record_dt",
      .unit = "s",
      .range = Range{0.0, 1e3, true, false},
      .only_with = "record"},
     {}},
    {{.table = "shaking", .key = "scale", .unit = "1", .range = Range{0.0, 1e6, true, false}, .only_with = "record"},
     {}},
    {{.table = "shaking", .key = "target_pga", .unit = "g", .range = pga_g, .only_with = "record", .batch = true}, {}},
    {{.table = "shaking", .key = "start", .unit = "s", .only_with = "record"}, {}},
    {{.table = "shaking", .key = "end", .unit = "s", .only_with = "record"}, {}},
    {{.table = "shaking", .key = "window", .type = KT::string, .only_with = "record"}, {}},
    // An engineer's two numbers instead of amplitude and frequency (their implied sine is then
    // checked against the amplitude and frequency ranges, and Gamma = PGA <= gamma_max).
    {{.table = "shaking", .key = "pga", .unit = "g", .range = pga_g}, {}},
    {{.table = "shaking", .key = "pgv", .unit = "m/s", .range = Range{1e-9, 1e3, false, false}}, {}},
}};

const std::array<Key<SinkOptions>, 10> solver_table{{
    // Names, checked against the registries by SinkOptions::problems(); read by hand, since
    // they also record where they were set.
    {{.table = "solver", .key = "model", .type = KT::string}, {}},
    {{.table = "solver", .key = "integrator", .type = KT::string}, {}},
    {{.table = "solver", .key = "rtol", .unit = "1", .range = unit_open},
     +[](SinkOptions& o, double x) { o.integrator_options.rtol = x; }},
    {{.table = "solver", .key = "atol", .unit = "m", .range = non_negative},
     +[](SinkOptions& o, double x) { o.integrator_options.atol = x; }},
    {{.table = "solver",
      .key = "max_steps",
      .type = KT::integer,
      .unit = "1",
      .range = Range{1.0, range_inf, false, true}},
     +[](SinkOptions& o, long n) { o.integrator_options.max_steps = n; }},
    {{.table = "solver", .key = "fixed_step", .unit = "s", .range = non_negative},
     +[](SinkOptions& o, double x) { o.integrator_options.fixed_step = x; }},
    {{.table = "solver", .key = "settle_tolerance", .unit = "1", .range = unit_open},
     +[](SinkOptions& o, double x) { o.settle_tolerance = x; }},
    // Its range is SinkOptions::problems()'s, reported against this key and line.
    {{.table = "solver", .key = "tolerance", .unit = "1"}, +[](SinkOptions& o, double x) { o.tolerance = x; }},
    // Bounded before the narrowing to int.
    {{.table = "solver",
      .key = "output_points",
      .type = KT::integer,
      .unit = "1",
      .range = Range{2.0, double(sinking::max_output_points), false, false}},
     +[](SinkOptions& o, long n) { o.output_points = static_cast<int>(n); }},
    {{.table = "solver",
      .key = "max_time_factor",
      .unit = "1",
      .range = Range{1.0, sinking::max_max_time_factor, false, false}},
     +[](SinkOptions& o, double x) { o.max_time_factor = x; }},
}};

const std::array<Key<DemScene>, 15> dem_table{{
    // Capped before the narrowing to int; DemScene::problems() bounds it further.
    {{.table = "dem", .key = "count", .type = KT::integer, .unit = "1", .range = Range{2.0, range_inf, false, true}},
     +[](DemScene& d, long n) { d.count = static_cast<int>(std::min(n, 10000000L)); }},
    {{.table = "dem", .key = "grain_radius", .unit = "m", .range = positive},
     +[](DemScene& d, double x) { d.grain_radius = x; }},
    {{.table = "dem", .key = "radius_sd", .unit = "1", .range = Range{0.0, 1.0 / 3.0, false, true}},
     +[](DemScene& d, double x) { d.radius_sd = x; }},
    {{.table = "dem", .key = "box_width", .unit = "m", .range = positive},
     +[](DemScene& d, double x) { d.box_width = x; }},
    {{.table = "dem", .key = "thickness", .unit = "m", .range = positive},
     +[](DemScene& d, double x) { d.thickness = x; }},
    {{.table = "dem", .key = "stiffness", .unit = "N/m", .range = positive},
     +[](DemScene& d, double x) { d.stiffness = x; }},
    {{.table = "dem", .key = "damping", .unit = "N s/m", .range = non_negative},
     +[](DemScene& d, double x) { d.damping = x; }},
    {{.table = "dem", .key = "time_step", .unit = "s", .range = positive},
     +[](DemScene& d, double x) { d.time_step = x; }},
    {{.table = "dem", .key = "packing_time_step", .unit = "s", .range = positive},
     +[](DemScene& d, double x) { d.packing_time_step = x; }},
    {{.table = "dem", .key = "output_interval", .unit = "s", .range = positive},
     +[](DemScene& d, double x) { d.output_interval = x; }},
    {{.table = "dem", .key = "seed", .type = KT::integer, .unit = "1", .range = non_negative},
     +[](DemScene& d, long n) { d.seed = static_cast<std::uint64_t>(n); }},
    {{.table = "dem", .key = "rest_energy", .unit = "1", .range = positive},
     +[](DemScene& d, double x) { d.rest_energy = x; }},
    {{.table = "dem", .key = "accel_window", .unit = "s", .range = positive},
     +[](DemScene& d, double x) { d.accel_window = x; }},
    // Up to 1000 s: 200 times the default, past any bed that comes to rest at all.
    {{.table = "dem", .key = "settle_time", .unit = "s", .range = Range{0.0, 1000.0, true, false}},
     +[](DemScene& d, double x) { d.settle_time = x; }},
    {{.table = "dem", .key = "floor_moves", .type = KT::boolean}, +[](DemScene& d, bool b) { d.floor_moves = b; }},
}};

}  // namespace

std::span<const Key<Scene>> scene_keys() { return scene_table; }
std::span<const Key<SinkOptions>> solver_keys() { return solver_table; }
std::span<const Key<DemScene>> dem_keys() { return dem_table; }

std::vector<const KeyInfo*> all_keys() {
  std::vector<const KeyInfo*> out;
  for (const auto& k : scene_table) out.push_back(&k);
  for (const auto& k : solver_table) out.push_back(&k);
  for (const auto& k : dem_table) out.push_back(&k);
  return out;
}

std::vector<std::string_view> key_tables() {
  std::vector<std::string_view> out;
  for (const KeyInfo* k : all_keys())
    if (std::find(out.begin(), out.end(), k->table) == out.end()) out.push_back(k->table);
  return out;
}

const KeyInfo* find_key(std::string_view table, std::string_view key) {
  // No allocation: a batch looks keys up per row.
  const KeyInfo* found = nullptr;
  const auto look = [&](const auto& keys) {
    for (const auto& k : keys)
      if (!found && k.table == table && k.key == key) found = &k;
  };
  look(scene_table);
  look(solver_table);
  look(dem_table);
  return found;
}

std::optional<KeyProblem> gamma_problem(double amplitude, double frequency) {
  const double gamma = amplitude * std::pow(2.0 * pi * frequency, 2) / standard_gravity;
  if (gamma <= scene_limits::gamma_max) return std::nullopt;
  return KeyProblem{"shaking.amplitude", "= " + fmt(amplitude) + " m at " + fmt(frequency) +
                                             " Hz gives Gamma = A (2 pi f)^2 / g = " + fmt(gamma, 4) +
                                             ", violates Gamma <= " + fmt(scene_limits::gamma_max)};
}

std::vector<KeyProblem> relation_problems(const physics::Medium& m, double initial_depth) {
  std::vector<KeyProblem> out;
  if (m.saturated && m.fluid_density >= m.grain_density)
    out.push_back({"medium.fluid_density", "= " + fmt(m.fluid_density) + " violates fluid_density < grain_density = " +
                                               fmt(m.grain_density) + " (grains must sink in the pore fluid)"});
  if (m.layer_thickness && initial_depth >= *m.layer_thickness)
    out.push_back({"intruder.initial_depth",
                   "= " + fmt(initial_depth) +
                       " m violates initial_depth < medium.layer_thickness = " + fmt(*m.layer_thickness) + " m"});
  return out;
}

std::optional<KeyProblem> buoyancy_problem(const physics::Medium& m, const physics::Intruder& in) {
  if (!m.saturated) return std::nullopt;
  const double ratio =
      physics::immersed_volume(in.shape, in.initial_depth) * m.fluid_density / (physics::volume(in.shape) * in.density);
  if (!(ratio > 1.0)) return std::nullopt;
  return KeyProblem{
      "intruder.density",
      "= " + fmt(in.density) +
          " kg/m^3 gives Gamma_GEL_im = mu (1 - V_im(h0) rho_w / (V rho_B)) = " + fmt(m.friction * (1.0 - ratio), 4) +
          " < 0: the pore fluid's buoyancy on the immersed part "
          "alone is " +
          fmt(ratio, 4) + " times the intruder's weight, so it cannot rest at h0 = " + fmt(in.initial_depth) +
          " m (densities are in kg/m^3: a value in g/cm^3?)"};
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
