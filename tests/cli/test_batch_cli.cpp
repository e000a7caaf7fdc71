// `liquefy sink SCENE --batch sites.csv --out results.csv`: the real binary on the example
// sites, agreement with `liquefy sink` row by row, and every class of bad input: exit 2,
// a message naming the file (and line), the column and the allowed values, and no output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "json.hpp"
#include "run_binary.hpp"

namespace fs = std::filesystem;
using liquefy::test::has;
using liquefy::test::run_liquefy;
using liquefy::test::slurp;
using liquefy::test::TempDir;

namespace {

using liquefy::test::json_number;

const std::string footing = "models/footing_on_sand.toml";

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Exit 2, every needle in stderr, and nothing but the inputs left in the directory.
void expect_refused(const TempDir& d, const std::string& args, const std::vector<std::string>& needles,
                    std::size_t inputs, int code = 2) {
  const auto r = run_liquefy(args);
  EXPECT_EQ(r.code, code) << args << "\n" << r.err;
  for (const auto& n : needles) EXPECT_TRUE(has(r.err, n)) << "missing '" << n << "' in:\n" << r.err;
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(d.path)) {
    ++files;
    EXPECT_NE(e.path().filename(), "out.csv");
  }
  EXPECT_EQ(files, inputs) << args;
}

}  // namespace

