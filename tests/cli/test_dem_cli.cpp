// `liquefy dem` through the real binary, on a small bed of the paper scene (shrunk with
// --set so each run takes seconds): outputs, bad input, and resuming a killed run.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "chart_check.hpp"
#include "json.hpp"
#include "run_binary.hpp"

namespace {

namespace fs = std::filesystem;
using liquefy::test::run_liquefy;
using liquefy::test::slurp;

// 120 grains in a 5 cm box: packs in about a second; the 12 mm intruder still fits.
const std::string small = "models/paper_dem.toml --set dem.count=120 --set dem.box_width=0.05 --no-progress";

struct Dir : liquefy::test::TempDir {
  explicit Dir(const std::string& name) : TempDir("dem_cli_" + name) {}
};

using liquefy::test::has;
using liquefy::test::json_number;

}  // namespace

TEST(DemCli, SmallRunWritesTheTrajectoryAndReportsTheKeys) {
  Dir d("run");
  const std::string args = "dem " + small + " --duration 0.05 --bed-cache '" + d / "cache" + "' --out '" + d / "t.csv" +
                           "' --plot '" + d / "t.png" + "' --json";
  const auto r = liquefy::test::run_prefixed("LIQUEFY_PLOT_SCRIPT=1", args);
  ASSERT_EQ(r.code, 0) << r.err;
  {
    // The box panel says what moves: with dem.floor_moves (the default) the floor too.
    const std::string script = slurp(d / "t.png" + ".gp");
    EXPECT_TRUE(has(script, "set ylabel \"box x (m): lateral walls and floor\"")) << script.substr(0, 2000);
    EXPECT_TRUE(has(script, "unset key")) << "one curve per panel: no key over it";
    EXPECT_GT(liquefy::test::png_stats(d / "t.png").ink, 0.01);
  }
  for (const char* key : {"regime", "chi_final", "h_final_over_iso", "accel_sd", "porosity", "water_level", "h0", "dt",
                          "particle_steps", "wall_s"})
    EXPECT_TRUE(has(r.out, std::string("\"") + key + "\":")) << key << " in " << r.out;
  EXPECT_FALSE(has(r.out, "nan"));
  const std::string csv = slurp(d / "t.csv");
  EXPECT_TRUE(has(csv, "\nt_s,x_m,y_m,h_m,chi,vx_m_s,vy_m_s,ax_m_s2,ay_m_s2,box_x_m,h_level_m\n"));
  for (const char* h : {"# scene: models/paper_dem.toml", "# seed: 1", "porosity = ", "water_level_m = ", "# units: "})
    EXPECT_TRUE(has(csv, h)) << h;
  // 0.05 s at one row per ms: 51 rows after the header.
  std::istringstream in(csv);
  int rows = 0;
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#' && line[0] != 't') ++rows;
  EXPECT_EQ(rows, 51);
  EXPECT_TRUE(fs::exists(d / "t.png"));
  // The packed bed is cached for the next run of the same scene and seed.
  EXPECT_EQ(std::distance(fs::directory_iterator(d / "cache"), fs::directory_iterator{}), 1);
}

TEST(DemCli, TimeStepAboveTheStabilityLimitIsRefusedWithTheLimit) {
  const auto r = run_liquefy("dem " + small + " --set dem.time_step=5e-6 --duration 0.01");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "dem.time_step")) << r.err;
  EXPECT_TRUE(has(r.err, "stability limit 1.54e-06 s")) << r.err;
}

TEST(DemCli, SceneWithoutDemTableOrWithASphereIsRefused) {
  auto r = run_liquefy("dem models/lab_experiment.toml --duration 0.01");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "dem table is missing")) << r.err;
  r = run_liquefy("dem " + small + " --set intruder.shape=sphere --duration 0.01");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "intruder.shape")) << r.err;
  r = run_liquefy("dem " + small + " --set dem.cuont=3 --duration 0.01");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "dem.cuont")) << r.err;
  r = run_liquefy("dem " + small + " --gamma 0.1 --amplitude 0.001 --duration 0.01");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "--gamma")) << r.err;
}

