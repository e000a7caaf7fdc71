// Classes of bad input of the README's "Bad input" table that no other CLI test covers:
// usage errors, values beyond the limits that keep the arithmetic finite, a truncated
// trajectory row, a corrupt checkpoint, a calibration that is not TOML. Each names the file
// (and line) or the flag, the key and the allowed range, and exits non-zero.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "run_binary.hpp"

namespace {

namespace fs = std::filesystem;
using liquefy::test::has;
using liquefy::test::run_liquefy;

const std::string lab = "models/lab_experiment.toml";

struct Dir : liquefy::test::TempDir {
  explicit Dir(const std::string& name) : TempDir("bad_input_cli_" + name) {}
};

}  // namespace

TEST(BadInputCli, UnknownCommandOrFlagIsAUsageErrorWithExit2) {
  auto r = run_liquefy("sinc " + lab);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "sinc")) << r.err;
  r = run_liquefy("sink " + lab + " --outt x.csv");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "--outt")) << r.err;
}

TEST(BadInputCli, ValuesBeyondTheLimitsThatKeepTheArithmeticFiniteAreRefused) {
  struct Case {
    std::string set, key, range;
  };
  for (const auto& c : std::vector<Case>{
           {"intruder.density=1e300", "intruder.density", "density <= 100000"},
           {"medium.grain_density=1e6", "medium.grain_density", "grain_density <= 100000"},
           {"medium.friction=50", "medium.friction", "friction <= 10"},
           {"drag.constant=1e300", "drag.constant", "constant <= 1e+06"},
           // 100 m at 1.6 Hz: Gamma = 100 (2 pi 1.6)^2 / 9.81 = 1031.
           {"shaking.amplitude=100", "shaking.amplitude", "Gamma <= 1000"},
       }) {
    const auto r = run_liquefy("sink " + lab + " --set " + c.set);
    EXPECT_EQ(r.code, 2) << c.set << "\n" << r.err;
    EXPECT_TRUE(has(r.err, "--set " + c.set)) << r.err;
    EXPECT_TRUE(has(r.err, c.key)) << r.err;
    EXPECT_TRUE(has(r.err, c.range)) << r.err;
  }
}

TEST(BadInputCli, ATruncatedTrajectoryRowNamesTheFileAndLineWithExit2) {
  // What a writer killed mid-row would leave (liquefy's own files are renamed into place whole).
  Dir d("truncated");
  std::ofstream(d / "cut.csv") << "# liquefy 0.1.0 sink trajectory\nt_s,h_m,chi\n0,0.01,1\n0.1,0.02";
  const auto r = run_liquefy("analyze '" + d / "cut.csv" + "'");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "cut.csv:4")) << r.err;
  EXPECT_TRUE(has(r.err, "fields")) << r.err;
}

TEST(BadInputCli, ACorruptCheckpointIsAnIoErrorNamingItWithExit4) {
  Dir d("checkpoint");
  std::ofstream(d / "x.ckpt") << "not a checkpoint";
  const auto r = run_liquefy(
      "dem models/paper_dem.toml --set dem.count=120 --set dem.box_width=0.05 --no-progress "
      "--duration 0.01 --bed-cache '" +
      d / "cache" + "' --checkpoint '" + d / "x.ckpt" + "' --out '" + d / "run.csv" + "'");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_TRUE(has(r.err, d / "x.ckpt")) << r.err;
  EXPECT_TRUE(has(r.err, "cannot resume from it")) << r.err;
  EXPECT_TRUE(has(r.err, "remove it")) << r.err;
  EXPECT_FALSE(fs::exists(d / "run.csv"));
  EXPECT_TRUE(fs::exists(d / "x.ckpt"));  // left for the user to look at, not overwritten
}

TEST(BadInputCli, ACalibrationThatIsNotTomlNamesItsLineWithExit2) {
  Dir d("calibration");
  std::ofstream(d / "c.toml") << "[drag]\nconstant = = 0.02\n";
  const auto r = run_liquefy("sink " + lab + " --calibration '" + d / "c.toml" + "'");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, d / "c.toml" + ":2")) << r.err;
}
