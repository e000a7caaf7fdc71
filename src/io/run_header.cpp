#include "liquefy/io/run_header.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "liquefy/core/error.hpp"
#include "liquefy/core/hash.hpp"
#include "liquefy/core/units.hpp"

namespace liquefy::io {
namespace k = analysis::header_key;

namespace {

std::string hex64(std::uint64_t x) { return "0x" + hex16(x); }

// The shortest text that reads back as x, with a '.' or an exponent so TOML sees a float.
std::string toml_float(double x) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  std::string s(buf, ec == std::errc() ? end : buf);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// The allowed range of a header number, and its text in messages: "0 < bed.porosity < 1".
struct Range {
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  [[nodiscard]] bool contains(double x) const { return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi); }
  [[nodiscard]] std::string text(const std::string& key) const {
    std::string s;
    if (std::isfinite(lo)) s += fmt(lo) + (lo_open ? " < " : " <= ");
    s += key;
    if (std::isfinite(hi)) s += (hi_open ? " < " : " <= ") + fmt(hi);
    if (!std::isfinite(lo) && !std::isfinite(hi)) s += " finite";
    return s;
  }
};
constexpr double inf = std::numeric_limits<double>::infinity();
const Range any_finite{};
const Range at_least_zero{0.0, inf, false, false};
const Range above_zero{0.0, inf, true, false};
const Range inside_unit{0.0, 1.0, true, true};

// Reads the typed fields out of the metadata, collecting every problem at its header line.
class HeaderReader {
 public:
  explicit HeaderReader(const analysis::Trajectory& t) : t_(t) { h_.source = t.source; }

  std::optional<double> number(const char* key, const Range& range, const std::string& none = "") {
    const auto* s = text(key);
    if (!s) return std::nullopt;
    if (!none.empty() && *s == none) return std::nullopt;
    double x = 0.0;
    const auto [end, ec] = std::from_chars(s->data(), s->data() + s->size(), x);
    if (s->empty() || ec != std::errc() || end != s->data() + s->size() || !std::isfinite(x)) {
      problem(key, "= '" + *s + "' is not a number (" + range.text(key) + (none.empty() ? "" : ", or " + none) + ")");
      return std::nullopt;
    }
    if (!range.contains(x)) {
      problem(key, "= " + *s + " violates " + range.text(key));
      return std::nullopt;
    }
    return x;
  }
  std::optional<long> integer(const char* key, long lo, const std::string& none = "") {
    const auto* s = text(key);
    if (!s || (!none.empty() && *s == none)) return std::nullopt;
    long x = 0;
    const auto [end, ec] = std::from_chars(s->data(), s->data() + s->size(), x);
    if (s->empty() || ec != std::errc() || end != s->data() + s->size() || x < lo) {
      problem(key, "= '" + *s + "' is not an integer >= " + std::to_string(lo) + (none.empty() ? "" : ", or " + none));
      return std::nullopt;
    }
    return x;
  }
  // true | false, optionally followed by words in parentheses ("false (lateral walls only)").
  std::optional<bool> boolean(const char* key) {
    const auto* s = text(key);
    if (!s) return std::nullopt;
    const std::string word = s->substr(0, s->find(' '));
    const bool tail_ok = word.size() == s->size() || s->compare(word.size(), 2, " (") == 0;
    if (tail_ok && word == "true") return true;
    if (tail_ok && word == "false") return false;
    problem(key, "= '" + *s + "' is not true | false");
    return std::nullopt;
  }
  std::optional<std::uint64_t> hash(const char* key, int base, const std::string& form) {
    const auto* s = text(key);
    if (!s) return std::nullopt;
    std::string_view v(*s);
    if (base == 16 && v.starts_with("0x")) v.remove_prefix(2);
    std::uint64_t x = 0;
    const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x, base);
    if (v.empty() || ec != std::errc() || end != v.data() + v.size()) {
      problem(key, "= '" + *s + "' is not " + form);
      return std::nullopt;
    }
    return x;
  }
  [[nodiscard]] const std::string* text(const std::string& key) const {
    const auto it = t_.meta.find(key);
    return it == t_.meta.end() ? nullptr : &it->second;
  }
  void problem(const std::string& key, std::string message) {
    problems_.push_back({h_.where(key), key, std::move(message)});
  }
  analysis::RunHeader& header() { return h_; }
  std::vector<ConfigProblem>& problems() { return problems_; }

