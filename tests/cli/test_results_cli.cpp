// Results that can mislead (issue 13): every `sink` and batch result says where the drag
// constant came from, gives a settlement interval when C has a standard error, notes the
// paper's C used far from its scale, reports the deepest point and full immersion, claims an
// accuracy bound only where it holds, refuses or warns on unit slips, and keeps batch rows'
// meaning (notes, uplift, site ids, a byte-order mark).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "run_binary.hpp"

using liquefy::test::has;
using liquefy::test::run_liquefy;
using liquefy::test::slurp;
using liquefy::test::TempDir;

namespace {

const std::string lab = "models/lab_experiment.toml";
const std::string footing = "models/footing_on_sand.toml";
const std::string calibration = "fits/paper_dem/drag.toml";

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

}  // namespace

// The drag line and JSON say where C came from: the default (the paper's), the scene's line,
// or the calibration file with its fit status, s.e. and its runs' PGV range; the calibration's
// s.e. gives a settlement interval in the text and the JSON.
TEST(ResultsCli, SinkSaysWhereTheDragConstantCameFrom) {
  // The lab scene without its drag.constant line: the default.
  TempDir d("drag_default");
  std::string scene = slurp(LIQUEFY_SOURCE_DIR "/" + lab);
  scene.erase(scene.find("constant = 0.02"),
              scene.find('\n', scene.find("constant = 0.02")) - scene.find("constant = 0.02"));
  write(d / "s.toml", scene);
  auto r = run_liquefy("sink " + d / "s.toml");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "drag         C = 0.02 m, default (the paper's")) << r.out;
  EXPECT_TRUE(has(run_liquefy("sink " + lab).out, "drag         C = 0.02 m, scene (models/lab_experiment.toml:28:12)"));
  r = run_liquefy("sink " + footing);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "drag         C = 2 m, scene (models/footing_on_sand.toml:41:12)")) << r.out;
  r = run_liquefy("sink " + lab + " --calibration " + calibration);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, " m (1 s.e.) [")) << r.out;
  EXPECT_TRUE(
      has(r.out, "m (95 % over seeds), calibration (fits/paper_dem/drag.toml: fit status converged, s.e. of C "))
      << r.out;
  EXPECT_TRUE(has(r.out, "runs at PGV ")) << r.out;
  EXPECT_TRUE(has(r.out, "interval     settlement ")) << r.out;
  r = run_liquefy("sink " + lab + " --calibration " + calibration + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "\"drag_constant_source\": \"calibration\"")) << r.out;
  EXPECT_FALSE(has(r.out, "\"settlement_low\": null")) << r.out;
  EXPECT_FALSE(has(r.out, "\"drag_constant_se\": null")) << r.out;
}

// drag.constant_se in the scene (or --set) gives the interval; a bad one is refused with its range.
TEST(ResultsCli, AStandardErrorGivesASettlementIntervalAndIsRangeChecked) {
  auto r = run_liquefy("sink " + footing + " --set drag.constant_se=0.5 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "\"drag_constant_se\": 0.5")) << r.out;
  EXPECT_FALSE(has(r.out, "\"settlement_high\": null")) << r.out;
  r = run_liquefy("sink " + lab + " --json");
  EXPECT_TRUE(has(r.out, "\"settlement_low\": null")) << r.out;
  r = run_liquefy("sink " + lab + " --set drag.constant_se=-0.1");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "--set drag.constant_se=-0.1: drag.constant_se = -0.1 violates 0 <= constant_se <= 1e+06"))
      << r.err;
}

// The paper's C on the 20 m footing: a note in the text and the JSON notes.
TEST(ResultsCli, ThePapersConstantOnABuildingIsNoted) {
  const auto r = run_liquefy("sink " + footing + " --set drag.constant=0.02 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "C = 0.02 m is the paper's, calibrated on intruders 24-40 mm across")) << r.out;
  EXPECT_FALSE(has(run_liquefy("sink " + lab).out, "is the paper's, calibrated on intruders"));
}

// At 2 cm amplitude the lab sphere is fully immersed at about 0.11 s and rises back: the text
// says so on its h_max line, the JSON has h_max and t_h_max.
TEST(ResultsCli, TheDeepestPointAndFullImmersionAreReported) {
  auto r = run_liquefy("sink " + lab + " --set shaking.amplitude=0.02");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "h_max        0.09")) << r.out;  // below the surface by more than its height
  EXPECT_TRUE(has(r.out, "fully immersed, h = H = 0.04 m, at t = 0.1")) << r.out;
  r = run_liquefy("sink " + lab + " --json");
  EXPECT_TRUE(has(r.out, "\"h_max\": ")) << r.out;
  EXPECT_TRUE(has(r.out, "\"t_h_max\": ")) << r.out;
  EXPECT_TRUE(has(run_liquefy("sink " + lab).out, "never fully immersed: H = 0.04 m"));
}

