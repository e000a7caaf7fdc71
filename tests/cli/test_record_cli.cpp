// Records as shaking (issue 12): [shaking] record = "path" and its keys, --motion FILE on
// thresholds and sink, shaking.pga / shaking.pgv, --record-law; each bad input with its
// file:line, key and allowed range, and exit 2 (4 for a record that cannot be read).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "json.hpp"
#include "run_binary.hpp"

namespace {

using liquefy::test::json_number;

namespace fs = std::filesystem;
using liquefy::test::has;
using liquefy::test::run_liquefy;

const std::string pulse = "models/motions/decaying_pulse.AT2";
const std::string lab = "models/lab_experiment.toml";

struct Dir : liquefy::test::TempDir {
  explicit Dir(const std::string& name) : TempDir("record_cli_" + name) {}
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(*this / name, std::ios::binary) << text;
    return *this / name;
  }
};

const std::string lab_medium_intruder =
    "[medium]\ngrain_density = 1050.0\nporosity = 0.355\nfriction = 0.48\n"
    "[intruder]\nshape = \"sphere\"\nradius = 0.02\ndensity = 1030.0\nimmersed_fraction = 0.12\n";

}  // namespace

TEST(RecordCli, ASceneRecordIsReadRelativeToTheSceneAndDrivesSink) {
  Dir d("relative");
  fs::create_directories(d.path / "scenes" / "motions");
  fs::copy_file(fs::path(LIQUEFY_SOURCE_DIR) / pulse, d.path / "scenes" / "motions" / "p.AT2");
  const auto scene =
      d.write("scenes/s.toml", lab_medium_intruder + "[shaking]\nrecord = \"motions/p.AT2\"\ntarget_pga = 0.1\n");
  // From another working directory: the path is the scene's, not the caller's.
  const auto r = run_liquefy("sink " + scene + " --json", d.path.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(json_number(r.out, "gamma"), 0.1, 1e-9) << "target_pga scales the PGA to 0.1 g";
  EXPECT_TRUE(has(r.out, "\"record_law\": \"pgv-envelope\"")) << r.out;
  EXPECT_NEAR(json_number(r.out, "record_duration"), 12.0, 1e-9);
  EXPECT_NEAR(json_number(r.out, "t_end"), 12.0, 1e-9) << "the run lasts the record";
  const auto g = run_liquefy("sink " + scene + " --record-law threshold-gated --json", d.path.string());
  ASSERT_EQ(g.code, 0) << g.err;
  EXPECT_TRUE(has(g.out, "\"record_law\": \"threshold-gated\""));
  EXPECT_LT(json_number(g.out, "fluid_time"), 12.0) << "gated: rigid where the envelope is below Gamma_HL";
  EXPECT_NE(json_number(g.out, "h_final"), json_number(r.out, "h_final")) << "two laws, two answers";
}

TEST(RecordCli, MotionFlagOnThresholdsReportsThePeakRegimeAndTheTimeAboveAsMotionDoes) {
  const auto t = run_liquefy("thresholds " + lab + " --motion " + pulse + " --json");
  ASSERT_EQ(t.code, 0) << t.err;
  const auto m = run_liquefy("motion " + pulse + " --scene " + lab + " --json");
  ASSERT_EQ(m.code, 0) << m.err;
  for (const char* k : {"time_above_hl", "exceedances_hl", "time_above_gel", "gamma"})
    EXPECT_EQ(json_number(t.out, k), json_number(m.out, k)) << k;
  EXPECT_TRUE(has(t.out, "\"regime\": \"hl\""));
  const auto text = run_liquefy("thresholds " + lab + " --motion " + pulse + " --set shaking.target_pga=0.5");
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_TRUE(has(text.out, "regime        gel")) << text.out;
  EXPECT_TRUE(has(text.out, "Gamma_HL      0.02286 g: |a| above it for")) << text.out;
}

TEST(RecordCli, PgaAndPgvImplyASineThatIsReported) {
  Dir d("pgapgv");
  const auto scene = d.write("s.toml", lab_medium_intruder + "[shaking]\npga = 0.2\npgv = 0.1\nduration = 5\n");
  const auto r = run_liquefy("thresholds " + scene + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const double pga = 0.2 * 9.81, pgv = 0.1;
  EXPECT_NEAR(json_number(r.out, "implied_amplitude"), pgv * pgv / pga, 1e-12);
  EXPECT_NEAR(json_number(r.out, "implied_frequency"), pga / pgv / (2 * M_PI), 1e-9);
  const auto s = run_liquefy("sink " + scene);
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_TRUE(has(s.out, "imply the sine A = PGV^2 / PGA = 0.005097 m")) << s.out;
  EXPECT_TRUE(has(s.out, "PGV = 0.1 m/s")) << s.out;
}

TEST(RecordCli, BadRecordKeysNameTheFileLineKeyAndRange) {
  Dir d("bad");
  fs::copy_file(fs::path(LIQUEFY_SOURCE_DIR) / pulse, d.path / "p.AT2");
  struct Bad {
    std::string shaking, want;
  };
  const Bad bad[] = {
      {"record = \"p.AT2\"\namplitude = 0.01\n", ":12:13: shaking.amplitude and shaking.record both given"},
      {"record = \"p.AT2\"\nscale = 2\ntarget_pga = 0.3\n",
       ":13:14: shaking.target_pga and shaking.scale both scale the record"},
      {"record = \"p.AT2\"\nwindow = \"d5-94\"\n", ":12:10: shaking.window = 'd5-94' is not one of d5-95"},
      {"record = \"p.AT2\"\nrecord_units = \"furlong\"\n",
       "shaking.record_units = 'furlong' is not one of g | m/s^2 | cm/s^2 | gal"},
      {"record = \"p.AT2\"\nrecord_format = \"sac\"\n",
       "shaking.record_format = 'sac' is not one of at2 | csv | two-column"},
      {"record = \"p.AT2\"\nscale = -1\n", ":12:9: shaking.scale = -1 violates 0 < scale <= 1e+06"},
      {"record = \"p.AT2\"\ntarget_pga = 0\n", "shaking.target_pga = 0 violates 0 < target_pga <= 1000"},
      {"record = \"p.AT2\"\nstart = 5\nend = 2\n", "shaking.end = 2 violates end > start = 5 (s)"},
      {"record = \"p.AT2\"\nstart = 20\n",
       ":12:9: shaking.start cuts the record to nothing: start = 20 s, end = 12 s violates start < end"},
      {"record = 3\n", "shaking.record must be a string"},
      {"scale = 2\namplitude = 0.01\nfrequency = 2\n", ":11:9: shaking.scale applies to a record only"},
      {"pga = 0.2\n", "shaking.pgv is missing (m/s, 1e-09 <= pgv <= 1000)"},
      {"pga = 0.2\npgv = 0.1\nfrequency = 2\n", "shaking.frequency and shaking.pga/pgv both given"},
      {"pga = 0\npgv = 0.1\n", "shaking.pga = 0 violates 0 < pga <= 1000"},
  };
  for (const auto& b : bad) {
    const auto scene = d.write("s.toml", lab_medium_intruder + "[shaking]\n" + b.shaking);
    const auto r = run_liquefy("sink " + scene);
    EXPECT_EQ(r.code, 2) << b.shaking << r.err;
    EXPECT_TRUE(has(r.err, b.want)) << "want '" << b.want << "' for\n" << b.shaking << "got\n" << r.err;
  }
  // A record that is not there: an I/O error (exit 4) naming the resolved path and the key.
  const auto scene = d.write("s.toml", lab_medium_intruder + "[shaking]\nrecord = \"nosuch.AT2\"\n");
  const auto r = run_liquefy("sink " + scene);
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_TRUE(has(r.err, "nosuch.AT2: cannot be read")) << r.err;
  EXPECT_TRUE(has(r.err, "shaking.record at " + scene + ":11:10, relative to the scene's directory")) << r.err;
  // A record's own defect: the record's file and line.
  d.write("short.AT2", "T\nS\nU\nNPTS=  5, DT= 0.01 SEC\n0.1 0.2 0.3 0.4\n");
  const auto s2 = d.write("s2.toml", lab_medium_intruder + "[shaking]\nrecord = \"short.AT2\"\n");
  const auto r2 = run_liquefy("thresholds " + s2);
  EXPECT_EQ(r2.code, 2) << r2.err;
  EXPECT_TRUE(has(r2.err, "short.AT2:")) << r2.err;
  EXPECT_TRUE(has(r2.err, "NPTS")) << r2.err;
}

TEST(RecordCli, BadFlagsAreRefusedWithTheFlagAndTheChoices) {
  auto r = run_liquefy("sink " + lab + " --motion " + pulse + " --record-law pgv-envelop");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "--record-law = 'pgv-envelop' is not a record law: one of pgv-envelope | threshold-gated"))
      << r.err;
  r = run_liquefy("sink " + lab + " --record-law threshold-gated");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "--record-law applies to a run under a record only")) << r.err;
  r = run_liquefy("sink " + lab + " --motion nosuch.AT2");
  EXPECT_EQ(r.code, 4);
  EXPECT_TRUE(has(r.err, "nosuch.AT2: cannot be read")) << r.err;
  EXPECT_TRUE(has(r.err, "shaking.record at --motion nosuch.AT2")) << r.err;
  // A device is not a record (it could be read forever).
  r = run_liquefy("thresholds " + lab + " --motion /dev/zero");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "/dev/zero: shaking.record is not a regular file")) << r.err;
  // The footing's inertial closed form starts from rest: it cannot take a record.
  r = run_liquefy("sink models/footing_on_sand.toml --motion " + pulse +
                  " --set shaking.target_pga=0.4 --model inertial --integrator closed-form");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(has(r.err, "cannot take a record with the inertial model")) << r.err;
}