 private:
  const analysis::Trajectory& t_;
  analysis::RunHeader h_;
  std::vector<ConfigProblem> problems_;
};

// `# motion_file:` and `# motion:` (both written together).
analysis::RunMotion read_motion(HeaderReader& r) {
  analysis::RunMotion m;
  if (const auto* f = r.text(k::motion_file))
    m.file = *f;
  else
    r.problem(k::motion_file, "is missing: the header has '# motion:' without the '# motion_file: PATH' line above it");
  if (!r.text(k::motion_hash))
    r.problem(k::motion_hash, "is missing: the header has '# motion_file:' without '# motion: fnv1a64 = 0x...'");
  m.fnv1a64 = r.hash(k::motion_hash, 16, "0x followed by 16 hex digits").value_or(0);
  m.factor = r.number("motion.factor", above_zero).value_or(1.0);
  if (const auto* w = r.text("motion.window")) m.window = *w;
  m.samples = r.integer("motion.samples", 2).value_or(0);
  m.dt = r.number("motion.dt_s", above_zero).value_or(0.0);
  m.pga = r.number("motion.pga_m_s2", at_least_zero).value_or(0.0);
  m.pgv = r.number("motion.pgv_m_s", at_least_zero).value_or(0.0);
  m.arias = r.number("motion.arias_m_s", at_least_zero).value_or(0.0);
  m.d5_95 = r.number("motion.d5_95_s", at_least_zero).value_or(0.0);
  return m;
}

}  // namespace

std::uint64_t fnv1a64(std::string_view text) { return Fnv1a().text(text).digest(); }

