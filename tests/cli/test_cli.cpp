// End-to-end tests of the liquefy program: every shipped scene runs, the JSON reports carry
// their keys, files are written whole or not at all, and bad input is reported with exit
// code 2 naming the file, the place and the key. Bad scenes are the lab scene with one
// edit, written into a fresh temporary directory.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "run_binary.hpp"

namespace {

namespace fs = std::filesystem;
using liquefy::test::run_liquefy;
using liquefy::test::RunResult;
using liquefy::test::slurp;

const std::string source_dir = LIQUEFY_SOURCE_DIR;
const std::string lab_scene = "models/lab_experiment.toml";

using liquefy::test::TempDir;  // named after the test: dir.file(), dir.write(), dir.entries()

std::string quoted(const std::string& s) { return "'" + s + "'"; }

std::string lab_text() { return slurp(source_dir + "/" + lab_scene); }

std::size_t count_of(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto p = text.find(needle); p != std::string::npos; p = text.find(needle, p + needle.size())) ++n;
  return n;
}

// `text` with its single occurrence of `from` replaced by `to`.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto n = count_of(text, from);
  if (n != 1) {
    ADD_FAILURE() << "the lab scene should contain '" << from << "' exactly once, found " << n;
    return text;
  }
  text.replace(text.find(from), from.size(), to);
  return text;
}

// `text` without the line that starts with `prefix`.
std::string without_line(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  std::string out, line;
  int removed = 0;
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) == 0) {
      ++removed;
      continue;
    }
    out += line + "\n";
  }
  if (removed != 1) ADD_FAILURE() << "expected one line starting with '" << prefix << "', found " << removed;
  return out;
}

// 1-based line number of the first line of `text` containing `needle`.
int line_of(const std::string& text, const std::string& needle) {
  const auto p = text.find(needle);
  if (p == std::string::npos) {
    ADD_FAILURE() << "'" << needle << "' not in the text";
    return 0;
  }
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(p), '\n'));
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

// A tiny JSON check: the key appears as `"key":`.
bool has_key(const std::string& json, const std::string& key) { return contains(json, "\"" + key + "\":"); }

// The raw value text after `"key": ` up to the next ',' or '}' (good enough for scalars).
std::optional<std::string> raw_value(const std::string& json, const std::string& key) {
  const std::string tag = "\"" + key + "\":";
  auto p = json.find(tag);
  if (p == std::string::npos) return std::nullopt;
  p += tag.size();
  while (p < json.size() && json[p] == ' ') ++p;
  if (p < json.size() && json[p] == '"') {
    const auto end = json.find('"', p + 1);
    return json.substr(p, end == std::string::npos ? std::string::npos : end - p + 1);
  }
  const auto end = json.find_first_of(",}", p);
  return json.substr(p, end == std::string::npos ? std::string::npos : end - p);
}

// The number for `key`; nullopt if absent, null or not a number.
std::optional<double> json_number(const std::string& json, const std::string& key) {
  const auto raw = raw_value(json, key);
  if (!raw || raw->empty() || *raw == "null" || (*raw)[0] == '"') return std::nullopt;
  char* end = nullptr;
  const double x = std::strtod(raw->c_str(), &end);
  if (end == raw->c_str()) return std::nullopt;
  return x;
}

// The string for `key`, without its quotes; nullopt if absent or not a string.
std::optional<std::string> json_string(const std::string& json, const std::string& key) {
  const auto raw = raw_value(json, key);
  if (!raw || raw->size() < 2 || (*raw)[0] != '"') return std::nullopt;
  return raw->substr(1, raw->size() - 2);
}

// Whether `text` spells a non-finite number: a word nan, inf or infinity, any case.
bool mentions_nonfinite(const std::string& text) {
  std::string word;
  auto bad = [&] { return word == "nan" || word == "inf" || word == "infinity"; };
  for (char c : text) {
    if (std::isalpha(static_cast<unsigned char>(c))) {
      word += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else {
      if (bad()) return true;
      word.clear();
    }
  }
  return bad();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(line);
  return out;
}

// models/*.toml, as paths relative to the source dir, sorted.
std::vector<std::string> model_scenes() {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(source_dir + "/models"))
    if (e.is_regular_file() && e.path().extension() == ".toml") out.push_back("models/" + e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

bool scene_has_shaking(const std::string& scene) {
  std::istringstream in(slurp(source_dir + "/" + scene));
  for (std::string line; std::getline(in, line);) {
    const auto b = line.find_first_not_of(" \t");
    if (b != std::string::npos && line.compare(b, 9, "[shaking]") == 0) return true;
  }
  return false;
}

std::string describe(const std::string& args, const RunResult& r) {
  return "liquefy " + args + "\nexit " + std::to_string(r.code) + "\nstdout:\n" + r.out + "\nstderr:\n" + r.err;
}

// Runs `args` and checks it fails as bad input (exit 2) with every `needle` on stderr.
void expect_bad_input(const std::string& args, const std::vector<std::string>& needles) {
  const auto r = run_liquefy(args);
  SCOPED_TRACE(describe(args, r));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "error")) << "stderr should say it is an error";
  for (const auto& n : needles) EXPECT_TRUE(contains(r.err, n)) << "stderr should contain '" << n << "'";
  EXPECT_FALSE(mentions_nonfinite(r.out + r.err));
}