TEST(DemCli, AKilledRunResumedFromItsCheckpointGivesTheSameTrajectory) {
  Dir d("resume");
  const std::string common = "dem " + small + " --duration 0.6 --threads 1 --bed-cache '" + d / "cache" + "'";
  // Pack the bed into the cache first, so the reference's timing places the kill.
  auto r = run_liquefy("dem " + small + " --duration 0.001 --bed-cache '" + d / "cache" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_liquefy(common + " --out '" + d / "ref.csv" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  // Killed with SIGKILL shortly after shaking began (the first checkpoint is written then;
  // 0.6 s of shaking takes seconds of wall time), checkpointing after every chunk; then the
  // same command again.
  const std::string resumable =
      common + " --checkpoint '" + d / "x.ckpt" + "' --checkpoint-every 0 --out '" + d / "run.csv" + "'";
  r = liquefy::test::run_killed_when(resumable, "[ -e \"" + d / "x.ckpt" + "\" ]", 0.3);
  const bool resumable_state = r.code != 0 && fs::exists(d / "x.ckpt");
  r = run_liquefy(resumable + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(resumable_state) << "the kill missed the shaking stage";
  EXPECT_EQ(has(r.out, "\"resumed\": true"), resumable_state) << r.out;
  EXPECT_EQ(slurp(d / "run.csv"), slurp(d / "ref.csv"));
  EXPECT_FALSE(fs::exists(d / "x.ckpt"));  // removed once the run is complete
}

TEST(DemCli, TheAccelSdDoesNotDependOnTheOutputInterval) {
  // The acceleration s.d. (the G.E.L. criterion) is computed inside the run from the
  // intruder's velocity sampled every 1e-4 s and differenced over dem.accel_window, so it is
  // the same, bit for bit, whether the trajectory is written every 1 ms or every 5 ms, and so
  // is the regime (DESIGN.md, trap 1). The four sensitivity windows come with it, in the JSON,
  // the text report and the CSV's '# accel:' header line, which analyze then uses.
  Dir d("interval");
  std::vector<std::string> sds, by_window, accel_lines, regimes;
  const auto json_value = [](const std::string& json, const std::string& key) {
    const auto at = json.find("\"" + key + "\": ");
    if (at == std::string::npos) return std::string();
    const auto from = at + key.size() + 4;
    return json.substr(from, json.find_first_of(",}", json[from] == '[' ? json.find(']', from) : from) - from);
  };
  for (const char* interval : {"0.001", "0.005"}) {
    const auto csv = d / (std::string("t") + interval + ".csv");
    const auto r = run_liquefy("dem " + small + " --duration 0.1 --gamma 0.5 --bed-cache '" + d / "cache" +
                               "' --set dem.output_interval=" + interval + " --out '" + csv + "' --json");
    ASSERT_EQ(r.code, 0) << r.err;
    sds.push_back(json_value(r.out, "accel_sd"));
    by_window.push_back(json_value(r.out, "accel_sd_by_window"));
    regimes.push_back(json_value(r.out, "regime"));
    EXPECT_NEAR(json_number(r.out, "accel_sample_s"), 1e-4, 1e-12) << r.out;
    std::istringstream windows(json_value(r.out, "accel_windows_s").substr(1));
    for (double expected : {0.005, 0.010, 0.015, 0.020}) {
      double w = 0;
      char sep = 0;
      windows >> w >> sep;
      EXPECT_NEAR(w, expected, 1e-12) << r.out;
    }
    std::istringstream in(slurp(csv));
    std::string line, accel;
    while (std::getline(in, line))
      if (line.rfind("# accel: ", 0) == 0) accel = line;
    EXPECT_NE(accel.find("sample_s = 0.0001, window_s = 0.01"), std::string::npos) << accel;
    for (const char* key : {"sd_5ms_m_s2 = ", "sd_10ms_m_s2 = ", "sd_15ms_m_s2 = ", "sd_20ms_m_s2 = "})
      EXPECT_NE(accel.find(key), std::string::npos) << accel;
    accel_lines.push_back(accel);
    // analyze classifies by the header's value, and says so.
    const auto a = run_liquefy("analyze '" + csv + "' --json");
    ASSERT_EQ(a.code, 0) << a.err;
    EXPECT_TRUE(has(a.out, "\"accel_sd_from\": \"run\"")) << a.out;
    EXPECT_EQ(json_number(a.out, "accel_sd_m_s2"), std::stod(sds.back()));  // the header keeps 17 digits
  }
  EXPECT_GT(std::stod(sds[0]), 0.1);  // the shaking really moves the intruder
  EXPECT_EQ(sds[1], sds[0]);          // 17 significant digits: bitwise
  EXPECT_EQ(by_window[1], by_window[0]);
  EXPECT_EQ(accel_lines[1], accel_lines[0]);
  EXPECT_EQ(regimes[1], regimes[0]);
  // Four values, in an array.
  EXPECT_EQ(std::count(by_window[0].begin(), by_window[0].end(), ','), 3) << by_window[0];
}

TEST(DemCli, ADryRunsTextReportSaysNoneNotNan) {
  // A dry bed has no isostatic depth: the ratio to it is "none", never a NaN in the text.
  Dir d("dry");
  const auto r =
      run_liquefy("dem " + small + " --set medium.saturated=false --duration 0.02 --bed-cache '" + d / "cache" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "h(inf)/h_iso = none")) << r.out;
  std::string lower = r.out;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  EXPECT_FALSE(has(lower, "nan")) << r.out;
}

namespace {
// The column `name` of a CSV with '#' comment lines and one header row, by row.
std::vector<double> csv_column(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  std::vector<double> out;
  int at = -1;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string c; std::getline(row, c, ',');) cells.push_back(c);
    if (at < 0) {
      at = static_cast<int>(std::find(cells.begin(), cells.end(), name) - cells.begin());
      if (at >= static_cast<int>(cells.size())) return {};
      continue;
    }
    out.push_back(std::stod(cells.at(static_cast<std::size_t>(at))));
  }
  return out;
}
}  // namespace

