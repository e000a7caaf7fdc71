// sink --batch's engine (io/batch.hpp): rows agree with run_sink on the same scene, results
// keep input order across threads and chunks, and a bad row anywhere leaves no output.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "liquefy/core/error.hpp"
#include "liquefy/io/batch.hpp"
#include "liquefy/io/scene_reader.hpp"
#include "liquefy/sinking/sink.hpp"

namespace fs = std::filesystem;
using liquefy::ConfigError;

namespace {

const std::string footing = std::string(LIQUEFY_SOURCE_DIR) + "/models/footing_on_sand.toml";

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string f;
  while (std::getline(ss, f, sep)) out.push_back(f);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

// The data rows of a results CSV, each split into its fields.
std::vector<std::vector<std::string>> result_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  bool header = true;
  for (const auto& line : split(text, '\n')) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    rows.push_back(split(line, ','));
  }
  return rows;
}

struct TempFile {
  fs::path path;
  explicit TempFile(const std::string& name, const std::string& text)
      : path(fs::temp_directory_path() / ("liquefy_batch_" + name + "_" + std::to_string(::getpid()))) {
    std::ofstream(path) << text;
  }
  ~TempFile() {
    std::error_code ec;
    fs::remove(path, ec);
  }
};

}  // namespace

// Each row through the batch against run_sink on the scene with the same keys --set: the rigid,
// dry and closed-form rows are the same formulas (h_eq a division in both), so they agree to
// rounding (1e-12 of the depth); the ODE row (an underdamped box: drag constant 100x smaller)
// runs CVODE at rtol 1e-8 on another output grid, so to about 1e-7 of the depth: 1e-6 allowed.
TEST(Batch, RowsAgreeWithRunSinkOnTheSameScene) {
  const auto base = liquefy::io::load_scene(footing);
  const std::string header =
      "shaking.amplitude_m,shaking.frequency_Hz,intruder.density_kg_m3,intruder.initial_depth_m,medium.saturated,drag.constant_m";
  const std::vector<std::vector<std::string>> values = {
      {"0.005", "1.5", "400", "1.5", "true", "2"},      // Gamma 0.045: rigid
      {"0.0442", "1.5", "400", "1.5", "true", "2"},     // the scene: H.L., closed form
      {"0.0442", "1.5", "300", "0.5", "true", "20"},    // lighter, shallower, more drag
      {"0.1", "1.5", "450", "1.5", "true", "2"},        // Gamma 0.9: G.E.L.
      {"0.0442", "1.5", "400", "1.5", "false", "2"},    // dry
      {"0.0442", "1.5", "400", "1.5", "true", "0.02"},  // little drag: underdamped, CVODE
  };
  const char* keys[] = {"shaking.amplitude",      "shaking.frequency", "intruder.density",
                        "intruder.initial_depth", "medium.saturated",  "drag.constant"};
  std::string text = header + "\n";
  for (const auto& v : values) text += v[0] + "," + v[1] + "," + v[2] + "," + v[3] + "," + v[4] + "," + v[5] + "\n";
  TempFile in("agree.csv", text);
  const fs::path out = in.path.string() + ".out";
  liquefy::io::run_batch(base, in.path.string(), out.string(), {});
  std::ifstream f(out);
  std::stringstream ss;
  ss << f.rdbuf();
  fs::remove(out);
  const auto rows = result_rows(ss.str());
  ASSERT_EQ(rows.size(), values.size());
  bool closed_form = false, integrated = false;
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::vector<std::string> sets;
    for (std::size_t k = 0; k < 6; ++k) sets.push_back(std::string(keys[k]) + "=" + values[i][k]);
    const auto scene = liquefy::io::load_scene(footing, sets);
    const auto r = liquefy::sinking::run_sink(scene.scene, scene.solver);
    const auto& row = rows[i];
    ASSERT_EQ(row.size(), 18u);                // the columns of BatchEngine::output_columns()
    EXPECT_EQ(row[0], std::to_string(i + 2));  // line numbers: the header is line 1
    EXPECT_EQ(row[1], liquefy::physics::regime_names.name(r.regime));
    const bool ode = row[8].find("cvode") != std::string::npos;
    closed_form |= row[8].find("closed-form") != std::string::npos;
    integrated |= ode;
    const double tol = (ode ? 1e-6 : 1e-12) * std::max(r.h_final, 1.0);
    EXPECT_NEAR(std::stod(row[6]), r.h_final, tol) << "row " << i;
    EXPECT_NEAR(std::stod(row[7]), r.settlement, tol) << "row " << i;
    EXPECT_NEAR(std::stod(row[2]), r.gamma, 1e-12 * r.gamma);
    EXPECT_EQ(row[4].empty(), !r.h_eq) << "row " << i;
    if (r.h_eq) {
      EXPECT_NEAR(std::stod(row[4]), *r.h_eq, 1e-12 * *r.h_eq);
    }
    EXPECT_EQ(row[9], liquefy::sinking::status_names.name(r.result.status)) << "row " << i;
  }
  EXPECT_TRUE(closed_form);
  EXPECT_TRUE(integrated);
}