// Both scene commands on a bad scene file.
void expect_bad_scene(const std::string& path, const std::vector<std::string>& needles) {
  for (const char* cmd : {"thresholds", "sink"}) expect_bad_input(std::string(cmd) + " " + quoted(path), needles);
}

struct Row {
  double t, h, v, chi;
};

// Parses the trajectory CSV: '#' header lines, the column line, then rows of 4 numbers.
struct Csv {
  std::vector<std::string> header;
  std::string columns;
  std::vector<Row> rows;
};

Csv parse_csv(const std::string& text) {
  Csv csv;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line) && line.rfind("#", 0) == 0) csv.header.push_back(line);
  csv.columns = line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> xs;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) {
      char* end = nullptr;
      const double x = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || *end != '\0') {
        ADD_FAILURE() << "not a number: '" << cell << "' in row '" << line << "'";
        return csv;
      }
      xs.push_back(x);
    }
    if (xs.size() != 4) {
      ADD_FAILURE() << "row '" << line << "' has " << xs.size() << " cells, want 4";
      return csv;
    }
    csv.rows.push_back({xs[0], xs[1], xs[2], xs[3]});
  }
  return csv;
}

double sink_number(const std::string& args, const std::string& key) {
  const auto r = run_liquefy("sink " + args + " --json");
  EXPECT_EQ(r.code, 0) << describe("sink " + args + " --json", r);
  const auto x = json_number(r.out, key);
  EXPECT_TRUE(x.has_value()) << key << " missing or null in " << r.out;
  return x.value_or(std::nan(""));
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Every shipped scene

TEST(Cli, EveryModelSceneRunsAllCommandsCleanly) {
  const auto scenes = model_scenes();
  ASSERT_FALSE(scenes.empty()) << "no models/*.toml found";
  for (const auto& scene : scenes) {
    for (const char* cmd : {"thresholds", "sink"})
      for (const char* flags : {"", " --json"}) {
        const std::string a = std::string(cmd) + " " + scene + flags;
        const auto r = run_liquefy(a);
        SCOPED_TRACE(describe(a, r));
        EXPECT_EQ(r.code, 0);
        EXPECT_FALSE(r.out.empty());
        EXPECT_FALSE(mentions_nonfinite(r.out)) << "stdout spells nan or inf";
        EXPECT_FALSE(mentions_nonfinite(r.err)) << "stderr spells nan or inf";
      }
  }
}

TEST(Cli, ThresholdsJsonHasItsKeysForEveryScene) {
  for (const auto& scene : model_scenes()) {
    const auto r = run_liquefy("thresholds " + scene + " --json");
    SCOPED_TRACE(describe("thresholds " + scene + " --json", r));
    ASSERT_EQ(r.code, 0);
    EXPECT_EQ(lines_of(r.out).size(), 1u) << "one JSON object on one line";
    EXPECT_EQ(r.out.front(), '{');
    for (const char* key : {"rho_eff", "gamma_hl", "gamma_gel", "gamma_gel_immersed"}) {
      EXPECT_TRUE(has_key(r.out, key)) << key;
      const auto x = json_number(r.out, key);
      EXPECT_TRUE(x && std::isfinite(*x)) << key << " should be a finite number";
    }
    if (scene_has_shaking(scene)) {
      EXPECT_TRUE(has_key(r.out, "gamma"));
      EXPECT_TRUE(json_number(r.out, "gamma").has_value());
      ASSERT_TRUE(has_key(r.out, "regime"));
      const auto regime = json_string(r.out, "regime");
      ASSERT_TRUE(regime.has_value());
      EXPECT_TRUE(*regime == "rigid" || *regime == "hl" || *regime == "gel") << *regime;
    }
  }
}

TEST(Cli, SinkJsonHasItsKeysForEveryScene) {
  for (const auto& scene : model_scenes()) {
    const auto r = run_liquefy("sink " + scene + " --json");
    SCOPED_TRACE(describe("sink " + scene + " --json", r));
    ASSERT_EQ(r.code, 0);
    EXPECT_EQ(lines_of(r.out).size(), 1u) << "one JSON object on one line";
    for (const char* key : {"regime", "gamma", "pga", "pgv", "h0", "h_eq", "t_half", "h_final", "settlement", "model",
                            "integrator", "sinks_through"})
      EXPECT_TRUE(has_key(r.out, key)) << key;
    const auto regime = json_string(r.out, "regime");
    ASSERT_TRUE(regime.has_value());
    EXPECT_TRUE(*regime == "rigid" || *regime == "hl" || *regime == "gel") << *regime;
    for (const char* key : {"gamma", "pga", "pgv", "h0", "h_final", "settlement"}) {
      const auto x = json_number(r.out, key);
      EXPECT_TRUE(x && std::isfinite(*x)) << key << " should be a finite number";
    }
    const auto sinks = raw_value(r.out, "sinks_through");
    EXPECT_TRUE(sinks == "true" || sinks == "false");
  }
}

// ---------------------------------------------------------------------------------------
// Output files

TEST(Cli, SinkWritesTrajectoryCsvAndPng) {
  TempDir dir;
  const std::string csv_path = dir.file("lab.csv"), png_path = dir.file("lab.png");
  const std::string args = "sink " + lab_scene + " --out " + quoted(csv_path) + " --plot " + quoted(png_path);
  const auto r = run_liquefy(args);
  SCOPED_TRACE(describe(args, r));
  ASSERT_EQ(r.code, 0);

  ASSERT_TRUE(fs::is_regular_file(csv_path));
  const auto csv = parse_csv(slurp(csv_path));
  ASSERT_FALSE(csv.header.empty()) << "the CSV should start with '#' header lines";
  std::string header;
  for (const auto& h : csv.header) header += h + "\n";
  EXPECT_TRUE(contains(header, lab_scene)) << "the header should name the scene:\n" << header;
  EXPECT_TRUE(contains(header, "units")) << "the header should give the units:\n" << header;
  EXPECT_EQ(csv.columns, "t_s,h_m,v_m_s,chi");
  ASSERT_GE(csv.rows.size(), 2u);
  for (const auto& row : csv.rows)
    EXPECT_TRUE(std::isfinite(row.t) && std::isfinite(row.h) && std::isfinite(row.v) && std::isfinite(row.chi));
  EXPECT_EQ(csv.rows.front().t, 0.0);
  EXPECT_DOUBLE_EQ(csv.rows.front().chi, 1.0);
  for (std::size_t i = 1; i < csv.rows.size(); ++i) EXPECT_GT(csv.rows[i].t, csv.rows[i - 1].t) << "row " << i;

  ASSERT_TRUE(fs::is_regular_file(png_path));
  const std::string png = slurp(png_path);
  const std::string magic = "\x89PNG\r\n\x1a\n";
  ASSERT_GE(png.size(), magic.size());
  EXPECT_EQ(png.substr(0, magic.size()), magic);

  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"lab.csv", "lab.png"})) << "no temporaries left behind";
}

