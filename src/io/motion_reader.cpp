// Ground-motion records: AT2, CSV and two-column text (motion_reader.hpp). Every defect is
// collected (up to a cap) and thrown as one ConfigError naming file:line and the key.
#include "liquefy/io/motion_reader.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string_view>

#include "csv_fields.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"

namespace liquefy::io {
namespace {

constexpr std::size_t max_problems = 20;
// A time column is even when every t_i is within this fraction of dt of t0 + i dt: printed
// times are rounded (0.005 written as 0.0050), never by a tenth of a per cent of a step.
constexpr double even_tolerance = 1e-3;

using fields::parse_number;
using fields::split;
using fields::trim;

// Fields separated by blanks and/or commas (AT2 values, two-column lines).
std::vector<std::string_view> tokens(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  const auto sep = [](char c) { return c == ' ' || c == '\t' || c == ','; };
  while (i < s.size()) {
    while (i < s.size() && sep(s[i])) ++i;
    const std::size_t start = i;
    while (i < s.size() && !sep(s[i])) ++i;
    if (i > start) out.push_back(s.substr(start, i - start));
  }
  return out;
}

std::string upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

struct Lines {
  std::vector<std::string> text;  // without the BOM, the '\r' and the '\n'
  [[nodiscard]] std::string at(const std::string& path, std::size_t i) const {
    return path + ":" + std::to_string(i + 1);
  }
};

Lines read_lines(std::istream& in, const std::string& path) {
  Lines l;
  for (std::string raw; std::getline(in, raw);) {
    if (l.text.empty() && raw.starts_with("\xEF\xBB\xBF")) raw.erase(0, 3);  // UTF-8 byte-order mark
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();                  // CRLF
    l.text.push_back(std::move(raw));
  }
  if (in.bad()) throw IoError(path, "read failed");
  return l;
}

struct Problems {
  std::vector<ConfigProblem> list;
  void add(std::string where, std::string key, std::string message) {
    if (list.size() < max_problems) list.push_back({std::move(where), std::move(key), std::move(message)});
  }
  void throw_if_any() {
    if (!list.empty()) throw ConfigError(std::move(list));
  }
};

void refuse_other_units(const MotionReadOptions& o, const std::string& path, const std::string& stated,
                        const std::string& by) {
  if (!o.units) return;
  const auto given = acceleration_unit(*o.units), own = acceleration_unit(stated);
  if (!given || *given != *own)
    throw ConfigError(
        path, "units",
        "= '" + *o.units + "': " + by + " states its units (" + stated + "); leave the units out or give " + stated);
}

// --- PEER NGA AT2 ---------------------------------------------------------------------

// Line 4: "NPTS=  16396, DT=   0.005 SEC" (NGA-West2) or "3930 0.00500 NPTS, DT" (older).
bool parse_at2_counts(const std::string& line, double& npts, double& dt) {
  const std::string u = upper(line);
  const auto number_after = [&](const std::string& key, double& x) {
    const auto at = u.find(key);
    if (at == std::string::npos) return false;
    const std::string rest = u.substr(at + key.size());
    const char* s = rest.c_str();
    char* end = nullptr;
    x = std::strtod(s, &end);
    return end != s;
  };
  if (u.find("NPTS=") != std::string::npos || u.find("NPTS =") != std::string::npos) {
    const bool n_ok = number_after("NPTS=", npts) || number_after("NPTS =", npts);
    const bool d_ok = number_after("DT=", dt) || number_after("DT =", dt);
    return n_ok && d_ok;
  }
  const auto t = tokens(u);
  if (t.size() >= 4 && t[2] == "NPTS" && t[3].starts_with("DT")) {
    return !parse_number(t[0], npts) && !parse_number(t[1], dt);
  }
  return false;
}

LoadedMotion parse_at2(const Lines& l, const std::string& path, const MotionReadOptions& o) {
  refuse_other_units(o, path, "g", "an AT2 file");
  LoadedMotion r;
  r.format = MotionFormat::at2;
  r.units = "g";
  if (l.text.size() < 4)
    throw ConfigError(
        l.at(path, l.text.size() - 1), "header",
        "ends after " + std::to_string(l.text.size()) +
            " lines: an AT2 file has 4 header lines, the 4th 'NPTS= N, DT= X SEC' (or 'N X NPTS, DT'), then the values in g");
  for (std::size_t i = 0; i < 3; ++i) r.header.push_back(std::string(trim(l.text[i])));
  double npts = 0.0, dt = 0.0;
  if (!parse_at2_counts(l.text[3], npts, dt))
    throw ConfigError(
        l.at(path, 3), "NPTS",
        "line '" + std::string(trim(l.text[3])) +
            "' is not an AT2 count line: expected 'NPTS=  16396, DT=   0.005 SEC' or '3930 0.00500 NPTS, DT'");
  Problems p;
  if (!(npts >= 2 && npts == std::floor(npts) && npts <= 1e9))
    p.add(l.at(path, 3), "NPTS", "= " + fmt(npts) + " is not a whole number of samples >= 2");
  if (!(std::isfinite(dt) && dt > 0.0)) p.add(l.at(path, 3), "DT", "= " + fmt(dt) + " violates DT > 0 (s)");
  p.throw_if_any();
  const auto n = static_cast<std::size_t>(npts);
  r.motion.dt = dt;
  r.motion.a.reserve(
      std::min<std::size_t>(n, std::size_t{1} << 20));  // a header that lies about NPTS allocates nothing huge
  std::size_t count = 0, last_line = 3;
  for (std::size_t i = 4; i < l.text.size(); ++i) {
    const auto fields = tokens(l.text[i]);
    if (fields.empty()) continue;
    last_line = i;
    for (auto f : fields) {
      ++count;
      if (count == n + 1)
        p.add(l.at(path, i), "NPTS",
              "the header (line 4) says NPTS = " + std::to_string(n) + ", but value " + std::to_string(count) +
                  " is here");
      double x = 0.0;
      if (auto why = parse_number(f, x))
        p.add(l.at(path, i), "value " + std::to_string(count), *why);
      else if (count <= n)
        r.motion.a.push_back(x * standard_gravity);
    }
  }
  if (count < n)
    p.add(l.at(path, last_line), "NPTS",
          "the header (line 4) says NPTS = " + std::to_string(n) + ", but the file ends after " +
              std::to_string(count) + " values");
  else if (count > n)
    p.add(
        l.at(path, last_line), "NPTS",
        "the header (line 4) says NPTS = " + std::to_string(n) + ", the file has " + std::to_string(count) + " values");
  p.throw_if_any();
  return r;
}

// --- CSV --------------------------------------------------------------------------------

constexpr std::array<std::pair<std::string_view, std::string_view>, 3> csv_columns{
    {{"a_m_s2", "m/s^2"}, {"a_g", "g"}, {"a_cm_s2", "cm/s^2"}}};

LoadedMotion parse_csv(const Lines& l, const std::string& path, const MotionReadOptions& o) {
  LoadedMotion r;
  r.format = MotionFormat::csv;
  Problems p;
  std::size_t column_line = 0;
  bool have_columns = false;
  int i_t = -1, i_a = -1;
  std::size_t n_columns = 0;
  double factor = 1.0;
  std::string a_name;  // the acceleration column's name
  std::vector<double> t, a;
  std::vector<std::size_t> line_of;
  for (std::size_t i = 0; i < l.text.size(); ++i) {
    const auto line = trim(l.text[i]);
    if (line.empty()) continue;
    if (line.front() == '#') {
      if (!have_columns) r.header.push_back(std::string(trim(line.substr(1))));
      continue;
    }
    if (!have_columns) {
      have_columns = true;
      column_line = i;
      const auto cols = split(line, ',');
      n_columns = cols.size();
      std::string found;
      for (int c = 0; c < static_cast<int>(cols.size()); ++c) {
        if (cols[c] == "t_s") {
          if (i_t >= 0) p.add(l.at(path, i), "t_s", "column appears twice");
          i_t = c;
        }
        for (const auto& [name, unit] : csv_columns)
          if (cols[c] == name) {
            if (i_a >= 0)
              p.add(l.at(path, i), std::string(name),
                    "is a second acceleration column (after " + found + "): give one of a_m_s2, a_g, a_cm_s2");
            i_a = c;
            found = std::string(name);
            r.units = std::string(unit);
          }
      }
      if (i_t < 0)
        p.add(l.at(path, i), "t_s", "column is missing: the column line needs t_s (s) and one of a_m_s2, a_g, a_cm_s2");
      if (i_a < 0)
        p.add(l.at(path, i), "a_m_s2",
              "column is missing: the column line needs one of a_m_s2 (m/s^2), a_g (g), a_cm_s2 (cm/s^2)");
      p.throw_if_any();
      a_name = found;
      refuse_other_units(o, path, r.units, "the column " + found);
      factor = *acceleration_unit(r.units);
      continue;
    }
    const auto fields = split(line, ',');
    if (fields.size() != n_columns) {
      p.add(l.at(path, i), "",
            "row has " + std::to_string(fields.size()) + " fields, the column line (line " +
                std::to_string(column_line + 1) + ") has " + std::to_string(n_columns));
      continue;
    }
    double ti = 0.0, ai = 0.0;
    bool ok = true;
    if (auto why = parse_number(fields[static_cast<std::size_t>(i_t)], ti))
      p.add(l.at(path, i), "t_s", *why), ok = false;
    if (auto why = parse_number(fields[static_cast<std::size_t>(i_a)], ai))
      p.add(l.at(path, i), a_name, *why), ok = false;
    if (!ok) continue;
    if (!t.empty() && !(ti > t.back())) {
      p.add(l.at(path, i), "t_s",
            "= " + fmt(ti, 17) + " is not after " + fmt(t.back(), 17) + " (line " + std::to_string(line_of.back() + 1) +
                "): time must increase strictly");
      continue;
    }
    t.push_back(ti);
    a.push_back(ai * factor);
    line_of.push_back(i);
  }
  if (!have_columns)
    throw ConfigError(l.at(path, l.text.size() - 1), "",
                      "has no column line: expected t_s and one of a_m_s2, a_g, a_cm_s2");
  p.throw_if_any();
  if (t.size() < 2)
    throw ConfigError(l.at(path, l.text.size() - 1), "",
                      "has " + std::to_string(t.size()) + " data rows after the column line (line " +
                          std::to_string(column_line + 1) + "): at least 2 are needed");
  const double dt_mean = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  std::size_t worst = 0;
  double deviation = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double d = std::abs(t[i] - (t.front() + static_cast<double>(i) * dt_mean));
    if (d > deviation) deviation = d, worst = i;
  }
  r.motion.t0 = t.front();
  if (deviation <= even_tolerance * dt_mean) {
    r.motion.dt = dt_mean;
    r.motion.a = std::move(a);
    return r;
  }
  if (!o.resample)
    throw ConfigError(l.at(path, line_of[worst]), "t_s",
                      "= " + fmt(t[worst], 10) + " is " + fmt(deviation, 3) + " s off the even grid t0 + i dt (dt = " +
                          fmt(dt_mean) + " s): an even time column is required (resampling is off)");
  std::vector<double> steps(t.size() - 1);
  for (std::size_t i = 0; i + 1 < t.size(); ++i) steps[i] = t[i + 1] - t[i];
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
  const double dt = steps[steps.size() / 2];
  const auto n = static_cast<std::size_t>(std::floor((t.back() - t.front()) / dt + 1e-9)) + 1;
  r.motion.dt = dt;
  r.motion.a.resize(n);
  std::size_t j = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double tk = std::min(t.back(), t.front() + static_cast<double>(k) * dt);
    while (j + 2 < t.size() && t[j + 1] < tk) ++j;
    const double s = (tk - t[j]) / (t[j + 1] - t[j]);
    r.motion.a[k] = a[j] + std::clamp(s, 0.0, 1.0) * (a[j + 1] - a[j]);
  }
  const auto [lo, hi] = std::minmax_element(steps.begin(), steps.end());
  r.resampled = "uneven time column (intervals " + fmt(*lo) + " to " + fmt(*hi) + " s) resampled to dt = " + fmt(dt) +
                " s (the median interval) by linear interpolation: " + std::to_string(t.size()) + " samples -> " +
                std::to_string(n) + "; peaks between the new samples can be lower";
  return r;
}