std::vector<std::string> run_header_lines(const analysis::RunHeader& h) {
  std::vector<std::string> out;
  const auto num = [](const std::optional<double>& x, int digits) { return x ? fmt(*x, digits) : std::string("?"); };
  const auto flag = [](bool b) { return std::string(b ? "true" : "false"); };
  if (h.scene) out.push_back("scene: " + *h.scene);
  if (h.seed) out.push_back("seed: " + std::to_string(*h.seed));
  out.push_back("shaking: amplitude_m = " + num(h.amplitude, 9) + ", frequency_Hz = " + num(h.frequency, 9) +
                ", duration_s = " + num(h.duration, 9) + ", gamma = " + num(h.gamma, 6) +
                ", pgv_m_s = " + num(h.pgv, 6));
  out.push_back("bed: count = " + (h.count ? std::to_string(*h.count) : std::string("?")) +
                ", porosity = " + num(h.porosity, 6) + ", water_level_m = " + num(h.water_level, 9) +
                ", saturated = " + flag(h.saturated.value_or(true)));
  out.push_back("intruder: radius_m = " + num(h.radius, 9) + ", density_kg_m3 = " + num(h.density, 9) +
                ", h0_m = " + num(h.h0, 9) + ", h0_level_m = " + num(h.h0_level, 9) +
                ", h_iso_m = " + (h.h_iso ? fmt(*h.h_iso, 9) : "none"));
  out.push_back(
      "h: h_m and h0_m below the bed surface beside the intruder (the mean highest grain centre in columns 2 "
      "r_mean wide from 1 to 3 intruder radii either side of its centre); h_level_m and h0_level_m below the "
      "fixed water level");
  if (const auto& r = h.rest)
    out.push_back("rest: rested = " + flag(r->rested) + ", intruder_ke_J = " + num(r->intruder_ke, 6) +
                  ", intruder_threshold_J = " + num(r->intruder_threshold, 6) +
                  ", grains_ke_J = " + num(r->grains_ke, 6) + ", grains_threshold_J = " + num(r->grains_threshold, 6) +
                  ", settle_time_s = " + num(r->settle_time, 6) + ", packing_rows_unrested = " +
                  (r->packing_rows_unrested ? std::to_string(*r->packing_rows_unrested) : std::string("unknown")));
  if (h.floor_moves)
    out.push_back(std::string("floor_moves: ") + (*h.floor_moves ? "true" : "false (lateral walls only)"));
  out.push_back("dt_s = " + num(h.dt, 6) + ", output_interval_s = " + num(h.output_interval, 6) +
                ", accel_window_s = " + num(h.accel_window, 6));
  if (const auto& a = h.accel) {
    // The G.E.L. statistic (analyze, phase and fit read sd_m_s2 from here) to 17 digits, so
    // what they read back classifies exactly as the run did; then its sensitivity to the
    // window: sd_<W>ms_m_s2 over a window of W ms.
    std::string line = "accel: sd_m_s2 = " + fmt(a->sd, 17) + ", sample_s = " + num(a->sample_interval, 6) +
                       ", window_s = " + num(a->window, 6) +
                       ", accelerations = " + (a->accelerations ? std::to_string(*a->accelerations) : std::string("?"));
    for (std::size_t i = 0; i < a->windows.size() && i < a->sds.size(); ++i)
      line += ", sd_" + std::to_string(std::lround(1000.0 * a->windows[i])) + "ms_m_s2 = " + fmt(a->sds[i], 9);
    out.push_back(line);
  }
  if (const auto& m = h.motion) {
    out.push_back("motion_file: " + m->file);
    out.push_back(
        "motion: fnv1a64 = " + hex64(m->fnv1a64) + ", factor = " + fmt(m->factor, 9) + ", window = " + m->window +
        ", samples = " + std::to_string(m->samples) + ", dt_s = " + fmt(m->dt, 9) + ", pga_m_s2 = " + fmt(m->pga, 9) +
        ", pgv_m_s = " + fmt(m->pgv, 9) + ", arias_m_s = " + fmt(m->arias, 9) + ", d5_95_s = " + fmt(m->d5_95, 9) +
        ", baseline = linear-in-velocity; the walls followed this record (shaking: above is its equivalent sine)");
  }
  if (h.stopped_early) out.push_back("stopped early: " + *h.stopped_early);
  if (const auto& e = h.effective_scene) {
    std::vector<std::string> block;
    std::istringstream in(e->toml);
    for (std::string l; std::getline(in, l);) block.push_back(l.empty() ? "|" : "| " + l);
    out.push_back("effective_scene: fnv1a64 = " + hex64(e->fnv1a64) + ", lines = " + std::to_string(block.size()));
    out.insert(out.end(), block.begin(), block.end());
  }
  return out;
}