// A sphere resting at h0 < h_eq, released from rest, must move down from h0: the first
// sample after t = 0 lies between h0 and h_eq.
TEST(Cli, CvodeTrajectoryStartsFromInitialDepth) {
  TempDir dir;
  const std::string csv_path = dir.file("lab.csv");
  const std::string args = "sink " + lab_scene + " --integrator cvode-bdf --out " + quoted(csv_path) + " --json";
  const auto r = run_liquefy(args);
  SCOPED_TRACE(describe(args, r));
  ASSERT_EQ(r.code, 0);
  const double h0 = json_number(r.out, "h0").value_or(std::nan(""));
  const double h_eq = json_number(r.out, "h_eq").value_or(std::nan(""));
  ASSERT_LT(h0, h_eq);
  const auto csv = parse_csv(slurp(csv_path));
  ASSERT_GE(csv.rows.size(), 3u);
  EXPECT_DOUBLE_EQ(csv.rows[0].h, h0);
  EXPECT_GE(csv.rows[1].h, h0) << "at t = " << csv.rows[1].t << " s the sphere is above where it started";
  EXPECT_LE(csv.rows[1].h, h_eq);
}

// The box footing's closed form is exact, so CVODE must reproduce it.
TEST(Cli, CvodeAgreesWithExactClosedFormOnBoxFooting) {
  const std::string scene = "models/footing_on_sand.toml";
  const double exact = sink_number(scene + " --model overdamped --integrator closed-form", "h_final");
  const double cvode = sink_number(scene + " --model overdamped --integrator cvode-bdf", "h_final");
  EXPECT_NEAR(cvode, exact, 1e-5 * std::abs(exact));
}

// ---------------------------------------------------------------------------------------
// Overrides and flags

TEST(Cli, SetFrequencyScalesGammaWithItsSquare) {
  const double ratio = (2.5 / 1.6) * (2.5 / 1.6);
  for (const char* cmd : {"thresholds", "sink"}) {
    const std::string base = std::string(cmd) + " " + lab_scene + " --json";
    const std::string set = std::string(cmd) + " " + lab_scene + " --set shaking.frequency=2.5 --json";
    const auto r0 = run_liquefy(base);
    const auto r1 = run_liquefy(set);
    SCOPED_TRACE(describe(base, r0) + "\n" + describe(set, r1));
    ASSERT_EQ(r0.code, 0);
    ASSERT_EQ(r1.code, 0);
    const auto g0 = json_number(r0.out, "gamma"), g1 = json_number(r1.out, "gamma");
    ASSERT_TRUE(g0 && g1);
    EXPECT_NEAR(*g1 / *g0, ratio, 1e-9 * ratio);
  }
}

TEST(Cli, ListIntegratorsNamesCvodeAndClosedForm) {
  const auto r = run_liquefy("sink --list-integrators");
  SCOPED_TRACE(describe("sink --list-integrators", r));
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "cvode-bdf"));
  EXPECT_TRUE(contains(r.out, "closed-form"));
}