TEST(BatchCli, TheExampleSitesRunAndEveryRowHasAResult) {
  TempDir d("batch_example");
  const auto r = run_liquefy("sink " + footing + " --batch models/sites_example.csv --out " + d / "out.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "36 rows")) << r.out;
  const std::string text = slurp(d / "out.csv");
  EXPECT_TRUE(has(text, "# units: "));
  // The columns before `notes` keep their places; later ones were appended after them.
  EXPECT_TRUE(
      has(text,
          "\nline,regime,gamma,pgv_m_s,h_eq_m,t_half_s,h_final_m,settlement_m,model,status,h_max_m,t_h_max_s,"
          "t_full_immersion_s,drag_constant_m,drag_constant_source,settlement_low_m,settlement_high_m,notes\n"));
  EXPECT_FALSE(has(text, "nan")) << text;
  std::size_t rows = 0;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#' && line.rfind("line,", 0) != 0) ++rows;
  EXPECT_EQ(rows, 36u);
}

// The command line end to end against `liquefy sink --json` with the same keys --set: the
// closed-form rows agree to the 17 significant digits both print (1e-12 relative), the ODE
// row (drag constant 0.02 m: an underdamped box) to CVODE's tolerance on two output grids (1e-6).
TEST(BatchCli, RowsAgreeWithSinkOnTheSameScene) {
  TempDir d("batch_agree");
  write(d / "sites.csv",
        "shaking.amplitude_m,intruder.density_kg_m3,drag.constant_m\n0.0442,400,2\n0.03,350,5\n0.0442,400,0.02\n");
  const auto r = run_liquefy("sink " + footing + " --batch " + d / "sites.csv" + " --out " + d / "out.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream in(slurp(d / "out.csv"));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#' && line.rfind("line,", 0) != 0) lines.push_back(line);
  ASSERT_EQ(lines.size(), 3u);
  const char* sets[3] = {"--set shaking.amplitude=0.0442 --set intruder.density=400 --set drag.constant=2",
                         "--set shaking.amplitude=0.03 --set intruder.density=350 --set drag.constant=5",
                         "--set shaking.amplitude=0.0442 --set intruder.density=400 --set drag.constant=0.02"};
  for (int i = 0; i < 3; ++i) {
    const auto s = run_liquefy("sink " + footing + " " + sets[i] + " --json");
    ASSERT_EQ(s.code, 0) << s.err;
    std::vector<std::string> f;
    std::istringstream row(lines[i]);
    for (std::string x; std::getline(row, x, ',');) f.push_back(x);
    ASSERT_EQ(std::count(lines[i].begin(), lines[i].end(), ','), 17)
        << lines[i];  // 18 fields, the last (notes) may be empty
    const double h = json_number(s.out, "h_final");
    const bool ode = has(f[8], "cvode");
    EXPECT_EQ(ode, i == 2) << lines[i];
    EXPECT_NEAR(std::stod(f[6]), h, (ode ? 1e-6 : 1e-12) * h) << lines[i] << "\n" << s.out;
    EXPECT_TRUE(has(s.out, "\"regime\": \"" + f[1] + "\"")) << s.out;
  }
}

TEST(BatchCli, SphereAndDiscRowsTakeTheOverdampedTravelTimeWhereTheLadderAllowsIt) {
  // The lab sphere and the paper's disc with drag constants from the paper's 0.02 m (the lab
  // sphere overshoots: inertial ODE) up to 0.3 m (strongly damped: the overdamped model, by its
  // travel time instead of CVODE). Each row against `sink` on the same scene: the same model;
  // the depth to the ODE's share of the default tolerance 2e-2, 0.1 x 2e-2 of |h0 - h_eq|
  // (sink's CVODE run is itself that far off the exact curve at most).
  TempDir d("batch_round");
  write(d / "sites.csv", "drag.constant_m,shaking.duration_s\n0.3,4\n0.3,40\n0.02,4\n");
  struct Scene {
    std::string path, shape;
  };
  for (const Scene& scene : {Scene{"models/lab_experiment.toml", "sphere"}, Scene{"models/paper_dem.toml", "disc"}}) {
    const auto r = run_liquefy("sink " + scene.path + " --batch " + d / "sites.csv" + " --out " + d / "out.csv");
    ASSERT_EQ(r.code, 0) << r.err;
    std::istringstream in(slurp(d / "out.csv"));
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && line[0] != '#' && line.rfind("line,", 0) != 0) lines.push_back(line);
    ASSERT_EQ(lines.size(), 3u);
    const char* sets[3] = {"--set drag.constant=0.3 --set shaking.duration=4",
                           "--set drag.constant=0.3 --set shaking.duration=40",
                           "--set drag.constant=0.02 --set shaking.duration=4"};
    for (int i = 0; i < 3; ++i) {
      const auto s = run_liquefy("sink " + scene.path + " " + sets[i] + " --json");
      ASSERT_EQ(s.code, 0) << s.err;
      std::vector<std::string> f;
      std::istringstream row(lines[i]);
      for (std::string x; std::getline(row, x, ',');) f.push_back(x);
      const std::string model = f[8].substr(0, f[8].find('/'));
      EXPECT_TRUE(has(s.out, "\"model\": \"" + model + "\"")) << scene.shape << " " << lines[i] << "\n" << s.out;
      if (i < 2) {
        EXPECT_EQ(f[8], "overdamped/exact-overdamped") << scene.shape << " " << lines[i];
      }
      const double h = json_number(s.out, "h_final"), h0 = json_number(s.out, "h0"), h_eq = json_number(s.out, "h_eq");
      EXPECT_NEAR(std::stod(f[6]), h, 2e-3 * std::abs(h_eq - h0)) << scene.shape << " " << lines[i] << "\n" << s.out;
    }
    // The lab sphere at the paper's C overshoots h_eq: that row still runs its ODE.
    if (scene.shape == "sphere") {
      EXPECT_TRUE(has(lines[2], "inertial/cvode-bdf")) << lines[2];
    }
    EXPECT_TRUE(has(r.out, "integrated (run_sink)")) << r.out;
  }
}

TEST(BatchCli, EveryClassOfBadInputIsRefusedWithoutOutput) {
  TempDir d("batch_bad");
  const std::string out = " --out " + d / "out.csv";
  const std::string sites = d / "sites.csv";
  auto run = [&](const std::string& text, const std::vector<std::string>& needles) {
    write(sites, text);
    expect_refused(d, "sink " + footing + " --batch " + sites + out, needles, 1);
  };
  expect_refused(d, "sink " + footing + " --batch " + d / "nope.csv" + out, {d / "nope.csv", "cannot be read"}, 0, 4);
  run("", {sites, "is empty"});
  run("# only a comment\n", {sites, "is empty"});
  run("medium.friction\n", {sites, "has a header but no rows"});
  run("medium.frction,medium.porosity\n0.6,0.4\n",
      {sites + ":1: medium.frction is not a column", "medium.friction", "shaking.amplitude_m", "intruder.width_m"});
  run("intruder.radius_m\n0.1\n", {sites + ":1: intruder.radius_m does not apply to the scene's intruder (box)"});
  run("medium.friction,medium.friction\n0.6,0.6\n", {"medium.friction is given twice"});
  run("shaking.amplitude_m,shaking.frequency_Hz\n0.04,1.5\nabc,1.5\n",
      {sites + ":3: shaking.amplitude_m = 'abc' is not a number (m, 1e-12 <= amplitude <= 1000)"});
  run("medium.porosity\n0.4\n1.5\n", {sites + ":3: medium.porosity = 1.5 violates 0 < porosity < 1"});
  run("shaking.duration_s\n0\n", {sites + ":2: shaking.duration_s = 0 violates 1e-06 <= duration <= 1e+07"});
  // Each limit alone can pass while Gamma = A (2 pi f)^2 / g does not (a NaN-free bound, as the scene reader's).
  run("shaking.amplitude_m,shaking.frequency_Hz\n0.01,1\n100,100\n",
      {sites + ":3: shaking.amplitude_m = 100 m at 100 Hz gives Gamma"});
  run("medium.saturated\nyes\n", {sites + ":2: medium.saturated = 'yes' is not true, false, 1 or 0"});
  run("medium.friction,medium.porosity\n0.6,0.4\n0.6\n", {sites + ":3: has 1 fields, the header has 2"});
  run("medium.friction,medium.porosity\n0.6,0.4,7\n", {sites + ":2: has 3 fields, the header has 2"});
  run("medium.friction,medium.porosity\n0.6,\n", {sites + ":2: medium.porosity = '' is not a number"});
  // The results must not overwrite an input: the sites or the scene.
  write(sites, "medium.friction\n0.6\n");
  expect_refused(d, "sink " + footing + " --batch " + sites + " --out " + sites, {"--out", "is an input of the batch"},
                 1);
  EXPECT_EQ(slurp(sites), "medium.friction\n0.6\n");
  expect_refused(d, "sink " + footing + " --batch " + sites + " --out " + footing,
                 {"--out", "is an input of the batch"}, 1);
  expect_refused(d, "sink " + footing + " --batch " + sites, {"--out is missing"}, 1);
  expect_refused(d, "sink " + footing + " --batch " + sites + out + " --plot " + d / "x.png", {"--plot"}, 1);
  expect_refused(d, "sink " + footing + " --batch " + sites + out + " --threads -1", {"--threads = -1 violates"}, 1);
  // --tolerance drives every row's model as it drives sink's; --explain is one ladder, not a batch's.
  expect_refused(d, "sink " + footing + " --batch " + sites + out + " --tolerance 0",
                 {"--tolerance", "1e-08 <= tolerance"}, 1);
  expect_refused(d, "sink " + footing + " --batch " + sites + out + " --explain",
                 {"--explain", "does not apply to --batch"}, 1);
}