// issue 12: `dem --motion` drives the walls with the record as the scene prepares it (cut to
// 0.2 s, scaled to 0.1 g), baseline-corrected: the box's displacement at the record's samples
// is the corrected displacement `liquefy motion --out` writes for the same cut and scale (the
// engine evaluates the record's exact double integral at every step, so they agree to
// rounding). The header says which record, with its hash, scale and intensity measures;
// analyze reads the run; fit rebuilds its record.
TEST(DemCli, AMotionDrivesTheWallsAndTheHeaderSaysWhichRecord) {
  Dir d("motion");
  const std::string rec = "models/motions/kt_f6_8s.AT2";
  auto r = run_liquefy("motion " + rec + " --target-pga 0.1 --end 0.2 --out '" + d / "m.csv" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_liquefy("dem " + small + " --motion " + rec +
                  " --set shaking.target_pga=0.1 --set shaking.end=0.2 --bed-cache '" + d / "cache" + "' --out '" +
                  d / "t.csv" + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "\"motion_file\": \"" + rec + "\"")) << r.out;
  EXPECT_NEAR(json_number(r.out, "duration"), 0.2, 1e-12) << "the record's length is the default duration";
  // Gamma from the corrected acceleration the walls follow: the record's 0.1 g less its
  // baseline offset (0.065 m/s^2 here, 7 % of the peak).
  EXPECT_NEAR(json_number(r.out, "gamma"), 0.1, 0.01) << r.out;
  const std::string csv = slurp(d / "t.csv"), motion = slurp(d / "m.csv");
  for (const char* line :
       {"# motion_file: models/motions/kt_f6_8s.AT2\n", "# motion: fnv1a64 = 0x", "window = start-end",
        "samples = 41, dt_s = 0.005, pga_m_s2 = 0.981,", "baseline = linear-in-velocity",
        "# | # shaking: the record of the '# motion:' header lines drove the walls"})
    EXPECT_TRUE(has(csv, line)) << line << " in\n" << csv.substr(0, 3000);
  const auto t = csv_column(csv, "t_s"), box = csv_column(csv, "box_x_m");
  const auto tm = csv_column(motion, "t_s"), dm = csv_column(motion, "d_m");
  ASSERT_EQ(t.size(), 201u);
  ASSERT_EQ(tm.size(), 41u);
  double worst = 0.0, peak = 0.0;
  for (std::size_t k = 0; k < tm.size(); ++k) {
    const std::size_t row = 5 * k;  // rows every 1 ms, samples every 5 ms
    ASSERT_NEAR(t[row], tm[k], 1e-12);
    worst = std::max(worst, std::abs(box[row] - dm[k]));
    peak = std::max(peak, std::abs(dm[k]));
  }
  EXPECT_GT(peak, 1e-4) << "the record moves the box";
  EXPECT_LT(worst, 1e-9 * peak) << "the box's displacement is the record's";
  // analyze reads the run; fit says why it does not take it.
  r = run_liquefy("analyze '" + d / "t.csv" + "' --json");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "\"motion_file\": \"" + rec + "\"")) << r.out;
  r = run_liquefy("analyze '" + d / "t.csv" + "'");
  EXPECT_TRUE(has(r.out, "record       " + d / "t.csv" + ": the walls followed " + rec + " (x ")) << r.out;
  // fit rebuilds the record from the header and reads the run: 0.2 s at 0.1 g leaves this
  // small bed rigid, so it is skipped as not H.L. (the record-driven fit itself:
  // tests/unit/fit/test_record_fit.cpp).
  r = run_liquefy("fit '" + d / "t.csv" + "' --model overdamped");
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_TRUE(has(r.err, "t.csv: rigid")) << r.err;
}