// ---------------------------------------------------------------------------------------
// Bad input: exit 2, stderr names the file (and line:column where there is one) and key

TEST(Cli, UnknownKeyIsReported) {
  TempDir dir;
  const std::string text = replaced(lab_text(), "porosity = 0.355", "porosty = 0.355");
  const std::string path = dir.write("bad.toml", text);
  const std::string place = path + ":" + std::to_string(line_of(text, "porosty")) + ":";
  expect_bad_scene(path, {place, "medium.porosty"});
}

TEST(Cli, MissingRequiredKeyIsReported) {
  TempDir dir;
  const std::string path = dir.write("bad.toml", without_line(lab_text(), "porosity ="));
  expect_bad_scene(path, {path, "medium.porosity", "missing"});
}

TEST(Cli, WrongTypeIsReported) {
  TempDir dir;
  const std::string text = replaced(lab_text(), "porosity = 0.355", "porosity = \"high\"");
  const std::string path = dir.write("bad.toml", text);
  const std::string place = path + ":" + std::to_string(line_of(text, "porosity =")) + ":";
  expect_bad_scene(path, {place, "medium.porosity", "number"});
}

TEST(Cli, OutOfRangeValuesAreReported) {
  struct Case {
    std::string from, to, key;
  };
  const std::vector<Case> cases = {
      {"porosity = 0.355", "porosity = 1.3", "medium.porosity"},
      {"porosity = 0.355", "porosity = 0", "medium.porosity"},
      {"grain_density = 1050.0", "grain_density = -1050.0", "medium.grain_density"},
      {"radius = 0.02", "radius = 0", "intruder.radius"},
      {"friction = 0.48", "friction = -1", "medium.friction"},
      {"frequency = 1.6", "frequency = 0", "shaking.frequency"},
      // The sphere is 0.04 m tall: an initial depth of 0.05 m is beyond its top.
      {"immersed_fraction = 0.12", "initial_depth = 0.05", "intruder.initial_depth"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.to);
    TempDir dir;
    const std::string text = replaced(lab_text(), c.from, c.to);
    const std::string path = dir.write("bad.toml", text);
    const std::string place = path + ":" + std::to_string(line_of(text, c.to)) + ":";
    expect_bad_scene(path, {place, c.key, "violates"});
  }
}

TEST(Cli, OutOfRangeOverrideIsReportedAgainstTheFlag) {
  expect_bad_input("sink " + lab_scene + " --set medium.porosity=1.3", {"--set", "medium.porosity", "violates"});
}

TEST(Cli, MalformedTomlReportsLineAndColumn) {
  TempDir dir;
  const std::string text = replaced(lab_text(), "porosity = 0.355", "porosity = = 0.355");
  const std::string path = dir.write("bad.toml", text);
  const std::string place = path + ":" + std::to_string(line_of(text, "porosity = =")) + ":";
  expect_bad_scene(path, {place});
  const auto r = run_liquefy("sink " + quoted(path));
  // line:column, both numbers
  const auto p = r.err.find(place);
  ASSERT_NE(p, std::string::npos);
  EXPECT_TRUE(std::isdigit(static_cast<unsigned char>(r.err[p + place.size()]))) << r.err;
}

TEST(Cli, UnreadableSceneFileIsAnIoError) {
  // A file that cannot be opened is an I/O failure (exit 4), not bad content (exit 2).
  TempDir dir;
  const std::string path = dir.file("no_such_scene.toml");
  for (const char* cmd : {"thresholds", "sink"}) {
    const auto r = run_liquefy(std::string(cmd) + " " + quoted(path));
    SCOPED_TRACE(describe(cmd, r));
    EXPECT_EQ(r.code, 4);
    EXPECT_TRUE(contains(r.err, "liquefy: I/O error: " + path + ": cannot be read (no such file, or no permission)"));
  }
}

TEST(Cli, BadSetSyntaxIsReported) {
  expect_bad_input("sink " + lab_scene + " --set porosity", {"--set", "porosity"});
  expect_bad_input("thresholds " + lab_scene + " --set porosity", {"--set", "porosity"});
  expect_bad_input("sink " + lab_scene + " --set medium.porosity", {"--set", "porosity"});
}

TEST(Cli, SaturatedResultsStateTheDrainedScope) {
  // Every saturated sink result says what "rigid" does and does not mean; a dry one has no
  // pore water and no such caveat.
  auto r = run_liquefy("sink " + lab_scene + " --set shaking.amplitude=0.001");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "scope        drained model:")) << r.out;
  EXPECT_TRUE(contains(r.out, "not 'safe'")) << r.out;
  r = run_liquefy("sink " + lab_scene + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(json_string(r.out, "scope").has_value()) << r.out;
  r = run_liquefy("sink " + lab_scene + " --set medium.saturated=false");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(contains(r.out, "scope")) << r.out;
}