analysis::RunHeader parse_run_header(const analysis::Trajectory& t,
                                     const std::vector<std::pair<int, std::string>>& scene_block) {
  HeaderReader r(t);
  auto& h = r.header();
  h.lines = t.meta_line;
  if (const auto* s = r.text(k::scene)) h.scene = *s;
  h.seed = r.hash(k::seed, 10, "a seed (an integer >= 0)");
  h.amplitude = r.number(k::amplitude, at_least_zero);
  h.frequency = r.number(k::frequency, above_zero);
  h.duration = r.number(k::duration, above_zero);
  h.gamma = r.number(k::gamma, at_least_zero);
  h.pgv = r.number(k::pgv, at_least_zero);
  h.count = r.integer(k::count, 0);
  h.porosity = r.number(k::porosity, inside_unit);
  h.water_level = r.number(k::water_level, any_finite);
  h.saturated = r.boolean(k::saturated);
  h.radius = r.number(k::radius, above_zero);
  h.density = r.number(k::density, above_zero);
  h.h0 = r.number(k::h0, any_finite);
  h.h0_level = r.number(k::h0_level, any_finite);
  if (r.text(k::h_iso)) {
    h.h_iso_given = true;
    h.h_iso = r.number(k::h_iso, any_finite, "none");
  }
  if (r.text(k::rested)) {
    analysis::RunRest rest;
    rest.rested = r.boolean(k::rested).value_or(true);
    rest.intruder_ke = r.number("rest.intruder_ke_J", at_least_zero);
    rest.intruder_threshold = r.number("rest.intruder_threshold_J", at_least_zero);
    rest.grains_ke = r.number("rest.grains_ke_J", at_least_zero);
    rest.grains_threshold = r.number("rest.grains_threshold_J", at_least_zero);
    rest.settle_time = r.number("rest.settle_time_s", at_least_zero);
    rest.packing_rows_unrested = r.integer("rest.packing_rows_unrested", 0, "unknown");
    h.rest = rest;
  }
  h.floor_moves = r.boolean(k::floor_moves);
  h.dt = r.number(k::dt, above_zero);
  h.output_interval = r.number(k::output_interval, above_zero);
  h.accel_window = r.number(k::accel_window, at_least_zero);
  if (r.text(k::accel_sd)) {
    analysis::RunAccel a;
    a.sd = r.number(k::accel_sd, at_least_zero).value_or(0.0);
    a.sample_interval = r.number("accel.sample_s", above_zero);
    a.window = r.number("accel.window_s", at_least_zero);
    a.accelerations = r.integer("accel.accelerations", 0);
    // sd_<W>ms_m_s2, in the order of W.
    std::vector<std::pair<long, std::string>> windows;
    for (const auto& [key, value] : t.meta)
      if (key.starts_with("accel.sd_") && key.ends_with("ms_m_s2")) {
        const std::string w = key.substr(9, key.size() - 9 - 7);
        long ms = 0;
        const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), ms);
        if (!w.empty() && ec == std::errc() && end == w.data() + w.size() && ms > 0) windows.emplace_back(ms, key);
      }
    std::sort(windows.begin(), windows.end());
    for (const auto& [ms, key] : windows)
      if (const auto sd = r.number(key.c_str(), at_least_zero))
        a.windows.push_back(1e-3 * static_cast<double>(ms)), a.sds.push_back(*sd);
    h.accel = a;
  }
  if (const auto* s = r.text(k::stopped_early)) h.stopped_early = *s;
  h.run_key = r.hash(k::run_key, 16, "a sweep key (16 hex digits)");
  if (r.text(k::motion_hash) || r.text(k::motion_file)) h.motion = read_motion(r);

  // The effective scene: its hash and line count must match the block under them.
  const bool announced = r.text(k::scene_hash) != nullptr;
  if (announced || !scene_block.empty()) {
    const auto hash = r.hash(k::scene_hash, 16, "0x followed by 16 hex digits");
    const auto lines = r.integer(k::scene_lines, 1);
    std::string toml;
    for (const auto& [line, text] : scene_block) toml += text + "\n";
    const std::uint64_t actual = fnv1a64(toml);
    const std::string block = scene_block.empty() ? std::string("no '# | ' lines")
                                                  : "lines " + std::to_string(scene_block.front().first) + "-" +
                                                        std::to_string(scene_block.back().first);
    if (!announced) {
      r.problem(k::scene_hash, "is missing: the header has effective-scene lines ('# | ', " + block +
                                   ") without the '# effective_scene: fnv1a64 = 0x..., lines = N' line above them");
    } else if (!r.text(k::scene_lines)) {
      r.problem(k::scene_lines, "is missing from the '# effective_scene:' line (the block's line count, >= 1)");
    } else if (hash && lines) {
      if (static_cast<std::size_t>(*lines) != scene_block.size() || *hash != actual)
        r.problem(k::scene_hash, "= " + hex64(*hash) + ", lines = " + std::to_string(*lines) +
                                     " does not match the effective scene under it (" + block + ": " +
                                     std::to_string(scene_block.size()) + " lines, fnv1a64 " + hex64(actual) +
                                     "): it was edited after the run, so the run's scene is unknown; restore "
                                     "the block, or remove it with this line to fall back to '# scene:'");
      else
        h.effective_scene = analysis::EffectiveScene{toml, actual, scene_block.front().first, scene_block.back().first};
    }
  }
  if (!r.problems().empty()) throw ConfigError(std::move(r.problems()));
  return h;
}

