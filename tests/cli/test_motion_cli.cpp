// `liquefy motion`: the bundled synthetic record, the README's commands, --scene, --out read
// back, --plot, and every bad-input class of the record readers with exit 2 and file:line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "json.hpp"
#include "run_binary.hpp"

namespace {

using liquefy::test::json_number;

namespace fs = std::filesystem;
using liquefy::test::has;
using liquefy::test::run_liquefy;
using liquefy::test::slurp;

const std::string pulse = "models/motions/decaying_pulse.AT2";

struct Dir : liquefy::test::TempDir {
  explicit Dir(const std::string& name) : TempDir("motion_cli_" + name) {}
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(*this / name, std::ios::binary) << text;
    return *this / name;
  }
};

std::string json_string(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\": \"");
  if (at == std::string::npos) return "(absent)";
  const auto start = at + key.size() + 5;
  return json.substr(start, json.find('"', start) - start);
}

const std::string at2_head = "TITLE\nSTATION\nACCELERATION TIME SERIES IN UNITS OF G\n";

}  // namespace

TEST(MotionCli, TheBundledRecordPrintsItsMeasures) {
  const auto r = run_liquefy("motion " + pulse);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* want :
       {"PGA ", "PGV ", "PGD ", "baseline ", "Arias ", "D5-95 ", "CAV ", "T_m ", "f_p ", "(at2, in g; 1201 samples"})
    EXPECT_TRUE(has(r.out, want)) << want << "\n" << r.out;
  const auto j = run_liquefy("motion " + pulse + " --json");
  ASSERT_EQ(j.code, 0) << j.err;
  // The envelope (t/1.5) exp(1 - t/1.5) peaks at 1 at t = 1.5 s; the 2 Hz carrier's nearest
  // crest (t = 1.625 s) gives 0.25 x 0.9931 = 0.2483 g.
  EXPECT_NEAR(json_number(j.out, "pga_g"), 0.2483, 0.0005) << j.out;
  EXPECT_NEAR(json_number(j.out, "predominant_frequency"), 2.0, 0.05) << j.out;
  EXPECT_EQ(json_string(j.out, "baseline"), "linear-velocity");
}

TEST(MotionCli, WithASceneItReportsTheThresholdsAndTheRegimeOfThePeak) {
  auto r = run_liquefy("motion " + pulse + " --scene models/lab_experiment.toml --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json_string(r.out, "regime"), "hl") << r.out;
  EXPECT_GT(json_number(r.out, "time_above_hl"), 1.0);
  EXPECT_GT(json_number(r.out, "exceedances_hl"), 4.0);
  EXPECT_EQ(json_number(r.out, "exceedances_gel"), 0.0);
  r = run_liquefy("motion " + pulse + " --scene models/lab_experiment.toml --target-pga 0.5 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json_string(r.out, "regime"), "gel") << r.out;
  EXPECT_NEAR(json_number(r.out, "pga_g"), 0.5, 1e-12);
  EXPECT_GT(json_number(r.out, "exceedances_gel"), 0.0);
  r = run_liquefy("motion " + pulse + " --scene models/lab_experiment.toml");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "Gamma_HL")) << r.out;
  EXPECT_TRUE(has(r.out, "regime        hl at the peak")) << r.out;
}