// fit rebuilds a record-driven run's record from the file its header names: a file that
// changed since the run, or is gone, is refused with the header line and what differs.
TEST(DemCli, FitRefusesARunWhoseRecordChangedOrIsGone) {
  Dir d("motion_changed");
  const std::string rec = d / "rec.AT2";
  fs::copy_file(std::string(LIQUEFY_SOURCE_DIR) + "/models/motions/kt_f6_8s.AT2", rec);
  auto r = run_liquefy("dem " + small + " --motion '" + rec +
                       "' --set shaking.target_pga=0.1 --set shaking.end=0.1 --bed-cache '" + d / "cache" +
                       "' --out '" + d / "t.csv" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_liquefy("fit '" + d / "t.csv" + "' --model overdamped");
  EXPECT_TRUE(has(r.err, "not H.L.")) << "the record rebuilds: " << r.err;
  {
    // The first value of line 6 (samples 5-9, inside the 0.1 s window) changed: as many
    // samples, another record.
    std::string text = slurp(rec);
    const auto line6 = [&] {
      std::size_t at = 0;
      for (int i = 0; i < 5; ++i) at = text.find('\n', at) + 1;
      return at;
    }();
    const auto first = text.find_first_not_of(' ', line6);
    text.replace(first, text.find(' ', first) - first, "0.0123");
    std::ofstream(rec, std::ios::trunc) << text;
  }
  r = run_liquefy("fit '" + d / "t.csv" + "' --model overdamped");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "t.csv:13: motion.fnv1a64 = 0x")) << r.err;
  EXPECT_TRUE(has(r.err, "is not the record that drove the run: PGA")) << r.err;
  fs::remove(rec);
  r = run_liquefy("fit '" + d / "t.csv" + "' --model overdamped");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "t.csv:12: motion_file = " + rec + ": the record that drove the run cannot be read again"))
      << r.err;
  EXPECT_TRUE(has(r.err, "run from where the run was made")) << r.err;
}

TEST(DemCli, AMotionRefusesTheSinesFlags) {
  for (const char* flag : {"--gamma 0.1", "--amplitude 0.001", "--frequency 12"}) {
    const auto r = run_liquefy("dem " + small + " --motion models/motions/kt_f6_8s.AT2 " + flag);
    EXPECT_EQ(r.code, 2) << flag;
    EXPECT_TRUE(has(r.err, std::string(flag).substr(0, std::string(flag).find(' ')) + " does not apply to a record"))
        << r.err;
  }
}