TEST(Cli, NearMissesGetTheNearestName) {
  // A flag, a command, a table and a key spelled nearly right: the nearest is named.
  expect_bad_input("sink " + lab_scene + " --outt x.csv", {"'--outt' is not a flag of 'sink' (did you mean '--out'?)"});
  expect_bad_input("snk " + lab_scene, {"'snk' is not a command", "(did you mean 'sink'?)"});
  expect_bad_input("sink " + lab_scene + " --set medim.porosity=0.4",
                   {"medim is not a known table", "(did you mean 'medium'?)"});
  expect_bad_input("sink " + lab_scene + " --set medium.porosty=0.4",
                   {"medium.porosty is not a known key", "(did you mean 'porosity'?)"});
  TempDir dir;
  const std::string sites = dir.write("sites.csv", "shaking.amplitude\n0.01\n");
  expect_bad_input("sink " + lab_scene + " --batch " + quoted(sites) + " --out " + quoted(dir.file("o.csv")),
                   {"shaking.amplitude is not a column of a batch", "(did you mean 'shaking.amplitude_m'?)"});
  // Nothing near: no guess.
  const auto r = run_liquefy("sink " + lab_scene + " --set medium.colour=1");
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(contains(r.err, "did you mean")) << r.err;
}

TEST(Cli, SetWithASpaceIsExplained) {
  expect_bad_input("sink " + lab_scene + " --set shaking.frequency 2",
                   {"--set takes one argument, table.key=value: write --set shaking.frequency=2"});
}

TEST(Cli, RepeatedSetWarnsAndKeepsTheLast) {
  const std::string args = "thresholds " + lab_scene + " --set shaking.frequency=2 --set shaking.frequency=3 --json";
  const auto r = run_liquefy(args);
  SCOPED_TRACE(describe(args, r));
  ASSERT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.err, "warning: --set shaking.frequency is given 2 times: the last, 3, is used"));
  const auto once = run_liquefy("thresholds " + lab_scene + " --set shaking.frequency=3 --json");
  EXPECT_EQ(json_number(r.out, "gamma"), json_number(once.out, "gamma"));
}

TEST(Cli, MoreThreadsThanCoresWarns) {
  // No machine running this suite has 256 cores; the batch still runs.
  TempDir dir;
  const std::string sites = dir.write("sites.csv", "shaking.amplitude_m\n0.01\n");
  const std::string args =
      "sink " + lab_scene + " --batch " + quoted(sites) + " --out " + quoted(dir.file("o.csv")) + " --threads 256";
  const auto r = run_liquefy(args);
  SCOPED_TRACE(describe(args, r));
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.err, "warning: --threads 256 on a machine with")) << r.err;
}

TEST(Cli, UnknownIntegratorIsReported) {
  expect_bad_input("sink " + lab_scene + " --integrator rk99", {"--integrator", "rk99", "cvode-bdf"});
}

TEST(Cli, UnknownModelIsReported) { expect_bad_input("sink " + lab_scene + " --model foo", {"--model", "foo"}); }

TEST(Cli, SeveralProblemsAreAllReportedOnePerLine) {
  TempDir dir;
  std::string text = lab_text();
  text = replaced(text, "porosity = 0.355", "porosity = 1.3");
  text = replaced(text, "grain_density = 1050.0", "grain_density = -1050.0");
  text = replaced(text, "friction = 0.48", "friction = -1");
  text = replaced(text, "frequency = 1.6", "frequency = 0");
  const std::string path = dir.write("bad.toml", text);
  for (const char* cmd : {"thresholds", "sink"}) {
    const std::string args = std::string(cmd) + " " + quoted(path);
    const auto r = run_liquefy(args);
    SCOPED_TRACE(describe(args, r));
    EXPECT_EQ(r.code, 2);
    const auto lines = lines_of(r.err);
    EXPECT_EQ(lines.size(), 4u);
    for (const char* key : {"medium.porosity", "medium.grain_density", "medium.friction", "shaking.frequency"}) {
      const auto n = std::count_if(lines.begin(), lines.end(),
                                   [&](const std::string& l) { return contains(l, key) && contains(l, path); });
      EXPECT_EQ(n, 1) << key << " should be reported on exactly one line";
    }
  }
}

TEST(Cli, GammaAboveOneIsWarnedButAllowed) {
  TempDir dir;
  // A = 0.2 m at 1.6 Hz: Gamma = 2.06.
  const std::string path = dir.write("strong.toml", replaced(lab_text(), "amplitude = 0.0035", "amplitude = 0.2"));
  for (const std::string flags : {"thresholds ", "sink ", "sink --json "}) {
    const std::string args = flags + quoted(path);
    const auto r = run_liquefy(args);
    SCOPED_TRACE(describe(args, r));
    EXPECT_EQ(r.code, 0);
    EXPECT_TRUE(contains(r.err, "warning"));
    EXPECT_TRUE(contains(r.err, path));
    EXPECT_FALSE(contains(r.err, "error"));
    EXPECT_FALSE(mentions_nonfinite(r.out + r.err));
  }
  const auto r = run_liquefy("sink " + lab_scene + " --set shaking.amplitude=0.2");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "warning")) << r.err;
}

// ---------------------------------------------------------------------------------------
// Nothing half-written

