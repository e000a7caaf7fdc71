// The ensemble reference sweep committed in fits/paper_dem (one directory per part): what `liquefy analyze` reads back
// from each run's CSV must be what the DEM recorded in the sweep's index while the run was in memory — the regime, chi
// at the end, the acceleration s.d. Two code paths (the DEM job's classification of its rows at full precision, the
// analysis of the written CSV at six digits), one answer: a change to either, or to the CSV format, that breaks this
// breaks the committed calibration's provenance.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "run_binary.hpp"

namespace {

using liquefy::test::run_liquefy;

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, sep);) out.push_back(item);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

// The value after "key": in the JSON object that starts at `from`.
std::string json_field(const std::string& json, std::size_t from, const std::string& key) {
  const auto at = json.find("\"" + key + "\": ", from);
  if (at == std::string::npos) return {};
  auto start = at + key.size() + 4;
  if (json[start] == '"') return json.substr(start + 1, json.find('"', start + 1) - start - 1);
  return json.substr(start, json.find_first_of(",}", start) - start);
}

}  // namespace

TEST(ReferenceSweep, AnalyzeReadsBackWhatTheDemRecordedForEveryCommittedRun) {
  std::size_t checked = 0;
  // The parts whose sweeps have finished (a sweep writes index.csv when it ends).
  for (const std::string part : {"rigid_gel", "dry", "hl", "gel_onset"}) {
    SCOPED_TRACE(part);
    const std::string dir = "fits/paper_dem/" + part;
    std::ifstream index(LIQUEFY_SOURCE_DIR "/" + dir + "/index.csv");
    if (!index) {
      ASSERT_EQ(part, "gel_onset") << dir << "/index.csv is missing";
      continue;
    }
    std::vector<std::vector<std::string>> rows;
    std::vector<std::string> columns;
    for (std::string line; std::getline(index, line);) {
      if (line.empty() || line[0] == '#') continue;
      if (columns.empty())
        columns = split(line, ',');
      else
        rows.push_back(split(line, ','));
    }
    auto col = [&](const std::string& name) {
      for (std::size_t i = 0; i < columns.size(); ++i)
        if (columns[i] == name) return i;
      ADD_FAILURE() << "index.csv has no column " << name;
      return std::size_t{0};
    };
    ASSERT_GE(rows.size(), 3u);
    const auto r = run_liquefy("analyze " + dir + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    for (const auto& row : rows) {
      const std::string file = row[col("file")];
      const auto at = r.out.find("\"file\": \"" + dir + "/" + file + "\"");
      ASSERT_NE(at, std::string::npos) << file << " not analysed";
      EXPECT_EQ(json_field(r.out, at, "regime"), row[col("regime")]) << file;
      // The CSV holds six significant digits: chi to 1e-6 of its range, the s.d. to 1e-5.
      EXPECT_NEAR(std::stod(json_field(r.out, at, "chi_final")), std::stod(row[col("chi_final")]), 2e-6) << file;
      const double sd = std::stod(row[col("accel_sd_m_s2")]);
      EXPECT_NEAR(std::stod(json_field(r.out, at, "accel_sd_m_s2")), sd, 1e-4 * sd + 1e-6) << file;
      ++checked;
    }
  }
  EXPECT_GE(checked, 36u) << "rigid, G.E.L., dry and the H.L. grid, 3 seeds each";
}
