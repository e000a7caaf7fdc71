#include "liquefy/io/scene_reader.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <span>
#include <sstream>
#include <variant>

#include "liquefy/core/error.hpp"
#include "liquefy/io/scene_keys.hpp"
#include "liquefy/motion/baseline.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/physics/mobility.hpp"
#include "toml_reader.hpp"

namespace liquefy::io {
namespace {

// The scene's getters on the shared core: keys named table.key, ranges said as Range::text.
class Reader : public TomlReader {
 public:
  Reader(std::string file, const toml::table& root, std::map<std::string, std::string> overridden)
      : TomlReader(std::move(file), std::move(overridden)), root_(root) {}

  const toml::table* table(const std::string& name) {
    const toml::node* n = root_.get(name);
    if (!n) return nullptr;
    if (!n->is_table()) {
      problem(n, name, "must be a table, got " + type_name(*n));
      return nullptr;
    }
    return n->as_table();
  }

  void allow_only(const std::set<std::string>& tables) { TomlReader::allow_only(root_, "", tables, "table"); }

  void allow_only(const toml::table* t, const std::string& tname, const std::set<std::string>& keys) {
    if (t) TomlReader::allow_only(*t, tname + ".", keys, "key of [" + tname + "]");
  }

  std::optional<double> number(const toml::table* t, const std::string& tname, const std::string& key, Range range,
                               bool required, std::string_view unit) {
    return TomlReader::number(t, tname + "." + key, key, range, range.text(key), required, unit);
  }

  // A key of the shared table (scene_keys.hpp): its range and unit from there.
  std::optional<double> number(const toml::table* t, const std::string& tname, const std::string& key, bool required) {
    const KeyInfo* k = find_key(tname, key);
    return number(t, tname, key, k->range, required, k->unit);
  }

  // A key read as its type and stored by its setter; whether it was set.
  template <class T>
  bool read(const toml::table* t, const Key<T>& k, T& target) {
    const std::string tname(k.table), key(k.key);
    const auto stored = [&](auto set, const auto& x) { return x ? (set(target, *x), true) : false; };
    switch (k.set.index()) {
      case 1: return stored(std::get<1>(k.set), number(t, tname, key, k.range, k.required, k.unit));
      case 2: return stored(std::get<2>(k.set), integer(t, tname, key, k.range));
      case 3: return stored(std::get<3>(k.set), boolean(t, tname, key));
      default: return false;  // mapped by hand
    }
  }

  // An integer within `range`'s closed ends (the key table's integers are small: exact as doubles).
  std::optional<long> integer(const toml::table* t, const std::string& tname, const std::string& key,
                              const Range& range) {
    const std::string full = tname + "." + key;
    const toml::node* n = node(t, key);
    if (!n) return std::nullopt;
    auto i = n->as_integer();
    if (!i) {
      problem(n, full, "must be an integer, got " + type_name(*n));
      return std::nullopt;
    }
    const long lo = static_cast<long>(range.lo);
    const bool bounded = range.hi < range_inf;
    if (i->get() < lo || (bounded && static_cast<double>(i->get()) > range.hi)) {
      problem(n, full,
              "= " + std::to_string(i->get()) + " violates " +
                  (bounded ? std::to_string(lo) + " <= " + key + " <= " + std::to_string(static_cast<long>(range.hi))
                           : key + " >= " + std::to_string(lo)));
      return std::nullopt;
    }
    return static_cast<long>(i->get());
  }

  std::optional<bool> boolean(const toml::table* t, const std::string& tname, const std::string& key) {
    const toml::node* n = node(t, key);
    if (!n) return std::nullopt;
    if (auto b = n->as_boolean()) return b->get();
    problem(n, tname + "." + key, "must be true or false, got " + type_name(*n));
    return std::nullopt;
  }

  std::optional<std::string> string(const toml::table* t, const std::string& tname, const std::string& key,
                                    bool required, const std::string& choices) {
    return TomlReader::string(t, tname + "." + key, key, required, "one of " + choices);
  }