TEST(Cli, FailingRunCreatesNoCsv) {
  TempDir dir;
  const std::string scene = dir.write("bad.toml", replaced(lab_text(), "porosity = 0.355", "porosity = 1.3"));
  const std::string csv = dir.file("out.csv"), png = dir.file("out.png");
  const std::string args = "sink " + quoted(scene) + " --out " + quoted(csv) + " --plot " + quoted(png);
  const auto r = run_liquefy(args);
  SCOPED_TRACE(describe(args, r));
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(csv));
  EXPECT_FALSE(fs::exists(png));
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"bad.toml"}) << "nothing but the scene in the directory";
}

TEST(Cli, OutIntoMissingDirectoryMakesIt) {
  TempDir dir;
  const std::string csv = dir.file("runs/deeper/x.csv");
  const std::string args = "sink " + lab_scene + " --out " + quoted(csv);
  const auto r = run_liquefy(args);
  SCOPED_TRACE(describe(args, r));
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(fs::is_regular_file(csv));
}

TEST(Cli, OutUnderAFileIsAnIoErrorAndLeavesNothing) {
  // A directory that cannot be made (a plain file has its name): exit 4, nothing written.
  TempDir dir;
  const std::string blocker = dir.write("plain", "not a directory\n");
  const std::string args = "sink " + lab_scene + " --out " + quoted(blocker + "/x.csv");
  const auto r = run_liquefy(args);
  SCOPED_TRACE(describe(args, r));
  EXPECT_EQ(r.code, 4);
  EXPECT_TRUE(contains(r.err, blocker + "/x.csv: directory " + blocker + " cannot be made"));
  EXPECT_TRUE(fs::is_regular_file(blocker));
}

// ---------------------------------------------------------------------------------------
// Regimes that do not sink, and one that sinks through

TEST(Cli, RigidSceneStaysPut) {
  const std::string args = "sink " + lab_scene + " --set shaking.amplitude=0.001 --json";
  const auto r = run_liquefy(args);
  SCOPED_TRACE(describe(args, r));
  ASSERT_EQ(r.code, 0);
  EXPECT_EQ(json_string(r.out, "regime"), "rigid");
  EXPECT_EQ(json_string(r.out, "model"), "none");
  EXPECT_EQ(json_number(r.out, "settlement"), 0.0);
  EXPECT_EQ(json_number(r.out, "h_final"), json_number(r.out, "h0"));
  const auto t = run_liquefy("thresholds " + lab_scene + " --set shaking.amplitude=0.001 --json");
  EXPECT_EQ(json_string(t.out, "regime"), "rigid") << t.out;
}

TEST(Cli, DrySceneHasNoSinkingModel) {
  const std::string args = "sink " + lab_scene + " --set medium.saturated=false --json";
  const auto r = run_liquefy(args);
  SCOPED_TRACE(describe(args, r));
  ASSERT_EQ(r.code, 0);
  EXPECT_EQ(json_string(r.out, "model"), "none");
  EXPECT_EQ(json_number(r.out, "settlement"), 0.0);
  EXPECT_FALSE(mentions_nonfinite(r.out + r.err));
}

TEST(Cli, DenseIntruderSinksThrough) {
  const std::string args = "sink " + lab_scene + " --set intruder.density=1100 --json";
  const auto r = run_liquefy(args);
  SCOPED_TRACE(describe(args, r));
  ASSERT_EQ(r.code, 0);
  EXPECT_EQ(raw_value(r.out, "sinks_through"), "true");
  EXPECT_EQ(raw_value(r.out, "h_eq"), "null");
  const auto h_final = json_number(r.out, "h_final");
  ASSERT_TRUE(h_final.has_value());
  EXPECT_TRUE(std::isfinite(*h_final));
  EXPECT_GT(*h_final, *json_number(r.out, "h0"));
  EXPECT_FALSE(mentions_nonfinite(r.out + r.err));
}

TEST(Cli, UnwritablePlotWritesNoCsvEither) {
  // Outputs are checked before any is written: a run that cannot write all writes none.
  TempDir dir;
  const std::string csv = dir.file("ok.csv");
  const std::string blocker = dir.write("plain", "not a directory\n");
  const std::string args = "sink " + lab_scene + " --out " + quoted(csv) + " --plot " + quoted(blocker + "/a.png");
  const auto r = run_liquefy(args);
  SCOPED_TRACE(describe(args, r));
  EXPECT_EQ(r.code, 4);
  EXPECT_TRUE(contains(r.err, blocker + " cannot be made"));
  EXPECT_FALSE(fs::exists(csv));
}

TEST(Cli, DirectoryGivenAsSceneIsReportedAsSuch) {
  const auto r = run_liquefy("sink models");
  SCOPED_TRACE(describe("sink models", r));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "models: is a directory"));
  EXPECT_EQ(lines_of(r.err).size(), 1u);
}

// ---------------------------------------------------------------------------------------
// Reviewed behaviour of `sink`: automatic choices, caps, degenerate input, report text,
// outputs that would overwrite inputs