// --- two columns ------------------------------------------------------------------------

LoadedMotion parse_two_column(const Lines& l, const std::string& path, const MotionReadOptions& o) {
  LoadedMotion r;
  r.format = MotionFormat::two_column;
  Problems p;
  std::optional<double> dt_comment;
  std::optional<std::string> units_comment;
  std::size_t dt_line = 0;
  std::vector<double> t, a;
  std::vector<std::size_t> line_of;
  for (std::size_t i = 0; i < l.text.size(); ++i) {
    const auto line = trim(l.text[i]);
    if (line.empty()) continue;
    if (line.front() == '#') {
      const auto body = trim(line.substr(1));
      if (t.empty()) r.header.push_back(std::string(body));
      for (auto piece : split(body, ',')) {
        const auto eq = piece.find('=');
        if (eq == std::string_view::npos) continue;
        const auto key = trim(piece.substr(0, eq));
        auto value = trim(piece.substr(eq + 1));
        if (key == "dt") {
          if (value.ends_with(" s")) value = trim(value.substr(0, value.size() - 2));
          double x = 0.0;
          if (auto why = parse_number(value, x))
            p.add(l.at(path, i), "dt", *why);
          else if (!(x > 0.0))
            p.add(l.at(path, i), "dt", "= " + fmt(x) + " violates dt > 0 (s)");
          else
            dt_comment = x, dt_line = i;
        } else if (key == "units") {
          units_comment = std::string(value);
          if (!acceleration_unit(*units_comment))
            p.add(l.at(path, i), "units", "= '" + *units_comment + "' is not one of " + acceleration_unit_choices);
        }
      }
      continue;
    }
    const auto fields = tokens(line);
    if (fields.size() != 2) {
      p.add(l.at(path, i), "",
            "has " + std::to_string(fields.size()) + " fields: a two-column file has 't a' on each line");
      continue;
    }
    double ti = 0.0, ai = 0.0;
    bool ok = true;
    if (auto why = parse_number(fields[0], ti)) p.add(l.at(path, i), "t", *why), ok = false;
    if (auto why = parse_number(fields[1], ai)) p.add(l.at(path, i), "acceleration", *why), ok = false;
    if (!ok) continue;
    t.push_back(ti);
    a.push_back(ai);
    line_of.push_back(i);
  }
  p.throw_if_any();
  if (o.dt && dt_comment && std::abs(*o.dt - *dt_comment) > 1e-9 * *dt_comment)
    throw ConfigError(
        l.at(path, dt_line), "dt",
        "= " + fmt(*dt_comment) + " s here, but " + fmt(*o.dt) + " s was given: state one sample interval");
  const std::optional<double> dt = o.dt ? o.dt : dt_comment;
  if (!dt)
    throw ConfigError(path, "dt",
                      "is not stated: a two-column file needs its sample interval (a '# dt = 0.01' line, or --dt)");
  if (!(std::isfinite(*dt) && *dt > 0.0)) throw ConfigError(path, "dt", "= " + fmt(*dt) + " violates dt > 0 (s)");
  if (o.units && units_comment && acceleration_unit(*o.units) != acceleration_unit(*units_comment))
    throw ConfigError(path, "units", "= '" + *o.units + "' was given, but the file says units = " + *units_comment);
  r.units = o.units ? *o.units : units_comment ? *units_comment : "m/s^2";
  const auto factor = acceleration_unit(r.units);
  if (!factor) throw ConfigError(path, "units", "= '" + r.units + "' is not one of " + acceleration_unit_choices);
  if (t.size() < 2)
    throw ConfigError(l.at(path, l.text.size() - 1), "",
                      "has " + std::to_string(t.size()) + " data lines: at least 2 't a' lines are needed");
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double want = t.front() + static_cast<double>(i) * *dt;
    if (std::abs(t[i] - want) > even_tolerance * *dt) {
      p.add(l.at(path, line_of[i]), "t",
            "= " + fmt(t[i], 10) + " is not t0 + " + std::to_string(i) + " dt = " + fmt(want, 10) +
                " (dt = " + fmt(*dt) + " s): a two-column file needs an even time column at its dt");
      break;  // the rest would all be off by the same slip
    }
  }
  p.throw_if_any();
  r.motion.dt = *dt;
  r.motion.t0 = t.front();
  r.motion.a = std::move(a);
  for (double& x : r.motion.a) x *= *factor;
  return r;
}