// Euler at 0.1 s: no bound is claimed (its measured E is 0.115, the ladder's bound 1.3e-6 is an
// adaptive integrator's) and the step cut to the output interval is reported; JSON too.
TEST(ResultsCli, AFixedStepRunClaimsNoBoundAndReportsItsStep) {
  auto r = run_liquefy("sink " + lab + " --integrator euler --set solver.fixed_step=0.1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(has(r.out, "error bound 1.32e-06")) << r.out;
  EXPECT_TRUE(has(r.out, "accuracy     no error bound: euler at a fixed step of ")) << r.out;
  EXPECT_TRUE(has(r.out, "solver.fixed_step = 0.1 s was cut to the output interval")) << r.out;
  r = run_liquefy("sink " + lab + " --integrator euler --set solver.fixed_step=0.1 --json");
  EXPECT_TRUE(has(r.out, "\"error_bound\": null")) << r.out;
  EXPECT_FALSE(has(r.out, "\"fixed_step\": null")) << r.out;
  EXPECT_TRUE(has(run_liquefy("sink " + lab).out, "accuracy     error bound 1.32e-06 <= tolerance 0.02"));
}

// A density in g/cm^3 (0.3) on the 12 % immersed lab sphere: refused, saying why; values
// plausible only in another unit are warned on stderr and the run goes on.
TEST(ResultsCli, UnitSlipsAreRefusedOrWarned) {
  auto r = run_liquefy("sink " + lab + " --set intruder.density=0.3");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "--set intruder.density=0.3: intruder.density = 0.3 kg/m^3 gives Gamma_GEL_im = ")) << r.err;
  EXPECT_TRUE(has(r.err, "cannot rest at h0")) << r.err;
  r = run_liquefy("thresholds " + lab + " --set shaking.frequency=60 --set shaking.amplitude=1e-5");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.err, "liquefy: warning: --set shaking.frequency=60: shaking.frequency = 60 Hz is above 50 Hz"))
      << r.err;
  r = run_liquefy("thresholds " + lab + " --set shaking.amplitude=1.5 --set shaking.frequency=0.2");
  EXPECT_TRUE(has(r.err, "shaking.amplitude = 1.5 m is above 1 m")) << r.err;
  EXPECT_TRUE(run_liquefy("sink " + lab).err.empty());
}

// medium.friction_angle_deg = 25.6 gives mu = tan(25.6 deg) = 0.479: the thresholds match mu = 0.48.
TEST(ResultsCli, FrictionCanBeGivenAsAnAngle) {
  TempDir d("friction_angle");
  std::string scene = slurp(LIQUEFY_SOURCE_DIR "/" + lab);
  scene.replace(scene.find("friction = 0.48"), 15, "friction_angle_deg = 25.64");
  write(d / "s.toml", scene);
  const auto r = run_liquefy("thresholds " + d / "s.toml" + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto at = r.out.find("\"gamma_gel\": ");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_NEAR(std::stod(r.out.substr(at + 13)), std::tan(25.64 * 3.14159265358979 / 180.0), 1e-9);
  const auto both = run_liquefy("thresholds " + lab + " --set medium.friction_angle_deg=30");
  EXPECT_EQ(both.code, 2);
  EXPECT_TRUE(has(both.err, "medium.friction_angle_deg and medium.friction both given: give one")) << both.err;
}

// The batch end to end: a BOM-prefixed sites file with a site id column; the results carry the
// id, the G.E.L. note, the uplift label, h_max and the drag's provenance; --id-column must exist.
TEST(ResultsCli, BatchRowsKeepIdsNotesAndProvenance) {
  TempDir d("batch_trust");
  write(d / "sites.csv",
        "\xEF\xBB\xBFsite,intruder.density_kg_m3,intruder.initial_depth_m,shaking.amplitude_m\n"
        "north-1,300,4,0.1\nsouth-2,400,1.5,0.0442\n");
  auto r =
      run_liquefy("sink " + footing + " --batch " + d / "sites.csv" + " --out " + d / "out.csv" + " --id-column site");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = slurp(d / "out.csv");
  EXPECT_TRUE(has(text, "settlement_low_m,settlement_high_m,notes,site\n")) << text;
  EXPECT_TRUE(has(text, ",G.E.L.: outside the calibrated range; uplift: settlement < 0 (the intruder rose),north-1\n"))
      << text;
  EXPECT_TRUE(has(text, ",2,scene,,,,south-2\n")) << text;
  EXPECT_TRUE(has(text, "# drag: C from scene (models/footing_on_sand.toml:41:12)")) << text;
  r = run_liquefy("sink " + footing + " --batch " + d / "sites.csv" + " --out " + d / "out2.csv" + " --id-column id");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "--id-column = 'id' is not a column of the header")) << r.err;
  r = run_liquefy("sink " + lab + " --id-column site");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "--id-column applies to --batch only")) << r.err;
}