TEST(RecordCli, ModelAutoAndTheStiffChoiceKeepWorkingUnderARecord) {
  // The footing: auto takes the overdamped closed form per stretch; the lab sphere the inertial
  // ODE; --model inertial on the footing runs cvode-bdf (the closed form refused under auto).
  // At 0.4 g the footing is H.L. by the peak (Gamma_HL = 0.374, Gamma_GEL_im = 0.44).
  const std::string footing = "sink models/footing_on_sand.toml --motion " + pulse + " --set shaking.target_pga=0.4";
  auto r = run_liquefy(footing + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "\"model\": \"overdamped\"")) << r.out;
  EXPECT_TRUE(has(r.out, "\"integrator\": \"closed-form\"")) << r.out;
  r = run_liquefy(footing + " --model inertial --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "\"integrator\": \"cvode-bdf\"")) << r.out;
  r = run_liquefy("sink " + lab + " --motion " + pulse + " --explain");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "ladder ")) << r.out;
  EXPECT_TRUE(has(r.out, "record       " + pulse + ": law pgv-envelope")) << r.out;
}

TEST(RecordCli, MotionSynthWritesAnAt2ThatReadsBackWithItsPgaAndIsTheSameForASeed) {
  Dir d("synth");
  const std::string args = "motion synth --pga 0.25 --duration 6 --seed 7 --f0 4 --zeta 0.35 --out ";
  auto r = run_liquefy(args + (d / "a.AT2"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(has(r.out, "Kanai-Tajimi")) << r.out;
  ASSERT_EQ(run_liquefy(args + (d / "b.AT2")).code, 0);
  EXPECT_EQ(liquefy::test::slurp(d / "a.AT2"), liquefy::test::slurp(d / "b.AT2")) << "deterministic for a seed";
  EXPECT_TRUE(has(liquefy::test::slurp(d / "a.AT2"), "seed = 7, f0 = 4 Hz, zeta = 0.35"))
      << "the header says how it was made";
  const auto m = run_liquefy("motion " + (d / "a.AT2") + " --json");
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_NEAR(json_number(m.out, "pga_g"), 0.25, 1e-9);
  EXPECT_NEAR(json_number(m.out, "t_end"), 6.0, 1e-9);
  r = run_liquefy("motion synth --pga 20 --duration 0.5 --seed 1 --out " + (d / "c.AT2"));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "--pga = 20 violates 0 < pga <= 10 (g)")) << r.err;
  EXPECT_TRUE(has(r.err, "--duration = 0.5 violates 1 <= duration <= 600 (s)")) << r.err;
  EXPECT_FALSE(fs::exists(d / "c.AT2"));
}

