// Trajectory CSVs of `liquefy dem --out`, `liquefy sink --out` and experiments: a '#' header
// of metadata, a column line, rows of numbers. h_m is read whatever it is measured from: a
// DEM run's h_m is from the bed surface beside the intruder (h_level_m, from the fixed water
// level, is a column this reader leaves), and in DEM runs written before h_level_m existed it
// is from the water level. Every defect is collected (up to a cap, so a
// broken file of 10^5 rows does not print 10^5 lines) and thrown as one ConfigError.
#include "liquefy/io/trajectory_reader.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string_view>

#include "csv_fields.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/io/run_header.hpp"

namespace liquefy::io {
namespace {

constexpr std::size_t max_problems = 20;  // enough to see a pattern, short enough to read

using fields::parse_number;
using fields::split;
using fields::trim;

// `section: key = value, key = value` -> "section.key"; `section: text` -> "section" (the text
// whole); `key = value, ...` without a section -> "key". A line whose comma pieces do not all
// hold '=' is free text (e.g. "stopped early: ..., t = 0.3 s"), kept whole under its section.
void parse_header_line(std::string_view body, int line, analysis::Trajectory& t) {
  const auto colon = body.find(':');
  const auto equals = body.find('=');
  std::string section;
  std::string_view rest = body;
  if (colon != std::string_view::npos && (equals == std::string_view::npos || colon < equals)) {
    section = std::string(trim(body.substr(0, colon)));
    rest = trim(body.substr(colon + 1));
  }
  const auto put = [&](const std::string& key, std::string_view value) {
    t.meta[key] = std::string(value);
    t.meta_line[key] = line;
  };
  bool pairs = rest.find('=') != std::string_view::npos;
  const auto pieces = split(rest, ',');
  for (auto p : pieces) pairs = pairs && p.find('=') != std::string_view::npos;
  if (pairs) {
    for (auto p : pieces) {
      const auto eq = p.find('=');
      const std::string key(trim(p.substr(0, eq)));
      put(section.empty() ? key : section + "." + key, trim(p.substr(eq + 1)));
    }
  } else if (!section.empty()) {
    put(section, rest);
  }
}

}  // namespace

analysis::Trajectory read_trajectory_csv(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw IoError(path, "is a directory, not a trajectory CSV");
  std::ifstream in(path);
  if (!in) throw IoError(path, "cannot be read");
  return parse_trajectory_csv(in, path);
}

analysis::Trajectory parse_trajectory_csv(std::istream& in, const std::string& path) {
  analysis::Trajectory t;
  t.source = path;
  std::vector<ConfigProblem> problems;
  const auto problem = [&](int line, const std::string& key, const std::string& message) {
    if (problems.size() < max_problems) problems.push_back({path + ":" + std::to_string(line), key, message});
  };

  std::vector<std::string> columns;
  int column_line = 0, i_t = -1, i_h = -1, i_chi = -1, i_ay = -1;
  int line_no = 0, last_t_line = 0;
  bool first_header = true;
  std::vector<double> values;
  std::vector<std::pair<int, std::string>> scene_block;  // the effective scene's '# | ' lines
  for (std::string raw; std::getline(in, raw);) {
    ++line_no;
    // A UTF-8 byte-order mark (a spreadsheet's "CSV UTF-8") is not part of the first line.
    if (line_no == 1 && raw.compare(0, 3, "\xEF\xBB\xBF") == 0) raw.erase(0, 3);
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    const std::string_view line = trim(raw);
    if (line.empty()) continue;
    if (line.front() == '#') {
      if (column_line) continue;  // a comment among the rows
      const std::string_view body = trim(line.substr(1));
      if (body.starts_with("|")) {
        // A line of the effective scene (TOML): run_header.hpp reads the block whole.
        scene_block.emplace_back(line_no,
                                 std::string(body.size() > 1 ? body.substr(body.starts_with("| ") ? 2 : 1) : ""));
        first_header = false;
        continue;
      }
      if (first_header && body.starts_with("liquefy ")) {
        // "# liquefy VERSION what": only the version is data.
        const auto words = split(body, ' ');
        if (words.size() > 1) {
          t.meta["version"] = std::string(words[1]);
          t.meta_line["version"] = line_no;
        }
      } else {
        parse_header_line(body, line_no, t);
      }
      first_header = false;
      continue;
    }
    if (!column_line) {
      column_line = line_no;
      for (auto c : split(line, ',')) columns.emplace_back(c);
      for (int i = 0; i < static_cast<int>(columns.size()); ++i) {
        int* slot = columns[i] == "t_s"       ? &i_t
                    : columns[i] == "h_m"     ? &i_h
                    : columns[i] == "chi"     ? &i_chi
                    : columns[i] == "ay_m_s2" ? &i_ay
                                              : nullptr;
        if (slot && *slot >= 0)
          problem(line_no, columns[i], "column appears twice");
        else if (slot)
          *slot = i;
      }
      for (auto [name, index] : {std::pair{"t_s", i_t}, {"h_m", i_h}, {"chi", i_chi}})
        if (index < 0)
          problem(line_no, name,
                  "column is missing: the column line needs t_s (s), h_m (m) and chi (1); ay_m_s2 (m/s^2) is optional");
      if (!problems.empty()) break;  // rows cannot be read without their columns
      continue;
    }
    const auto fields = split(line, ',');
    if (fields.size() != columns.size()) {
      problem(line_no, "",
              "row has " + std::to_string(fields.size()) + " fields, the column line (line " +
                  std::to_string(column_line) + ") has " + std::to_string(columns.size()));
      continue;
    }
    values.assign(fields.size(), 0.0);
    bool ok = true;
    for (std::size_t i = 0; i < fields.size(); ++i)
      if (auto why = parse_number(fields[i], values[i])) {
        problem(line_no, columns[i], *why);
        ok = false;
      }
    if (!ok) continue;
    const double time = values[static_cast<std::size_t>(i_t)];
    if (!t.t.empty() && !(time > t.t.back())) {
      problem(line_no, "t_s",
              "= " + fmt(time, 17) + " is not after " + fmt(t.t.back(), 17) + " (line " + std::to_string(last_t_line) +
                  "): time must increase strictly");
      continue;
    }
    last_t_line = line_no;
    t.t.push_back(time);
    t.h.push_back(values[static_cast<std::size_t>(i_h)]);
    t.chi.push_back(values[static_cast<std::size_t>(i_chi)]);
    if (i_ay >= 0) t.ay.push_back(values[static_cast<std::size_t>(i_ay)]);
  }
  if (in.bad()) throw IoError(path, "read failed");
  if (!problems.empty()) throw ConfigError(std::move(problems));
  if (line_no == 0)
    throw ConfigError(path, "", "is empty: expected a '#' header, a column line (t_s,h_m,chi,...) and rows");
  if (!column_line)
    throw ConfigError(path + ":" + std::to_string(line_no), "",
                      "has no column line: expected t_s,h_m,chi,... after the header");
  if (t.t.empty())
    throw ConfigError(path + ":" + std::to_string(line_no), "",
                      "has no data rows after the column line (line " + std::to_string(column_line) + ")");
  t.header = parse_run_header(t, scene_block);
  return t;
}

}  // namespace liquefy::io