namespace {

const std::string footing_scene = "models/footing_on_sand.toml";

// The footing scene without its shaking duration (shaking until settled), in `dir`.
std::string footing_without_duration(const TempDir& dir) {
  return dir.write("footing.toml", without_line(slurp(source_dir + "/" + footing_scene), "duration ="));
}

// Like run_liquefy, with `env` (e.g. "PATH=/nonexistent") set for the liquefy process only:
// the shell that runs the command line keeps its own PATH.
RunResult run_liquefy_with_env(const std::string& env, const std::string& args) {
  return liquefy::test::run_prefixed(env, args);
}

}  // namespace

TEST(Cli, AutoFallsBackToCvodeWhenTheClosedFormCannotSolveTheSchedule) {
  // The layer bottom (2 m) lies above h_eq (2.81 m): auto used to pick the closed form and
  // then refuse it (exit 2).
  std::string args = "sink " + footing_scene + " --set medium.layer_thickness=2 --json";
  auto r = run_liquefy(args);
  {
    SCOPED_TRACE(describe(args, r));
    ASSERT_EQ(r.code, 0);
    EXPECT_EQ(json_string(r.out, "integrator"), "cvode-bdf");
    EXPECT_EQ(json_string(r.out, "status"), "reached_bottom");
    EXPECT_NEAR(json_number(r.out, "h_final").value_or(0.0), 2.0, 1e-6);
  }
  // Explicitly, it is refused against the key the user set.
  expect_bad_input("sink " + footing_scene + " --set medium.layer_thickness=2 --integrator closed-form",
                   {"--integrator", "closed-form", "layer bottom"});
  args = "sink " + footing_scene + " --set medium.layer_thickness=2 --set solver.integrator=closed-form";
  r = run_liquefy(args);
  SCOPED_TRACE(describe(args, r));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "--set solver.integrator=closed-form: solver.integrator"));
}

TEST(Cli, WithoutDurationAnInertialRunIsCappedOnItsOscillationNotTheDragHalfLife) {
  TempDir dir;
  const std::string scene = quoted(footing_without_duration(dir));
  // C = 0.01 m: t_half = 0.024 s, the oscillation decays over 2 m/alpha = 17 s. The cap of
  // 1000 t_half stopped it mid-swing with status reached_end.
  std::string args = "sink " + scene + " --set drag.constant=0.01 --json";
  auto r = run_liquefy(args);
  {
    SCOPED_TRACE(describe(args, r));
    ASSERT_EQ(r.code, 0);
    EXPECT_EQ(json_string(r.out, "status"), "settled");
    EXPECT_GT(json_number(r.out, "t_end").value_or(0.0), 1000 * json_number(r.out, "drag_t_half").value_or(1.0));
  }
  args = "sink " + scene + " --set drag.constant=0.01 --set solver.max_time_factor=1 --json";
  r = run_liquefy(args);
  SCOPED_TRACE(describe(args, r));
  ASSERT_EQ(r.code, 0);
  EXPECT_EQ(json_string(r.out, "status"), "time_cap");
  EXPECT_TRUE(contains(json_string(r.out, "stop_reason").value_or(""), "time cap"));
  EXPECT_TRUE(contains(r.out, "\"notes\": [\"time cap"));
  const auto text = run_liquefy("sink " + scene + " --set drag.constant=0.01 --set solver.max_time_factor=1");
  EXPECT_TRUE(contains(text.out, "time cap")) << text.out;
  EXPECT_FALSE(contains(text.out, "reached_end")) << text.out;
}

TEST(Cli, NeutralBuoyancyFloatsAtFullHeightWithAWarningNote) {
  // rho_B = rho_eff = 1032.25 for the lab pack.
  const std::string args = "sink " + lab_scene + " --set intruder.density=1032.25 --json";
  const auto r = run_liquefy(args);
  SCOPED_TRACE(describe(args, r));
  ASSERT_EQ(r.code, 0);
  EXPECT_EQ(json_number(r.out, "h_eq"), 0.04);
  EXPECT_EQ(raw_value(r.out, "sinks_through"), "false");
  EXPECT_TRUE(contains(r.out, "unreliable"));
  EXPECT_FALSE(mentions_nonfinite(r.out + r.err));
  for (const char* key : {"h_final", "settlement", "t_end", "t_half", "alpha", "beta"})
    EXPECT_TRUE(json_number(r.out, key).has_value()) << key;
}

TEST(Cli, DegenerateIntruderSizesAreRefused) {
  // They gave NaN, regime gel and exit 0.
  for (const char* r : {"1e-300", "1e300"})
    expect_bad_input("sink " + lab_scene + " --set intruder.radius=" + r,
                     {"--set intruder.radius=", "intruder.radius", "1e-09 <= radius <= 1e+06"});
  expect_bad_input("sink " + footing_scene + " --set intruder.width=1e300",
                   {"intruder.width", "1e-09 <= width <= 1e+06"});
}

TEST(Cli, ReportSaysAlreadyAtEquilibriumWhenNothingWasIntegrated) {
  TempDir dir;
  const std::string scene = quoted(footing_without_duration(dir));
  for (const char* integ : {"cvode-bdf", "closed-form"}) {
    const std::string args = "sink " + scene + " --set intruder.initial_depth=2.8140703517587942 --integrator " + integ;
    const auto r = run_liquefy(args);
    SCOPED_TRACE(describe(args, r));
    ASSERT_EQ(r.code, 0);
    EXPECT_TRUE(contains(r.out, "already at equilibrium: no time steps"));
    EXPECT_FALSE(contains(r.out, "evaluated at 1 points"));
  }
}