TEST(MotionCli, WindowAndScaleApplyInThatOrder) {
  const auto r = run_liquefy("motion " + pulse + " --window d5-95 --scale 2 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto whole = run_liquefy("motion " + pulse + " --json");
  EXPECT_NEAR(json_number(r.out, "pga"), 2.0 * json_number(whole.out, "pga"), 1e-9);
  EXPECT_NEAR(json_number(r.out, "t_start"), json_number(whole.out, "t5"), 0.0100001);
  EXPECT_NEAR(json_number(r.out, "t_end"), json_number(whole.out, "t95"), 0.0100001);
  const auto cut = run_liquefy("motion " + pulse + " --start 1 --end 4 --json");
  ASSERT_EQ(cut.code, 0) << cut.err;
  EXPECT_NEAR(json_number(cut.out, "t_start"), 1.0, 1e-9);
  EXPECT_NEAR(json_number(cut.out, "t_end"), 4.0, 1e-9);
}

TEST(MotionCli, OutWritesACsvThatReadsBackAndPlotDrawsIt) {
  Dir d("out");
  const auto r = run_liquefy("motion " + pulse + " --scene models/lab_experiment.toml --out '" + d / "m.csv" +
                             "' --plot '" + d / "m.png" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = slurp(d / "m.csv");
  EXPECT_TRUE(has(csv, "t_s,a_m_s2,v_m_s,d_m\n")) << csv.substr(0, 400);
  EXPECT_TRUE(fs::file_size(d / "m.png") > 1000);
  const auto back = run_liquefy("motion '" + d / "m.csv" + "' --json");
  ASSERT_EQ(back.code, 0) << back.err;
  const auto orig = run_liquefy("motion " + pulse + " --json");
  EXPECT_EQ(json_string(back.out, "format"), "csv");
  // The CSV holds the corrected acceleration: its offset is the original's, removed.
  EXPECT_NEAR(json_number(back.out, "pgv"), json_number(orig.out, "pgv"), 1e-9 * json_number(orig.out, "pgv"));
  EXPECT_NEAR(json_number(back.out, "arias"), json_number(orig.out, "arias"), 1e-6 * json_number(orig.out, "arias"));
}

TEST(MotionCli, ABomAndCrlfAreAccepted) {
  Dir d("bom");
  const auto p =
      d.write("rec.at2", "\xEF\xBB\xBFTITLE\r\nSTATION\r\nUNITS OF G\r\nNPTS=  3, DT= 0.01 SEC\r\n 0.1 -0.2 0.1\r\n");
  const auto r = run_liquefy("motion '" + p + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(json_number(r.out, "pga_g"), 0.2, 1e-12);
}

TEST(MotionCli, BadRecordsExitTwoNamingTheFileLineAndWhatWasExpected) {
  Dir d("bad");
  struct Case {
    std::string name, text, flags, want;
  };
  for (const auto& c : std::vector<Case>{
           {"empty.at2", "", "", ": is empty: expected a ground motion"},
           {"short.at2", at2_head + "NPTS= 5, DT= 0.01 SEC\n0.1 0.2 0.3\n0.4\n", "",
            ":6: NPTS the header (line 4) says NPTS = 5, but the file ends after 4 values"},
           {"long.at2", at2_head + "NPTS= 2, DT= 0.01 SEC\n0.1 0.2 0.3\n", "",
            ":5: NPTS the header (line 4) says NPTS = 2, but value 3 is here"},
           {"word.at2", at2_head + "NPTS= 3, DT= 0.01 SEC\n0.1 abc 0.3\n", "", ":5: value 2 = 'abc' is not a number"},
           {"nan.at2", at2_head + "NPTS= 3, DT= 0.01 SEC\n0.1 NaN 0.3\n", "", ":5: value 2 = NaN is not finite"},
           {"nan.csv", "t_s,a_m_s2\n0,1\n0.1,nan\n", "", ":3: a_m_s2 = nan is not finite"},
           {"uneven.csv", "t_s,a_m_s2\n0,1\n0.1,2\n0.3,1\n0.4,0\n", "--no-resample", "an even time column is required"},
           {"uneven.txt", "# dt = 0.1\n0 1\n0.1 2\n0.3 1\n", "", ":4: t = 0.3 is not t0 + 2 dt = 0.2"},
           {"nodt.txt", "0 1\n0.1 2\n", "", "dt is not stated"},
           {"units.csv", "t_s,a_g\n0,1\n0.1,2\n", "--units m/s^2", "states its units (g)"},
       }) {
    const auto p = d.write(c.name, c.text);
    const auto r = run_liquefy("motion '" + p + "' " + c.flags);
    EXPECT_EQ(r.code, 2) << c.name << "\n" << r.err;
    EXPECT_TRUE(has(r.err, p)) << c.name << "\n" << r.err;
    EXPECT_TRUE(has(r.err, c.want)) << c.name << "\n" << r.err;
  }
  auto r = run_liquefy("motion nosuch.at2");
  EXPECT_EQ(r.code, 4) << r.err;  // a file that cannot be opened: I/O, as for a scene
  EXPECT_TRUE(has(r.err, "nosuch.at2: cannot be read")) << r.err;
  r = run_liquefy("motion " + pulse + " --scale 2 --target-pga 0.3 --format txt");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "--scale and --target-pga")) << r.err;
  EXPECT_TRUE(has(r.err, "--format = 'txt' is not one of at2 | csv | two-column")) << r.err;
  r = run_liquefy("motion " + pulse + " --out " + pulse);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(has(r.err, "is the record")) << r.err;
}