MotionFormat detect(const Lines& l) {
  for (std::size_t i = 0; i < std::min<std::size_t>(4, l.text.size()); ++i)
    if (upper(l.text[i]).find("NPTS") != std::string::npos) return MotionFormat::at2;
  for (const auto& raw : l.text) {
    const auto line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    for (auto c : split(line, ','))
      if (c == "t_s") return MotionFormat::csv;
    break;
  }
  return MotionFormat::two_column;
}

}  // namespace

std::optional<double> acceleration_unit(const std::string& name) {
  if (name == "g") return standard_gravity;
  if (name == "m/s^2") return 1.0;
  if (name == "cm/s^2" || name == "gal") return 0.01;
  return std::nullopt;
}

LoadedMotion read_motion(const std::string& path, const MotionReadOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // As for a scene: a directory is bad input (exit 2), a file that cannot be opened an I/O
  // failure (exit 4).
  if (fs::is_directory(path, ec)) throw ConfigError(path, "", "is a directory, not a ground-motion record");
  // A device or a pipe (/dev/zero, a FIFO) could be read forever: only regular files are records.
  if (fs::exists(path, ec) && !fs::is_regular_file(path, ec))
    throw ConfigError(path, "", "is not a regular file (a device or a pipe?), not a ground-motion record");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "cannot be read (no such file, or no permission)");
  return parse_motion(in, path, options);
}

LoadedMotion parse_motion(std::istream& in, const std::string& path, const MotionReadOptions& options) {
  const Lines lines = read_lines(in, path);
  const bool blank =
      std::all_of(lines.text.begin(), lines.text.end(), [](const std::string& s) { return trim(s).empty(); });
  if (blank)
    throw ConfigError(path, "",
                      "is empty: expected a ground motion (an AT2 record, a CSV with t_s and a_m_s2 | a_g | a_cm_s2, "
                      "or two columns 't a' with a stated dt)");
  if (options.units && !acceleration_unit(*options.units))
    throw ConfigError("", "units", "= '" + *options.units + "' is not one of " + acceleration_unit_choices);
  const MotionFormat format = options.format ? *options.format : detect(lines);
  LoadedMotion r = format == MotionFormat::at2   ? parse_at2(lines, path, options)
                   : format == MotionFormat::csv ? parse_csv(lines, path, options)
                                                 : parse_two_column(lines, path, options);
  r.source = path;
  motion::validate(r.motion);  // the readers' checks make this hold; a last guard
  return r;
}

}  // namespace liquefy::io
