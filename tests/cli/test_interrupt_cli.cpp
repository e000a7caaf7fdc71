// Ctrl-C and SIGTERM (issue: "nothing lost on a crash or Ctrl-C"): `dem` and `sweep` stopped
// by SIGINT/SIGTERM save what they have, say how to resume, exit 128 + signal, and the same
// command then finishes the work. The signal comes from `timeout --preserve-status -s SIG`
// a few seconds in, wherever the run then is (packing, settling or shaking), or, for the
// sweep, once its first run is done; every stage must honour it.
#include <gtest/gtest.h>

#include <filesystem>

#include "kill_resume.hpp"

namespace {

namespace fs = std::filesystem;
using liquefy::test::has;
using liquefy::test::run_liquefy;
using liquefy::test::run_prefixed;
using liquefy::test::slurp;
using liquefy::test::TempDir;
namespace kill = liquefy::test::kill;

}  // namespace

TEST(InterruptCli, ADemRunStoppedByCtrlCSavesItsTrajectoryAndCheckpointAndResumes) {
  TempDir d("interrupt_dem");
  const std::string cache = " --bed-cache '" + kill::bed_cache() + "'";
  ASSERT_EQ(run_liquefy("dem " + kill::small_scene + " --duration 0.01" + cache).code, 0);  // the bed, cached
  const std::string args = "dem " + kill::small_scene + " --duration 2" + cache + " --checkpoint '" + d / "t.ckpt" +
                           "' --out '" + d / "t.csv" + "'";
  auto r = run_prefixed("timeout --preserve-status -s INT 3", args);
  ASSERT_EQ(r.code, 130) << r.err;
  EXPECT_TRUE(has(r.err, "interrupted (SIGINT)")) << r.err;
  if (fs::exists(d / "t.csv")) {  // stopped while shaking: the trajectory so far, marked
    EXPECT_TRUE(has(slurp(d / "t.csv"), "# stopped early: interrupted (SIGINT) at t = "));
    EXPECT_TRUE(fs::exists(d / "t.ckpt"));
    EXPECT_TRUE(has(r.err, "rerun the same command to resume from")) << r.err;
  }
  EXPECT_TRUE(kill::temporaries(d.path).empty());
  r = run_liquefy(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(has(slurp(d / "t.csv"), "stopped early")) << "the resumed run is whole";
  EXPECT_FALSE(fs::exists(d / "t.ckpt"));
}

TEST(InterruptCli, ASweepStoppedBySigtermWritesItsIndexAndResumes) {
  TempDir d("interrupt_sweep");
  const std::string args = "sweep " + kill::small_scene +
                           " --gamma 0.1,0.2 --frequency 12 --duration 0.3 --jobs 1 --bed-cache '" + kill::bed_cache() +
                           "' --out '" + d / "runs" + "'";
  // SIGTERM 0.3 s after the first run's CSV is written, i.e. within the second (1-2 s of
  // shaking alone): progress-triggered, so a fast machine cannot finish the sweep before it,
  // as it could under a fixed `timeout 4`.
  auto r = liquefy::test::run_signalled_when(args, "[ -e '" + (d / "runs/sat_g0.1_f12.csv") + "' ]", 0.3, "TERM");
  ASSERT_EQ(r.code, 143) << r.err;
  EXPECT_TRUE(has(r.err, "interrupted (SIGTERM)")) << r.err;
  if (has(r.err, "sweep interrupted")) {
    EXPECT_TRUE(fs::exists(d / "runs/index.csv"));
  }
  EXPECT_TRUE(kill::temporaries(d.path).empty());
  // A run stopped while shaking kept its checkpoint; the resumed sweep names what it continues.
  std::string kept;
  for (const std::string run : {"sat_g0.1_f12", "sat_g0.2_f12"})
    if (fs::exists(d / ("runs/checkpoints/" + run + ".ckpt"))) kept += (kept.empty() ? "" : ", ") + run;
  r = run_liquefy(args);
  ASSERT_EQ(r.code, 0) << r.err;
  if (kept.empty())
    EXPECT_FALSE(has(r.err, "resuming from")) << r.err;
  else
    EXPECT_TRUE(has(r.err, "liquefy: resuming from their checkpoints: " + kept + "\n")) << r.err;
  const std::string index = slurp(d / "runs/index.csv");
  EXPECT_TRUE(has(index, "sat_g0.1_f12,")) << index;
  EXPECT_TRUE(has(index, "sat_g0.2_f12,")) << index;
}
