#include "liquefy/io/sweep.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "liquefy/analysis/run_header.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/core/hash.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/io/output.hpp"

namespace liquefy::io {
namespace fs = std::filesystem;

namespace {

std::optional<double> to_number(std::string_view s) {
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc{} || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t at; (at = s.find(sep, start)) != std::string::npos; start = at + 1)
    out.push_back(s.substr(start, at - start));
  out.push_back(s.substr(start));
  return out;
}

// Short, exact-enough, file-name-safe: 4 significant digits, no exponent where avoidable.
std::string tag(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

constexpr int max_grid_values = 10000;  // a grid larger than this is a typo, not a sweep

}  // namespace

std::vector<double> parse_grid(const std::string& flag, const std::string& spec, double lo, double hi) {
  const std::string range = "each value in [" + fmt(lo) + ", " + fmt(hi) + "]";
  const std::string form = "a value, a list 'a,b,c', or a range 'from:to:logN' or 'from:to:linN'";
  auto bad = [&](const std::string& why) { return ConfigError("", flag, "= '" + spec + "' " + why); };
  std::vector<double> values;
  const auto parts = split(spec, ':');
  if (parts.size() == 3) {
    const auto a = to_number(parts[0]), b = to_number(parts[1]);
    const std::string& kind = parts[2];
    const bool log = kind.rfind("log", 0) == 0, lin = kind.rfind("lin", 0) == 0;
    // 0 (rejected below) when the count is missing or not a number.
    const double n = kind.size() > 3 ? to_number(kind.substr(3)).value_or(0.0) : 0.0;
    if (!a || !b || !(log || lin) || n != std::floor(n) || n < 1 || n > max_grid_values)
      throw bad("is not " + form + " (N from 1 to " + std::to_string(max_grid_values) + ")");
    if (log && !(*a > 0 && *b > 0)) throw bad("is a log range: both ends must be > 0");
    const int count = static_cast<int>(n);
    for (int i = 0; i < count; ++i) {
      const double s = count == 1 ? 0.0 : static_cast<double>(i) / (count - 1);
      values.push_back(log ? *a * std::pow(*b / *a, s) : *a + (*b - *a) * s);
    }
    // The ends exactly as given, not as pow() rounds them.
    values.front() = *a;
    if (count > 1) values.back() = *b;
  } else if (parts.size() == 1) {
    for (const auto& item : split(spec, ',')) {
      const auto v = to_number(item);
      if (!v) throw bad("is not " + form + ": '" + item + "' is not a number");
      values.push_back(*v);
    }
    if (values.size() > max_grid_values) throw bad("has more than " + std::to_string(max_grid_values) + " values");
  } else {
    throw bad("is not " + form);
  }
  for (double v : values)
    if (!(v >= lo && v <= hi)) throw bad("has " + fmt(v) + ": " + range);
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  return values;
}

Shard parse_shard(const std::string& spec) {
  const auto parts = split(spec, '/');
  const auto i = parts.size() == 2 ? to_number(parts[0]) : std::nullopt;
  const auto n = parts.size() == 2 ? to_number(parts[1]) : std::nullopt;
  if (!i || !n || *i != std::floor(*i) || *n != std::floor(*n) || *n < 1 || *n > 1e6 || *i < 1 || *i > *n)
    throw ConfigError("", "--shard", "= '" + spec + "' is not I/N with whole numbers 1 <= I <= N <= 1000000");
  return {static_cast<int>(*i), static_cast<int>(*n)};
}

std::vector<SweepPoint> plan_sweep(const std::vector<double>& values, bool by_gamma,
                                   const std::vector<double>& frequencies, const std::vector<bool>& saturated,
                                   double duration) {
  std::vector<SweepPoint> plan;
  for (bool sat : saturated)
    for (double f : frequencies)
      for (double v : values) {
        const double w = 2.0 * pi * f;
        SweepPoint p;
        p.saturated = sat;
        p.shake = {by_gamma ? v * standard_gravity / (w * w) : v, f, duration};
        p.gamma = p.shake.amplitude * w * w / standard_gravity;
        p.name = std::string(sat ? "sat" : "dry") + (by_gamma ? "_g" : "_a") + tag(v) + "_f" + tag(f);
        plan.push_back(p);
      }
  return plan;
}

int parse_seeds(const std::string& spec) {
  const auto n = to_number(spec);
  if (!n || *n != std::floor(*n) || *n < 1 || *n > max_seeds)
    throw ConfigError(
        "", "--seeds",
        "= '" + spec + "' is not a whole number of realizations per point in [1, " + std::to_string(max_seeds) + "]");
  return static_cast<int>(*n);
}

std::vector<SweepPoint> with_seeds(const std::vector<SweepPoint>& plan, std::uint64_t first_seed, int count) {
  std::vector<SweepPoint> out;
  for (const auto& p : plan)
    for (int k = 0; k < count; ++k) {
      SweepPoint q = p;
      q.seed = first_seed + static_cast<std::uint64_t>(k);
      q.name += "_s" + std::to_string(*q.seed);
      out.push_back(std::move(q));
    }
  return out;
}

std::vector<SweepPoint> select_shard(const std::vector<SweepPoint>& plan, const Shard& shard) {
  std::vector<SweepPoint> out;
  for (std::size_t i = static_cast<std::size_t>(shard.index - 1); i < plan.size();
       i += static_cast<std::size_t>(shard.count))
    out.push_back(plan[i]);
  return out;
}

std::uint64_t sweep_key(const dem::DemScene& s, double duration) { return Fnv1a(s.run_key()).value(duration).digest(); }

std::uint64_t sweep_key(const dem::DemScene& s, const dem::ShakeSpec& shake) {
  const std::uint64_t k = sweep_key(s, shake.duration);
  return shake.record ? Fnv1a(k).value(shake.record->fnv1a64).digest() : k;
}

namespace {
// The motion columns: file, hash, factor, Arias, D5-95; empty for a sine run. A file name
// with a comma or a quote is quoted (RFC 4180).
std::string motion_cells(const std::optional<analysis::RunMotion>& m) {
  if (!m) return ",,,,";
  std::string file = m->file;
  if (file.find_first_of(",\"\n") != std::string::npos) {
    std::string q = "\"";
    for (char c : file) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    file = q + "\"";
  }
  return file + ",0x" + hex16(m->fnv1a64) + ',' + fmt(m->factor, 9) + ',' + fmt(m->arias, 9) + ',' + fmt(m->d5_95, 9);
}
}  // namespace

std::string IndexRow::csv() const {
  auto num = [](double v) { return fmt(v, 9); };
  // A finished run shorter than one shaking period has no regime (the rule analyze applies).
  const bool too_short = status == "done" && analysis::shorter_than_a_period(duration, frequency);
  const std::string shown_status = too_short ? "too_short" : status;
  const std::string shown_regime = too_short ? "too_short" : regime;
  return run + ',' + file + ',' + (saturated ? "true" : "false") + ',' + num(gamma) + ',' + num(amplitude) + ',' +
         num(frequency) + ',' + num(pgv) + ',' + num(duration) + ',' + shown_status + ',' + shown_regime + ',' +
         num(chi_final) + ',' + (h_final_over_iso ? num(*h_final_over_iso) : std::string()) + ',' + num(accel_sd) +
         ',' + num(dt) + ',' + std::to_string(particle_steps) + ',' + fmt(wall_s, 4) + ',' + std::to_string(seed) +
         ',' + motion_cells(motion);
}

RunFileInfo read_run_file_info(const std::string& csv_path) {
  RunFileInfo info;
  std::ifstream in(csv_path);
  for (std::string line; std::getline(in, line) && !line.empty() && line[0] == '#';) {
    if (line.rfind("# index: ", 0) == 0) info.index_row = line.substr(9);
    if (line.rfind("# seed: ", 0) == 0) {
      std::uint64_t v = 0;
      const std::string d = line.substr(8);
      const auto [end, ec] = std::from_chars(d.data(), d.data() + d.size(), v);
      if (ec == std::errc{} && end == d.data() + d.size()) info.seed = v;
    }
    if (line.rfind("# sweep: key = ", 0) == 0) {
      std::uint64_t k = 0;
      const std::string hex = line.substr(15);
      const auto [end, ec] = std::from_chars(hex.data(), hex.data() + hex.size(), k, 16);
      if (ec == std::errc{}) info.key = k;
    }
  }
  return info;
}

int write_sweep_index(const std::string& dir, const std::string& scene_source) {
  std::vector<std::string> rows;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().extension() != ".csv" || e.path().filename() == "index.csv") continue;
    auto info = read_run_file_info(e.path().string());
    if (!info.index_row) continue;
    // A run from before the seed column: its seed from its header (1, the default, if none).
    if (std::count(info.index_row->begin(), info.index_row->end(), ',') == index_columns_without_seed - 1)
      *info.index_row += ',' + std::to_string(info.seed.value_or(1));
    if (std::count(info.index_row->begin(), info.index_row->end(), ',') == index_columns_without_motion - 1)
      *info.index_row += ",,,,,";
    rows.push_back(*info.index_row);
  }
  std::sort(rows.begin(), rows.end());
  write_atomically((fs::path(dir) / "index.csv").string(), [&](std::ostream& os) {
    os << "# liquefy " << LIQUEFY_VERSION << " sweep index: one row per finished run in this directory\n";
    os << "# scene: " << scene_source << "\n";
    os << "# units: in the column names (gamma and chi_final dimensionless); status done | unstable | unrested (the "
          "intruder was not at rest when shaking began: sweep --allow-unrested) | too_short (shook less than one period: "
          "no regime, the regime column says too_short too)\n";
    os << index_columns << "\n";
    for (const auto& r : rows) os << r << "\n";
  });
  return static_cast<int>(rows.size());
}

}  // namespace liquefy::io
