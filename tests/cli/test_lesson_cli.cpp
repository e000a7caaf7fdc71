// `liquefy lesson`: the page is written self-contained with the scene's values in it (the
// browser tests, label browser, check what it computes), and bad input is refused with exit 2
// and no page.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "run_binary.hpp"

namespace {

namespace fs = std::filesystem;
using liquefy::test::has;
using liquefy::test::run_liquefy;
using liquefy::test::slurp;

struct Dir : liquefy::test::TempDir {
  explicit Dir(const std::string& name) : TempDir("lesson_cli_" + name) {}
};

TEST(LessonCli, WritesOneSelfContainedPageWithTheScenesValues) {
  Dir dir("page");
  const auto r =
      run_liquefy("lesson models/footing_on_sand.toml --set intruder.density=410 --out '" + dir / "l.html" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "open it in a web browser")) << r.out;
  const std::string page = slurp(dir / "l.html");
  EXPECT_TRUE(page.starts_with("<!doctype html>"));
  EXPECT_FALSE(has(page, "@LIQUEFY_SCENE_JSON@")) << "the placeholder was not filled";
  // The scene's own values (the --set one included), as the page's sliders start from them.
  EXPECT_TRUE(has(page, "\"shape\": \"box\"")) << page.substr(0, 200);
  EXPECT_TRUE(has(page, "\"density\": 410,"));
  EXPECT_TRUE(has(page, "\"source\": \"models/footing_on_sand.toml\""));
  // Nothing fetched from anywhere: no external script, stylesheet or image.
  EXPECT_FALSE(has(page, "<script src")) << "external script";
  EXPECT_FALSE(has(page, "<link")) << "external stylesheet";
  EXPECT_FALSE(has(page, "http://"));
  EXPECT_FALSE(has(page, "https://"));
  // Nothing left beside it (written through a temporary that is renamed into place).
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator{}), 1);

  const auto j = run_liquefy("lesson models/lab_experiment.toml --json --out '" + dir / "j.html" + "'");
  ASSERT_EQ(j.code, 0) << j.err;
  EXPECT_TRUE(has(j.out, "\"bytes\": " + std::to_string(fs::file_size(dir / "j.html")))) << j.out;
}

TEST(LessonCli, AScenePathCannotEndTheScriptThatHoldsIt) {
  Dir dir("script");
  fs::create_directories(dir.path / "a</script>b");
  fs::copy_file(std::string(LIQUEFY_SOURCE_DIR) + "/models/lab_experiment.toml", dir.path / "a</script>b" / "s.toml");
  const auto r =
      run_liquefy("lesson '" + (dir.path / "a</script>b" / "s.toml").string() + "' --out '" + dir / "l.html" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string page = slurp(dir / "l.html");
  EXPECT_TRUE(has(page, "a<\\/script>b")) << "the path's </ must be written <\\/ inside the script";
  EXPECT_FALSE(has(page, "a</script>b"));
}

TEST(LessonCli, EmbedsADemRunsChiSubsampled) {
  Dir dir("dem");
  const std::string run = "fits/paper_dem/hl/sat_g0.1_f12_s1.csv";
  const auto rows = [&] {
    std::ifstream in(std::string(LIQUEFY_SOURCE_DIR) + "/" + run);
    long n = -1;  // the column line is not a row
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && line[0] != '#') ++n;
    return n;
  }();
  ASSERT_GT(rows, 1000) << "the run should be longer than the page's 1000 points, to test the subsampling";
  const auto r = run_liquefy("lesson models/paper_dem.toml --dem " + run + " --out '" + dir / "l.html" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string page = slurp(dir / "l.html");
  EXPECT_TRUE(has(page, "\"rows\": " + std::to_string(rows))) << "the run's row count";
  EXPECT_TRUE(has(page, "\"source\": \"" + run + "\""));
  // At most 1000 points (and the last row): count the commas of the t array.
  const auto t0 = page.find("\"t\": ["), t1 = page.find(']', t0);
  ASSERT_NE(t0, std::string::npos);
  const auto points = std::count(page.begin() + static_cast<long>(t0), page.begin() + static_cast<long>(t1), ',') + 1;
  EXPECT_GE(points, 500);
  EXPECT_LE(points, 1001);

  const auto missing = run_liquefy("lesson models/paper_dem.toml --dem nonexistent.csv --out '" + dir / "m.html" + "'");
  EXPECT_NE(missing.code, 0);
  EXPECT_TRUE(has(missing.err, "nonexistent.csv")) << missing.err;
  EXPECT_FALSE(fs::exists(dir / "m.html"));
}

TEST(LessonCli, BadInputIsRefusedWithoutAPage) {
  Dir dir("bad");
  auto missing = run_liquefy("lesson models/lab_experiment.toml");
  EXPECT_EQ(missing.code, 2);
  EXPECT_TRUE(has(missing.err, "--out")) << missing.err;

  const std::string scene = dir / "s.toml";
  fs::copy_file(std::string(LIQUEFY_SOURCE_DIR) + "/models/lab_experiment.toml", scene);
  const std::string before = slurp(scene);
  auto clash = run_liquefy("lesson '" + scene + "' --out '" + scene + "'");
  EXPECT_EQ(clash.code, 2);
  EXPECT_TRUE(has(clash.err, "--out")) << clash.err;
  EXPECT_TRUE(has(clash.err, "is the scene file")) << clash.err;
  EXPECT_EQ(slurp(scene), before);

  auto bad = run_liquefy("lesson models/lab_experiment.toml --set medium.porosity=1.5 --out '" + dir / "l.html" + "'");
  EXPECT_EQ(bad.code, 2);
  EXPECT_TRUE(has(bad.err, "medium.porosity")) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "l.html"));
}

}  // namespace