TEST(RecordCli, BatchTakesARecordColumnAndATargetPgaColumn) {
  Dir d("batch");
  fs::copy_file(fs::path(LIQUEFY_SOURCE_DIR) / "models/motions/kt_f3_15s.AT2", d.path / "kt.AT2");
  // Paths relative to the batch file; one record at three scalings (rigid, H.L., G.E.L. for
  // the footing: Gamma_HL = 0.374, Gamma_GEL_im = 0.44).
  const auto sites =
      d.write("sites.csv", "site,shaking.record,shaking.target_pga_g\na,kt.AT2,0.3\nb,kt.AT2,0.4\nc,kt.AT2,0.5\n");
  auto r =
      run_liquefy("sink models/footing_on_sand.toml --batch " + sites + " --out " + (d / "r.csv") + " --no-progress");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string out = liquefy::test::slurp(d / "r.csv");
  EXPECT_TRUE(has(out, "\n2,rigid,0.3,")) << out;
  EXPECT_TRUE(has(out, "\n3,hl,0.3999")) << out;
  EXPECT_TRUE(has(out, "\n4,gel,0.5")) << out;
  // The H.L. row is what sink gives for the same record at the same scaling.
  const auto one = run_liquefy("sink models/footing_on_sand.toml --motion " + (d / "kt.AT2") +
                               " --set shaking.target_pga=0.4 --json");
  ASSERT_EQ(one.code, 0) << one.err;
  const double h_final = json_number(one.out, "h_final");
  const auto row = out.substr(out.find("\n3,hl,"));
  EXPECT_TRUE(has(row, std::to_string(h_final).substr(0, 6))) << row << " vs " << h_final;
  // Bad rows: each named by file:line and column; no results file.
  const auto bad = d.write("bad.csv", "shaking.record,shaking.target_pga_g\nkt.AT2,-1\nnosuch.AT2,0.3\n");
  r = run_liquefy("sink models/footing_on_sand.toml --batch " + bad + " --out " + (d / "b.csv") + " --no-progress");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_TRUE(has(r.err, "bad.csv:2: shaking.target_pga_g = '-1' violates 0 < target_pga <= 1000 (g)")) << r.err;
  EXPECT_TRUE(has(r.err, "bad.csv:3: shaking.record = 'nosuch.AT2': ")) << r.err;
  EXPECT_FALSE(fs::exists(d / "b.csv"));
  const auto orphan = d.write("orphan.csv", "shaking.target_pga_g\n0.3\n");
  r = run_liquefy("sink models/footing_on_sand.toml --batch " + orphan + " --out " + (d / "o.csv") + " --no-progress");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(has(r.err, "shaking.target_pga_g scales a record")) << r.err;
}