TEST(Cli, DryReportsSayDryNotNoEquilibrium) {
  auto r = run_liquefy("sink " + lab_scene + " --set medium.saturated=false");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "(dry: no isostasy)")) << r.out;
  EXPECT_FALSE(contains(r.out, "no equilibrium")) << r.out;
  r = run_liquefy("thresholds " + lab_scene + " --set medium.saturated=false");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(contains(r.out, "rho_w")) << "no buoyancy formula for a dry medium:\n" << r.out;
  EXPECT_FALSE(contains(r.out, "H.L. |")) << "no H.L. boundary for a dry medium:\n" << r.out;
  EXPECT_TRUE(contains(r.out, "no H.L. band")) << r.out;
  EXPECT_TRUE(contains(r.out, "rigid | G.E.L. at mu")) << r.out;
  // The saturated report keeps them.
  r = run_liquefy("thresholds " + lab_scene);
  EXPECT_TRUE(contains(r.out, "rho_w")) << r.out;
  EXPECT_TRUE(contains(r.out, "H.L. | G.E.L.")) << r.out;
}

TEST(Cli, HalfLifeLabelStatesTheDragLawInUse) {
  auto r = run_liquefy("sink " + lab_scene);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "linearized, asymptotic half-life: C / PGV)")) << r.out;
  r = run_liquefy("sink " + lab_scene + " --set drag.pgv_exponent=1.5");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "(C/PGV) (PGV/pgv_reference)^(1-n)")) << r.out;
  EXPECT_FALSE(contains(r.out, "PGV^n")) << r.out;
}

TEST(Cli, UnknownTableFromSetNamesTheFlagNotLineZero) {
  const std::string args = "sink " + lab_scene + " --set foo.bar=1";
  expect_bad_input(args, {"--set foo.bar=1", "foo"});
  EXPECT_FALSE(contains(run_liquefy(args).err, ":0:0"));
}

TEST(Cli, RunSizesAndDurationsAreBounded) {
  expect_bad_input("sink " + lab_scene + " --set solver.output_points=10000000000",
                   {"solver.output_points", "1000000"});
  expect_bad_input("sink " + lab_scene + " --set solver.max_time_factor=1e300", {"solver.max_time_factor", "1e+06"});
  for (const char* d : {"1e300", "1e-300"})
    expect_bad_input("sink " + lab_scene + " --set shaking.duration=" + d, {"shaking.duration"});
  const auto r = run_liquefy("sink " + lab_scene + " --set solver.max_time_factor=1e6 --json");
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST(Cli, SinkWithoutShakingNamesTheSceneFile) {
  TempDir dir;
  std::string text = lab_text();
  text = without_line(without_line(text, "amplitude ="), "frequency =");
  text = replaced(text, "[shaking]", "");
  const std::string path = dir.write("still.toml", text);
  expect_bad_input("sink " + quoted(path), {path + ": shaking is required by sink"});
  EXPECT_EQ(run_liquefy("thresholds " + quoted(path)).code, 0);
}

TEST(Cli, OutputOntoTheSceneOrOntoTheOtherOutputIsRefused) {
  TempDir dir;
  const std::string scene = dir.write("scene.toml", lab_text());
  const std::string before = slurp(scene);
  // --out is the scene, by the same or another spelling of its path.
  for (const std::string& out : {scene, dir.file("./scene.toml"), dir.file("sub/../scene.toml")}) {
    expect_bad_input("sink " + quoted(scene) + " --out " + quoted(out), {"--out", "scene file"});
    EXPECT_EQ(slurp(scene), before) << "the scene was overwritten";
  }
  expect_bad_input("sink " + quoted(scene) + " --plot " + quoted(scene), {"--plot", "scene file"});
  EXPECT_EQ(slurp(scene), before);
  // --out and --plot one file: nothing is written.
  const std::string both = dir.file("both.out");
  expect_bad_input("sink " + quoted(scene) + " --out " + quoted(both) + " --plot " + quoted(both), {"--plot", "--out"});
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"scene.toml"});
}

TEST(Cli, FailedPlotWritesNoCsv) {
  // gnuplot missing (PATH without it, for liquefy only): the chart is rendered first and
  // fails, so the CSV is never written.
  TempDir dir;
  const std::string csv = dir.file("lab.csv"), png = dir.file("lab.png");
  const std::string args = "sink " + lab_scene + " --out " + quoted(csv) + " --plot " + quoted(png);
  const auto r = run_liquefy_with_env("PATH=/nonexistent", args);
  SCOPED_TRACE(describe("PATH=/nonexistent liquefy " + args, r));
  EXPECT_EQ(r.code, 4);
  EXPECT_TRUE(contains(r.err, "gnuplot"));
  EXPECT_FALSE(fs::exists(csv));
  EXPECT_FALSE(fs::exists(png));
  EXPECT_TRUE(dir.entries().empty()) << "no temporaries left behind";
}