 private:
  const toml::table& root_;
};

// The keys the key table lists for [table]: all a scene file may give there.
std::set<std::string> table_keys(std::string_view table) {
  std::set<std::string> out;
  for (const KeyInfo* k : all_keys())
    if (k->table == table) out.emplace(k->key);
  return out;
}

std::string shape_refusal(ShapeFit fit, physics::ShapeKind kind) {
  if (fit == ShapeFit::round) return "applies to sphere and disc, not box (use width, length, height)";
  return "applies to box, not " + std::string(physics::shape_names.name(kind)) + " (use radius)";
}

// The keys of [table] that have setters, in the key table's order, read into `target`;
// returns those set. A size for another intruder shape is refused; without a known shape (a
// bad intruder.shape) no size is read.
template <class T>
std::vector<std::string_view> read_keys(Reader& r, const toml::table* t, std::string_view table,
                                        std::span<const Key<T>> keys, T& target,
                                        std::optional<physics::ShapeKind> kind = std::nullopt) {
  std::vector<std::string_view> set;
  for (const auto& k : keys) {
    if (k.table != table || std::holds_alternative<std::monostate>(k.set) || (k.shapes != ShapeFit::any && !kind))
      continue;
    const toml::node* n = r.node(t, k.key);
    const std::string full = std::string(table) + "." + std::string(k.key);
    if (!fits(k.shapes, kind.value_or(physics::ShapeKind::sphere))) {
      if (n) r.problem(n, full, shape_refusal(k.shapes, *kind));
    } else if (!k.instead_of.empty() && r.node(t, k.instead_of)) {
      if (n && !k.required)
        r.problem(n, full, "and " + std::string(table) + "." + std::string(k.instead_of) + " both given: give one");
    } else if (r.read(t, k, target)) {
      set.push_back(k.key);
    }
  }
  return set;
}

bool contains(const std::vector<std::string_view>& keys, std::string_view key) {
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

// Whether every size of the shape (radius, or width, length and height) was set.
bool has_all_sizes(const std::vector<std::string_view>& set, physics::ShapeKind kind) {
  for (const auto& k : scene_keys())
    if (k.shapes != ShapeFit::any && fits(k.shapes, kind) && !contains(set, k.key)) return false;
  return true;
}

// Applies `table.key=value` overrides; the value is read as TOML, or as a bare string.
std::map<std::string, std::string> apply_overrides(toml::table& root, const std::vector<std::string>& overrides,
                                                   std::vector<ConfigProblem>& problems) {
  std::map<std::string, std::string> where;
  for (const auto& o : overrides) {
    const std::string flag = "--set " + o;
    const auto eq = o.find('=');
    const std::string path = o.substr(0, eq);
    const auto dot = path.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot == 0 || dot + 1 == path.size() ||
        path.find('.', dot + 1) != std::string::npos) {
      problems.push_back({"--set", "'" + o + "'", "is not of the form table.key=value (e.g. shaking.frequency=2.5)"});
      continue;
    }
    const std::string tname = path.substr(0, dot), key = path.substr(dot + 1);
    const std::string value = o.substr(eq + 1);
    toml::table parsed;
    try {
      parsed = toml::parse("v = " + value);
    } catch (const toml::parse_error&) {
      parsed = toml::table{{"v", value}};  // a bare word such as `box`
    }
    toml::node* target = root.get(tname);
    if (!target) {
      target = &root.insert_or_assign(tname, toml::table{}).first->second;
      // A table the file does not have: problems with the table itself (an unknown table
      // name) are the flag's, like those of its keys.
      where.emplace(tname, flag);
    }
    if (!target->is_table()) {
      problems.push_back({flag, tname, "is not a table"});
      continue;
    }
    parsed.get("v")->visit([&](auto& v) { target->as_table()->insert_or_assign(key, v); });
    where[path] = flag;
  }
  return where;
}

// The implied sine of a PGA and a PGV within the sine's own limits (scene_keys.hpp), or the
// problem, keyed `key`.
std::optional<std::string> implied_sine_problem(const physics::Shaking& s) {
  const Range amp = limit(scene_limits::amplitude), freq = limit(scene_limits::frequency);
  if (!amp.contains(s.amplitude))
    return "gives the implied sine's A = PGV^2 / PGA = " + fmt(s.amplitude) + " m, violates " + amp.text("amplitude");
  if (!freq.contains(s.frequency))
    return "gives the implied sine's f = PGA / (2 pi PGV) = " + fmt(s.frequency) + " Hz, violates " +
           freq.text("frequency");
  return std::nullopt;
}

// A sine's or a PGA and PGV's [shaking]: the keys of a record's reading, scaling and window
// (only_with = "record" in the key table) are refused.
void refuse_record_keys(Reader& r, const toml::table& sh) {
  for (const auto& k : scene_keys())
    if (k.only_with == "record" && r.node(&sh, k.key))
      r.problem(r.node(&sh, k.key), "shaking." + std::string(k.key),
                "applies to a record only (shaking.record = \"path\")");
}

void read_pga_pgv(Reader& r, const toml::table& sh, LoadedScene& out) {
  for (const char* k : {"amplitude", "frequency"})
    if (r.node(&sh, k))
      r.problem(r.node(&sh, k), std::string("shaking.") + k,
                "and shaking.pga/pgv both given: give a sine (amplitude, frequency) or pga and pgv");
  refuse_record_keys(r, sh);
  auto pga = r.number(&sh, "shaking", "pga", true);
  auto pgv = r.number(&sh, "shaking", "pgv", true);
  auto duration = r.number(&sh, "shaking", "duration", false);
  if (!pga || !pgv) return;
  physics::Shaking s = physics::implied_sine(*pga * standard_gravity, *pgv);
  s.duration = duration;
  if (auto p = implied_sine_problem(s))
    return r.problem(r.node(&sh, "pgv"), "shaking.pgv", "= " + fmt(*pgv) + " m/s with pga = " + fmt(*pga) + " g " + *p);
  out.scene.shaking = s;
  out.implied_sine_note = "PGA " + fmt(*pga, 4) + " g and PGV " + fmt(*pgv, 4) +
                          " m/s imply the sine A = PGV^2 / PGA = " + fmt(s.amplitude, 4) +
                          " m, f = PGA / (2 pi PGV) = " + fmt(s.frequency, 4) + " Hz (omega = " + fmt(s.omega(), 4) +
                          " rad/s)";
  if (s.gamma() > 1.0)
    out.warnings.push_back(r.where(r.node(&sh, "pga"), "shaking.pga") + ": Gamma = PGA / g = " + fmt(s.gamma(), 4) +
                           " > 1: grains leave contact (ballistic jumps); allowed, but beyond the paper's model");
}

// [shaking] record = "path": read, windowed and scaled here, so that a bad record is reported
// with the scene's other problems (the record's own lines for its defects). A path from the
// file is relative to the scene's directory; one from a flag (--motion, --set) to the working
// directory.
void read_record(Reader& r, const toml::table& sh, const std::string& source, LoadedScene& out) {
  const toml::node* rec = r.node(&sh, "record");
  for (const char* k : {"amplitude", "frequency", "pga", "pgv", "duration"})
    if (r.node(&sh, k))
      r.problem(
          r.node(&sh, k), std::string("shaking.") + k,
          "and shaking.record both given: a record gives its own peak and length (scale it with scale or target_pga, "
          "cut it with start, end or window)");
  const auto path = r.string(&sh, "shaking", "record", true, "a path to an AT2, CSV or two-column file");
  MotionReadOptions read;
  if (auto f = r.string(&sh, "shaking", "record_format", false, motion_format_names.choices())) {
    read.format = motion_format_names.parse(*f);
    if (!read.format)
      r.problem(r.node(&sh, "record_format"), "shaking.record_format",
                "= '" + *f + "' is not one of " + motion_format_names.choices());
  }
  if (auto u = r.string(&sh, "shaking", "record_units", false, acceleration_unit_choices)) {
    if (!acceleration_unit(*u))
      r.problem(r.node(&sh, "record_units"), "shaking.record_units",
                "= '" + *u + "' is not one of " + acceleration_unit_choices);
    else
      read.units = *u;
  }
  read.dt = r.number(&sh, "shaking", "record_dt", false);
  motion::MotionCut cut;
  cut.scale = r.number(&sh, "shaking", "scale", false);
  cut.target_pga = r.number(&sh, "shaking", "target_pga", false);
  cut.start = r.number(&sh, "shaking", "start", false);
  cut.end = r.number(&sh, "shaking", "end", false);
  if (cut.scale && cut.target_pga)
    r.problem(r.node(&sh, "target_pga"), "shaking.target_pga", "and shaking.scale both scale the record: give one");
  if (auto w = r.string(&sh, "shaking", "window", false, "d5-95")) {
    if (*w != "d5-95")
      r.problem(r.node(&sh, "window"), "shaking.window", "= '" + *w + "' is not one of d5-95");
    else if (cut.start || cut.end)
      r.problem(r.node(&sh, "window"), "shaking.window", "and shaking.start/end both cut the record: give one");
    else
      cut.d5_95 = true;
  }
  if (cut.start && cut.end && !(*cut.start < *cut.end))
    r.problem(r.node(&sh, "end"), "shaking.end",
              "= " + fmt(*cut.end) + " violates end > start = " + fmt(*cut.start) + " (s)");
  if (!path || !r.problems.empty()) return;
  SceneRecord sr;
  sr.where = r.where(rec, "shaking.record");
  namespace fs = std::filesystem;
  const bool from_flag = sr.where.rfind("--", 0) == 0;
  const fs::path given(*path);
  sr.path =
      given.is_absolute() || from_flag ? *path : (fs::path(source).parent_path() / given).lexically_normal().string();
  try {
    sr.loaded = read_motion(sr.path, read);
  } catch (const IoError& e) {
    throw IoError(sr.path, "cannot be read (no such file, or no permission): shaking.record at " + sr.where +
                               (from_flag ? "" : ", relative to the scene's directory"));
  } catch (const ConfigError& e) {
    for (const auto& p : e.problems())
      r.problems.push_back({p.where.empty() ? sr.where : p.where, p.key.empty() ? "shaking.record" : p.key, p.message});
    return;
  }
  try {
    sr.prepared = motion::prepare(sr.loaded.motion, cut);
  } catch (const ConfigError& e) {
    // The window or the scale does not fit this record: the key's own line.
    for (const auto& p : e.problems()) {
      const std::string key = p.key == "window" ? (cut.d5_95 ? "window" : cut.end ? "end" : "start") : p.key;
      r.problem(r.node(&sh, key), "shaking." + key,
                (p.key == "window" ? "cuts the record to nothing: " : "") + p.message + " (record " + sr.path + ")");
    }
    return;
  }
  const auto& m = sr.prepared.motion;
  for (double x : m.a) sr.pga = std::max(sr.pga, std::abs(x));
  for (double v : motion::baseline_correct(m).v) sr.pgv = std::max(sr.pgv, std::abs(v));
  if (!(sr.pga > 0.0 && sr.pgv > 0.0))
    return r.problem(rec, "shaking.record",
                     "= '" + sr.path + "' has no motion (PGA = " + fmt(sr.pga) + " m/s^2, PGV = " + fmt(sr.pgv) +
                         " m/s): nothing shakes");
  physics::Shaking s = physics::implied_sine(sr.pga, sr.pgv);
  s.duration = m.duration();
  if (s.gamma() > scene_limits::gamma_max)
    return r.problem(
        rec, "shaking.record",
        "= '" + sr.path + "' has PGA/g = " + fmt(s.gamma(), 4) + ", violates Gamma <= " + fmt(scene_limits::gamma_max));
  if (auto p = implied_sine_problem(s)) return r.problem(rec, "shaking.record", "= '" + sr.path + "' " + *p);
  if (s.gamma() > 1.0)
    out.warnings.push_back(sr.where + ": the record's PGA/g = " + fmt(s.gamma(), 4) +
                           " > 1: grains leave contact (ballistic jumps); allowed, but beyond the paper's model");
  out.scene.shaking = s;
  out.record = std::move(sr);
}

// [medium]: the key table's keys, and grains heavier than the pore fluid (scene_keys.hpp).
const toml::table* read_medium(Reader& r, const toml::table& root, LoadedScene& out) {
  const auto* med = r.table("medium");
  if (!med && !r.node(&root, "medium")) r.problem(nullptr, "medium", "table is missing");
  r.allow_only(med, "medium", table_keys("medium"));
  read_keys(r, med, "medium", scene_keys(), out.scene);
  if (r.node(med, "grain_density"))
    for (const auto& p : relation_problems(out.scene.medium, 0.0))
      if (p.key == "medium.fluid_density") r.problem(r.node(med, "fluid_density"), p.key, p.message);
  return med;
}

struct IntruderRead {
  const toml::table* table = nullptr;
  std::optional<physics::ShapeKind> kind;  // absent: intruder.shape missing or unknown
  bool shape_ok = false;                   // every size read, and a finite, positive volume
};

// intruder.immersed_fraction or initial_depth (one of them) as h0, within the shape.
void read_initial_depth(Reader& r, const IntruderRead& i, LoadedScene& out) {
  auto& in = out.scene.intruder;
  const toml::node* frac_node = r.node(i.table, "immersed_fraction");
  const toml::node* depth_node = r.node(i.table, "initial_depth");
  if (frac_node && depth_node)
    return r.problem(depth_node, "intruder.initial_depth", "and intruder.immersed_fraction both given: give one");
  if (!i.shape_ok) return;
  if (frac_node) {
    if (auto f = r.number(i.table, "intruder", "immersed_fraction", false))
      in.initial_depth = physics::depth_for_immersed_volume(in.shape, *f * physics::volume(in.shape));
  } else if (depth_node) {
    if (auto h0 = r.number(i.table, "intruder", "initial_depth", initial_depth_range(in.shape), false, "m"))
      in.initial_depth = *h0;
  }
  for (const auto& p : relation_problems(out.scene.medium, in.initial_depth))
    if (p.key == "intruder.initial_depth") r.problem(depth_node ? depth_node : frac_node, p.key, p.message);
}

// [intruder]: the shape first, since it decides which sizes apply; then the key table's keys.
IntruderRead read_intruder(Reader& r, const toml::table& root, LoadedScene& out) {
  using physics::ShapeKind;
  auto& in = out.scene.intruder;
  IntruderRead i;
  i.table = r.table("intruder");
  if (!i.table && !r.node(&root, "intruder")) r.problem(nullptr, "intruder", "table is missing");
  r.allow_only(i.table, "intruder", table_keys("intruder"));
  if (auto s = r.string(i.table, "intruder", "shape", true, physics::shape_names.choices())) {
    i.kind = physics::shape_names.parse(*s);
    if (!i.kind)
      r.problem(r.node(i.table, "shape"), "intruder.shape",
                "= '" + *s + "' is not a shape: one of " + physics::shape_names.choices());
  }
  const auto sized = read_keys(r, i.table, "intruder", scene_keys(), out.scene, i.kind);
  i.shape_ok = i.kind && has_all_sizes(sized, *i.kind);
  // Within those ranges V and the largest waterline are finite and positive; checked anyway,
  // since everything downstream divides by them.
  if (i.shape_ok) {
    in.shape.kind = *i.kind;
    const double v = physics::volume(in.shape), s_max = physics::max_waterline_area(in.shape);
    if (!(v > 0.0 && std::isfinite(v) && s_max > 0.0 && std::isfinite(s_max))) {
      r.problem(r.node(i.table, i.kind == ShapeKind::box ? "width" : "radius"), "intruder.shape",
                "gives volume V = " + fmt(v) + ", violates 0 < V < inf");
      i.shape_ok = false;
    }
  }
  read_initial_depth(r, i, out);
  return i;
}

// [shaking] as a sine: amplitude and frequency, and an optional duration.
void read_sine(Reader& r, const toml::table& sh, LoadedScene& out) {
  refuse_record_keys(r, sh);
  physics::Shaking s;
  auto a = r.number(&sh, "shaking", "amplitude", true);
  auto f = r.number(&sh, "shaking", "frequency", true);
  s.duration = r.number(&sh, "shaking", "duration", false);
  if (!a || !f) return;
  s.amplitude = *a;
  s.frequency = *f;
  if (const auto p = gamma_problem(s.amplitude, s.frequency))
    return r.problem(r.node(&sh, "amplitude"), p->key, p->message);
  out.scene.shaking = s;
  if (s.gamma() > 1.0)
    out.warnings.push_back(r.where(r.node(&sh, "amplitude"), "shaking.amplitude") +
                           ": Gamma = A (2 pi f)^2 / g = " + fmt(s.gamma(), 4) +
                           " > 1: grains leave contact (ballistic jumps); allowed, but beyond the paper's model");
}

// [shaking], optional: without it only thresholds are available. One of three forms: a
// sine (amplitude, frequency), an engineer's two numbers (pga, pgv: their implied sine), or
// a record (record = "path", with its format, units, scale and window).
void read_shaking(Reader& r, const std::string& source, LoadedScene& out) {
  const auto* sh = r.table("shaking");
  if (!sh) return;
  r.allow_only(sh, "shaking", table_keys("shaking"));
  if (r.node(sh, "record"))
    read_record(r, *sh, source, out);
  else if (r.node(sh, "pga") || r.node(sh, "pgv"))
    read_pga_pgv(r, *sh, out);
  else
    read_sine(r, *sh, out);
}

// [drag]: the law by name, then the key table's keys; where drag.constant was set.
void read_drag(Reader& r, LoadedScene& out) {
  const auto* dr = r.table("drag");
  if (!dr) return;
  r.allow_only(dr, "drag", table_keys("drag"));
  std::string laws;
  for (const auto& l : physics::drag_laws()) laws += (laws.empty() ? "" : " | ") + std::string(l.name);
  if (auto s = r.string(dr, "drag", "law", false, laws)) {
    bool found = false;
    for (const auto& l : physics::drag_laws())
      if (l.name == *s) out.scene.drag.law = l.name, found = true;
    if (!found) r.problem(r.node(dr, "law"), "drag.law", "= '" + *s + "' is not a drag law: one of " + laws);
  }
  if (contains(read_keys(r, dr, "drag", scene_keys(), out.scene), "constant"))
    out.drag_origin = r.where(r.node(dr, "constant"), "drag.constant");
}

// Values allowed but plausible only in another unit: warned, not refused.
void warn_unit_slips(Reader& r, const toml::table& root, const toml::table* med, const toml::table* itr,
                     LoadedScene& out) {
  const auto warn = [&](const toml::table* t, const char* tname, const char* key, double x) {
    if (t && r.node(t, key))
      if (auto w = unit_warning(tname, key, x))
        out.warnings.push_back(r.where(r.node(t, key), std::string(tname) + "." + key) + ": " + *w);
  };
  const auto& m = out.scene.medium;
  warn(med, "medium", "grain_density", m.grain_density);
  if (m.saturated) warn(med, "medium", "fluid_density", m.fluid_density);  // a dry medium's air is light
  warn(itr, "intruder", "density", out.scene.intruder.density);
  const auto* sh = root.get("shaking") ? root.get("shaking")->as_table() : nullptr;
  if (sh && out.scene.shaking) {
    warn(sh, "shaking", "amplitude", out.scene.shaking->amplitude);
    warn(sh, "shaking", "frequency", out.scene.shaking->frequency);
  }
}

// [solver]: the model and integrator by name, with where they were set; then the key table's.
void read_solver(Reader& r, LoadedScene& out) {
  const auto* so = r.table("solver");
  if (!so) return;
  auto& o = out.solver;
  r.allow_only(so, "solver", table_keys("solver"));
  if (auto s = r.string(so, "solver", "model", false, "auto | " + sinking::model_names.choices())) {
    o.model = *s;
    o.model_origin = {r.where(r.node(so, "model"), "solver.model"), "solver.model"};
  }
  if (auto s = r.string(so, "solver", "integrator", false, "auto | " + sinking::integrator_choices())) {
    o.integrator = *s;
    o.integrator_origin = {r.where(r.node(so, "integrator"), "solver.integrator"), "solver.integrator"};
  }
  read_keys(r, so, "solver", solver_keys(), o);
  // Names are checked against the registries here, so a typo names the file and line.
  for (const auto& p : o.problems()) r.problem(r.node(so, p.key), "solver." + p.key, p.message);
}

// [dem], DEM scenes only: the grains and contacts; medium and intruder come from above.
void read_dem(Reader& r, const IntruderRead& i, LoadedScene& out) {
  const auto* dm = r.table("dem");
  if (!dm) return;
  dem::DemScene d;
  r.allow_only(dm, "dem", table_keys("dem"));
  read_keys(r, dm, "dem", dem_keys(), d);
  const auto& m = out.scene.medium;
  d.grain_density = m.grain_density;
  d.fluid_density = m.fluid_density;
  d.friction = m.friction;
  d.saturated = m.saturated;
  d.intruder_radius = out.scene.intruder.shape.radius;
  d.intruder_density = out.scene.intruder.density;
  if (i.kind && *i.kind != physics::ShapeKind::disc)
    r.problem(r.node(i.table, "shape"), "intruder.shape",
              "must be \"disc\" in a scene with a [dem] table (the DEM is 2D)");
  else if (r.problems.empty())
    for (const auto& p : d.problems()) r.problem(r.node(dm, p.key), "dem." + p.key, p.message);
  out.dem = d;
}

LoadedScene read(const toml::table& root, const std::string& source, std::map<std::string, std::string> overridden,
                 std::vector<ConfigProblem> problems) {
  LoadedScene out;
  out.source = source;
  Reader r(source, root, std::move(overridden));
  r.problems = std::move(problems);
  const auto tables = key_tables();
  r.allow_only({tables.begin(), tables.end()});
  const auto* med = read_medium(r, root, out);
  const IntruderRead intruder = read_intruder(r, root, out);
  read_shaking(r, source, out);
  read_drag(r, out);
  warn_unit_slips(r, root, med, intruder.table, out);
  // Gamma_GEL_im < 0: the intruder floats off h0 (scene_keys.hpp), refused with why.
  if (intruder.shape_ok && r.node(intruder.table, "density") && r.problems.empty())
    if (const auto p = buoyancy_problem(out.scene.medium, out.scene.intruder))
      r.problem(r.node(intruder.table, "density"), p->key, p->message);
  read_solver(r, out);
  read_dem(r, intruder, out);
  if (!r.problems.empty()) throw ConfigError(std::move(r.problems));
  return out;
}

}  // namespace

LoadedScene parse_scene(std::string_view text, const std::string& source, const std::vector<std::string>& overrides) {
  SceneSources sources;
  sources.overrides = overrides;
  return parse_scene(text, source, sources);
}

LoadedScene parse_scene(std::string_view text, const std::string& source, const SceneSources& sources) {
  const auto& overrides = sources.overrides;
  toml::table root = parse_toml(text, source);
  std::vector<ConfigProblem> problems;
  // --motion replaces the scene's whole [shaking] (before --set, which may then scale it).
  if (!sources.motion.empty()) root.insert_or_assign("shaking", toml::table{{"record", sources.motion}});
  auto where = apply_overrides(root, overrides, problems);
  if (!sources.motion.empty()) {
    where.emplace("shaking.record", sources.motion_flag + " " + sources.motion);
    where.emplace("shaking", sources.motion_flag + " " + sources.motion);
  }
  LoadedScene loaded = read(root, source, std::move(where), std::move(problems));
  // A key set twice keeps the last value, as a TOML reader would refuse to: say so, since the
  // first was likely meant too (a script's default and a user's value, say).
  std::map<std::string, std::vector<std::string>> values;
  for (const auto& o : overrides)
    if (const auto eq = o.find('='); eq != std::string::npos) values[o.substr(0, eq)].push_back(o.substr(eq + 1));
  for (const auto& [key, v] : values)
    if (v.size() > 1)
      loaded.warnings.push_back("--set " + key + " is given " + std::to_string(v.size()) + " times: the last, " +
                                v.back() + ", is used");
  return loaded;
}

LoadedScene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  SceneSources sources;
  sources.overrides = overrides;
  return load_scene(path, sources);
}

LoadedScene load_scene(const std::string& path, const SceneSources& sources) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ConfigError(path, "", "is a directory, not a scene file");
  std::ifstream in(path, std::ios::binary);
  // A file that cannot be opened is an I/O failure (exit 4); a file whose content is wrong is
  // bad input (exit 2).
  if (!in) throw IoError(path, "cannot be read (no such file, or no permission)");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw IoError(path, "cannot be read");
  return parse_scene(text.str(), path, sources);
}

}  // namespace liquefy::io