std::string effective_scene_toml(const dem::DemScene& d, const dem::ShakeSpec& shake, double porosity) {
  std::ostringstream s;
  const auto f = toml_float;
  s << "[medium]\n"
    << "grain_density = " << f(d.grain_density) << "  # kg/m^3\n"
    << "fluid_density = " << f(d.fluid_density) << "  # kg/m^3\n"
    << "porosity = " << f(porosity) << "  # 1, the bed's as packed (the DEM measures its own)\n"
    << "friction = " << f(d.friction) << "  # 1\n"
    << "saturated = " << (d.saturated ? "true" : "false") << "\n"
    << "[intruder]\n"
    << "shape = \"disc\"\n"
    << "radius = " << f(d.intruder_radius) << "  # m; it rests where the bed holds it: h0 in the header\n"
    << "density = " << f(d.intruder_density) << "  # kg/m^3\n";
  if (shake.record)  // no [shaking]: a record's file may not be where this CSV is read; its lines say which
    s << "# shaking: the record of the '# motion:' header lines drove the walls (fnv1a64 = "
      << hex64(shake.record->fnv1a64) << ", duration = " << f(shake.duration) << " s)\n";
  else
    s << "[shaking]\n"
      << "amplitude = " << f(shake.amplitude) << "  # m\n"
      << "frequency = " << f(shake.frequency) << "  # Hz\n"
      << "duration = " << f(shake.duration) << "  # s\n";
  s << "[dem]\n"
    << "count = " << d.count << "\n"
    << "grain_radius = " << f(d.grain_radius) << "  # m\n"
    << "radius_sd = " << f(d.radius_sd) << "  # 1\n"
    << "box_width = " << f(d.box_width) << "  # m\n"
    << "thickness = " << f(d.l()) << "  # m\n"
    << "stiffness = " << f(d.stiffness) << "  # N/m\n"
    << "damping = " << f(d.damping) << "  # N s/m\n"
    << "time_step = " << f(d.dt()) << "  # s\n";
  if (d.packing_time_step) s << "packing_time_step = " << f(*d.packing_time_step) << "  # s\n";
  s << "output_interval = " << f(d.output_interval) << "  # s\n"
    << "seed = " << d.seed << "\n"
    << "rest_energy = " << f(d.rest_energy) << "  # 1\n"
    << "accel_window = " << f(d.accel_window) << "  # s\n"
    << "settle_time = " << f(d.settle_time) << "  # s\n"
    << "floor_moves = " << (d.floor_moves ? "true" : "false") << "\n";
  return s.str();
}

analysis::EffectiveScene make_effective_scene(const std::string& toml) {
  // As the reader will see it: each line without trailing blanks (the CSV reader trims them),
  // each ended by a newline, so the hash written is the hash read.
  analysis::EffectiveScene e;
  std::istringstream in(toml);
  for (std::string line; std::getline(in, line);) {
    const auto last = line.find_last_not_of(" \t\r");
    e.toml += (last == std::string::npos ? std::string() : line.substr(0, last + 1)) + "\n";
  }
  e.fnv1a64 = fnv1a64(e.toml);
  return e;
}

std::optional<LoadedScene> run_scene_of(const analysis::RunHeader& h) {
  if (!h.effective_scene) return std::nullopt;
  const auto& e = *h.effective_scene;
  const std::string source = h.source + " (effective scene, header lines " + std::to_string(e.first_line) + "-" +
                             std::to_string(e.last_line) + ")";
  return parse_scene(e.toml, source);
}

std::string describe_scene(const LoadedScene& s) {
  if (!s.dem) return s.source;
  return "2D DEM, " + std::to_string(s.dem->count) + " grains, " + fmt(100.0 * s.dem->box_width, 3) + " cm box" +
         (s.dem->saturated ? "" : ", dry");
}

}  // namespace liquefy::io