// 200k rows in chunks of 30k (the last one partial) over 2 threads: row i has amplitude
// A_i = 1e-3 + 1e-7 i, so its Gamma = A_i (2 pi f)^2 / g identifies it; every output row must
// be the input row of its place.
TEST(Batch, KeepsInputOrderAcrossThreadsAndChunks) {
  const auto base = liquefy::io::load_scene(footing);
  const int n = 200000;
  std::string text = "# a comment line\nshaking.amplitude_m\n";
  for (int i = 0; i < n; ++i) text += std::to_string(1e-3 + 1e-7 * i) + "\n";
  TempFile in("order.csv", text);
  const fs::path out = in.path.string() + ".out";
  liquefy::io::BatchOptions o;
  o.threads = 2;
  o.chunk_rows = 30000;
  std::size_t progress_calls = 0;
  o.progress = [&](std::size_t) { ++progress_calls; };
  const auto s = liquefy::io::run_batch(base, in.path.string(), out.string(), o);
  EXPECT_EQ(s.rows, static_cast<std::size_t>(n));
  EXPECT_EQ(progress_calls, 7u);  // ceil(200000 / 30000)
  std::ifstream f(out);
  std::stringstream ss;
  ss << f.rdbuf();
  fs::remove(out);
  const auto rows = result_rows(ss.str());
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(n));
  const double w2 = std::pow(2.0 * liquefy::pi * 1.5, 2);
  for (int i = 0; i < n; ++i) {
    ASSERT_EQ(rows[i][0], std::to_string(i + 3)) << i;
    const double a = std::stod(std::to_string(1e-3 + 1e-7 * i));
    ASSERT_NEAR(std::stod(rows[i][2]), a * w2 / liquefy::standard_gravity, 1e-12) << i;
  }
}

// A bad row in a later chunk: the chunks before it were already streamed to the temporary,
// which must go too.
TEST(Batch, ABadRowInALaterChunkLeavesNoOutput) {
  const auto base = liquefy::io::load_scene(footing);
  std::string text = "medium.porosity\n";
  for (int i = 0; i < 50; ++i) text += i == 37 ? "1.5\n" : "0.4\n";
  TempFile in("late.csv", text);
  const fs::path out = in.path.string() + ".out";
  liquefy::io::BatchOptions o;
  o.chunk_rows = 10;
  try {
    liquefy::io::run_batch(base, in.path.string(), out.string(), o);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    EXPECT_EQ(e.problems()[0].where, in.path.string() + ":39");
    EXPECT_EQ(e.problems()[0].key, "medium.porosity");
    EXPECT_NE(e.problems()[0].message.find("= 1.5 violates 0 < porosity < 1"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
  for (const auto& entry : fs::directory_iterator(fs::temp_directory_path()))
    EXPECT_EQ(entry.path().string().find(out.filename().string() + ".tmp"), std::string::npos) << entry.path();
}

// The batch applies the scene reader's cross-key checks too, naming the row.
TEST(Batch, RelationsBetweenKeysAreCheckedPerRow) {
  const auto base = liquefy::io::load_scene(footing);
  TempFile in("rel.csv", "medium.fluid_density_kg_m3,medium.layer_thickness_m\n1000,15\n2700,15\n1000,1\n");
  try {
    liquefy::io::run_batch(base, in.path.string(), in.path.string() + ".out", {});
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.problems().size(), 2u) << e.what();
    EXPECT_EQ(e.problems()[0].where, in.path.string() + ":3");
    EXPECT_EQ(e.problems()[0].key, "medium.fluid_density");
    EXPECT_NE(e.problems()[0].message.find("violates fluid_density < grain_density = 2650"), std::string::npos);
    EXPECT_EQ(e.problems()[1].where, in.path.string() + ":4");
    EXPECT_NE(e.problems()[1].message.find("= 1.5 m violates initial_depth < medium.layer_thickness = 1 m"),
              std::string::npos)
        << e.what();
  }
}

namespace {
// The results of `text` as a batch over the footing scene (with `options`), as text.
std::string batch_text(const std::string& name, const std::string& text, liquefy::io::BatchOptions options = {},
                       const std::vector<std::string>& sets = {}) {
  const auto base = liquefy::io::load_scene(footing, sets);
  TempFile in(name, text);
  const fs::path out = in.path.string() + ".out";
  liquefy::io::run_batch(base, in.path.string(), out.string(), options);
  std::ifstream f(out);
  std::stringstream ss;
  ss << f.rdbuf();
  fs::remove(out);
  return ss.str();
}
}  // namespace

// Columns that name no scene table (a site id, a comment) are copied to the end of each
// result row under their own names; a column that names a table but no key is still refused.
TEST(Batch, ColumnsThatAreNotSceneKeysAreCopied) {
  const std::string text =
      batch_text("copy.csv", "site,shaking.amplitude_m,comment\nA-1,0.0442,north\nB-2,0.005,south\n");
  EXPECT_NE(text.find(",notes,site,comment\n"), std::string::npos) << text;
  const auto rows = result_rows(text);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0][rows[0].size() - 2], "A-1");
  EXPECT_EQ(rows[1].back(), "south");
  EXPECT_THROW(batch_text("typo.csv", "site,shaking.amplitud_m\nA,0.04\n"), ConfigError);
}

// --id-column: the named column must be in the header (else a problem naming the flag and
// the header's columns), and is copied even when it looks like a scene key.
TEST(Batch, IdColumnMustExistAndIsCopied) {
  liquefy::io::BatchOptions o;
  o.id_column = "site.id";
  const std::string text = batch_text("id.csv", "site.id,shaking.amplitude_m\nX7,0.0442\n", o);
  EXPECT_NE(text.find(",notes,site.id\n"), std::string::npos) << text;
  EXPECT_EQ(result_rows(text)[0].back(), "X7");
  o.id_column = "site";
  try {
    batch_text("noid.csv", "shaking.amplitude_m\n0.0442\n", o);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    EXPECT_EQ(e.problems()[0].key, "--id-column");
    EXPECT_EQ(e.problems()[0].message, "= 'site' is not a column of the header: its columns are shaking.amplitude_m");
  }
}

// A UTF-8 byte-order mark before the header (a spreadsheet's "CSV UTF-8") is not part of the
// first column's name.
TEST(Batch, AByteOrderMarkIsSkipped) {
  const auto rows = result_rows(batch_text("bom.csv", "\xEF\xBB\xBFshaking.amplitude_m\n0.0442\n"));
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0][1], "hl");
}

// The notes column: a G.E.L. row keeps "outside the calibrated range", a negative settlement
// is labelled uplift, a rigid row has none; and the provenance columns say C and where from.
TEST(Batch, RowsKeepTheirNotesAndTheDragProvenance) {
  // Gamma 0.9 with a light building deeply embedded: G.E.L., rises to h_eq < h0.
  const std::string text = batch_text("notes.csv",
                                      "intruder.density_kg_m3,intruder.initial_depth_m,shaking.amplitude_m\n"
                                      "300,4,0.1\n400,1.5,0.005\n");
  const auto rows = result_rows(text);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0][1], "gel");
  EXPECT_LT(std::stod(rows[0][7]), 0.0);
  EXPECT_EQ(rows[0][17], "G.E.L.: outside the calibrated range; uplift: settlement < 0 (the intruder rose)");
  EXPECT_EQ(rows[1][1], "rigid");
  EXPECT_EQ(rows[1][17], "");
  EXPECT_EQ(rows[0][13], "2");      // drag_constant_m: the scene's
  EXPECT_EQ(rows[0][14], "scene");  // drag_constant_source
  EXPECT_NE(text.find("# drag: C from scene (" + footing + ":41:12)"), std::string::npos) << text;
  // h_max of a rising intruder is h0, at t = 0.
  EXPECT_EQ(rows[0][10], "4");
  EXPECT_EQ(rows[0][11], "0");
}

// A drag.constant_se_m column gives each moving row its settlement interval (C -+ 2 s.e.),
// bracketing the settlement; a drag.constant_m column makes the source "column"; the paper's
// C on the 12 x 20 m footing is noted as outside its calibrated scale.
TEST(Batch, AStandardErrorColumnGivesASettlementInterval) {
  const auto rows = result_rows(batch_text("se.csv", "drag.constant_m,drag.constant_se_m\n2,0.5\n0.02,0\n"));
  ASSERT_EQ(rows.size(), 2u);
  const double s = std::stod(rows[0][7]), lo = std::stod(rows[0][15]), hi = std::stod(rows[0][16]);
  EXPECT_LT(lo, s);
  EXPECT_GT(hi, s);
  EXPECT_EQ(rows[0][14], "column");
  EXPECT_EQ(rows[1][15], rows[1][7]);  // s.e. 0: the interval is the value
  EXPECT_NE(rows[1][17].find("C is the paper's 0.02 m: intruder outside its calibrated scale"), std::string::npos)
      << rows[1][17];
  // Without a s.e. the interval columns are empty.
  EXPECT_EQ(result_rows(batch_text("nose.csv", "drag.constant_m\n2\n"))[0][15], "");
}

// The reader's Gamma_GEL_im < 0 refusal applies per row too, naming the row.
TEST(Batch, ANegativeGammaGelImmersedRowIsRefused) {
  try {
    batch_text("neg.csv", "intruder.density_kg_m3\n400\n0.4\n");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.problems().size(), 1u) << e.what();
    EXPECT_EQ(e.problems()[0].key, "intruder.density_kg_m3");
    EXPECT_NE(e.problems()[0].where.find(":3"), std::string::npos);
    EXPECT_NE(e.problems()[0].message.find("Gamma_GEL_im"), std::string::npos);
  }
}
