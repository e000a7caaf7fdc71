// Calibration files: written and read back unchanged (to the last bit: 17 digits), and every
// defect (unknown key, out-of-range value, bad hash, missing [drag]) is a ConfigError naming
// the file, the line, the key and the allowed range.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "liquefy/core/error.hpp"
#include "liquefy/io/calibration.hpp"

using namespace liquefy;
namespace fs = std::filesystem;

namespace {

io::Calibration sample() {
  io::Calibration c;
  c.drag.constant = 0.0270585123456789;
  c.constant_se = 6.49e-05;
  c.drag.pgv_exponent = 1.29656;
  c.pgv_exponent_se = 0.00615;
  c.drag.pgv_reference = 0.01;
  c.final_depth_factor = 0.9;
  c.model = "inertial";
  c.algorithm = "GN_DIRECT_L + LN_BOBYQA";
  c.status = "converged";
  c.evaluations = 67;
  c.points = 804;
  c.rms_misfit = 0.005003;
  c.aic = -8514.13;
  c.program_version = "0.1.0";
  c.date = "2024-05-01T12:00:00Z";
  c.runs = {{"fits/dem/run \"a\".csv", "0x0123456789abcdef", 0.0054, 0.02, {}, {}},
            {"b.csv", "0xffffffffffffffff", 0.0051, 0.035, {}, {}}};
  return c;
}

std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("liquefy_cal_" + std::to_string(::getpid()) + "_" + name)).string();
}

// The problems of parsing `text`, as one string ("" when it parses).
std::string problems_of(const std::string& text) {
  try {
    io::parse_calibration(text, "cal.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Calibration, RoundTripsEveryField) {
  const std::string path = temp_path("round.toml");
  const auto c = sample();
  io::write_calibration(path, c);
  const auto r = io::read_calibration(path);
  fs::remove(path);
  EXPECT_EQ(r.drag.law, "pgv");
  EXPECT_EQ(r.drag.constant, c.drag.constant);  // exact: written with 17 digits
  EXPECT_EQ(r.constant_se, c.constant_se);
  EXPECT_EQ(r.drag.pgv_exponent, c.drag.pgv_exponent);
  EXPECT_EQ(r.pgv_exponent_se, c.pgv_exponent_se);
  EXPECT_EQ(r.drag.pgv_reference, c.drag.pgv_reference);
  EXPECT_EQ(r.final_depth_factor, c.final_depth_factor);
  EXPECT_FALSE(r.final_depth_factor_se);
  EXPECT_EQ(r.model, c.model);
  EXPECT_EQ(r.algorithm, c.algorithm);
  EXPECT_EQ(r.status, c.status);
  EXPECT_EQ(r.evaluations, c.evaluations);
  EXPECT_EQ(r.points, c.points);
  EXPECT_EQ(r.rms_misfit, c.rms_misfit);
  EXPECT_EQ(r.aic, c.aic);
  EXPECT_EQ(r.program_version, c.program_version);
  EXPECT_EQ(r.date, c.date);
  ASSERT_EQ(r.runs.size(), 2u);
  EXPECT_EQ(r.runs[0].file, c.runs[0].file);  // quotes in a file name survive
  EXPECT_EQ(r.runs[0].fnv1a64, c.runs[0].fnv1a64);
  EXPECT_EQ(r.runs[1].pgv_m_s, c.runs[1].pgv_m_s);
  EXPECT_EQ(r.runs[1].rms_misfit, c.runs[1].rms_misfit);
}

// `fit --bootstrap N --out`: C's interval over seeds and its refits round-trip; without one the
// file has none; one end without the other, or lo > hi, is refused naming the key.
TEST(Calibration, RoundTripsTheIntervalOverSeedsAndRefusesAHalfOne) {
  const std::string path = temp_path("interval.toml");
  auto c = sample();
  c.constant_interval = std::pair{0.0239123456789, 0.0436987654321};
  c.constant_interval_resamples = 40;
  io::write_calibration(path, c);
  const auto r = io::read_calibration(path);
  fs::remove(path);
  EXPECT_EQ(r.constant_interval, c.constant_interval);  // 17 digits
  EXPECT_EQ(r.constant_interval_resamples, 40);
  EXPECT_FALSE(io::parse_calibration("[drag]\nconstant = 0.02\n", "cal.toml").constant_interval);
  EXPECT_NE(problems_of("[drag]\nconstant = 0.02\nconstant_lo = 0.01\n")
                .find("cal.toml:3:15: drag.constant_lo is given without drag.constant_hi"),
            std::string::npos)
      << problems_of("[drag]\nconstant = 0.02\nconstant_lo = 0.01\n");
  EXPECT_NE(problems_of("[drag]\nconstant = 0.02\nconstant_lo = 0.03\nconstant_hi = 0.01\n")
                .find("drag.constant_lo = 0.03 violates constant_lo <= constant_hi = 0.01"),
            std::string::npos);
  EXPECT_NE(problems_of("[drag]\nconstant = 0.02\nconstant_lo = -1\nconstant_hi = 0.01\n")
                .find("violates 1e-09 <= constant_lo"),
            std::string::npos);
  // Applied, it reaches the scene's drag and the provenance.
  io::LoadedScene scene;
  c.source = "drag.toml";
  io::apply_calibration(scene, c);
  EXPECT_EQ(scene.scene.drag.constant_interval, c.constant_interval);
  EXPECT_NE(scene.drag_origin.find("C's 95 % interval over seeds [0.0239123, 0.0436988] m (40 refits)"),
            std::string::npos)
      << scene.drag_origin;
}

// `fit --depth-factor-per-run`: each run's own h_inf / h_iso (and s.e.) round-trip, a run
// without them stays without, and the comment says the drag's factor is their median.
TEST(Calibration, RoundTripsPerRunFactors) {
  const std::string path = temp_path("per_run.toml");
  auto c = sample();
  c.final_depth_factor = 0.7512345678901234;
  c.runs[0].final_depth_factor = 0.7512345678901234;
  c.runs[0].final_depth_factor_se = 0.0031;
  c.runs[1].final_depth_factor = 0.4200000000000001;  // no s.e.: not identifiable
  io::write_calibration(path, c);
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto r = io::read_calibration(path);
  fs::remove(path);
  EXPECT_NE(text.find("the median of the runs' own factors"), std::string::npos) << text;
  EXPECT_EQ(r.final_depth_factor, c.final_depth_factor);
  ASSERT_EQ(r.runs.size(), 2u);
  EXPECT_EQ(r.runs[0].final_depth_factor, c.runs[0].final_depth_factor);
  EXPECT_EQ(r.runs[0].final_depth_factor_se, c.runs[0].final_depth_factor_se);
  EXPECT_EQ(r.runs[1].final_depth_factor, c.runs[1].final_depth_factor);
  EXPECT_FALSE(r.runs[1].final_depth_factor_se);
  // Without per-run factors none are written (the shared-factor file is unchanged).
  const auto plain = sample();
  io::write_calibration(path, plain);
  const auto p = io::read_calibration(path);
  fs::remove(path);
  EXPECT_FALSE(p.runs[0].final_depth_factor);
  const std::string run =
      "[drag]\nconstant = 0.02\n[[runs]]\nfile = \"a.csv\"\nfnv1a64 = \"0x0123456789abcdef\"\npgv_m_s = 0.1\n";
  EXPECT_EQ(problems_of(run + "final_depth_factor = 0.8\nfinal_depth_factor_se = 0.01\n"), "");
  EXPECT_NE(problems_of(run + "final_depth_factor = 12\n")
                .find("runs[0].final_depth_factor = 12 violates 0 < final_depth_factor <= 10"),
            std::string::npos)
      << problems_of(run + "final_depth_factor = 12\n");
  EXPECT_NE(problems_of(run + "final_depth_factor = 0.8\nfinal_depth_factor_se = -1\n")
                .find("runs[0].final_depth_factor_se = -1 violates 0 <= final_depth_factor_se"),
            std::string::npos);
}

TEST(Calibration, AHandMadeCalibrationWithOnlyTheDragRoundTrips) {
  const std::string path = temp_path("bare.toml");
  io::Calibration c;
  c.drag.constant = 0.04;
  io::write_calibration(path, c);
  const auto r = io::read_calibration(path);
  fs::remove(path);
  EXPECT_EQ(r.drag.constant, 0.04);
  EXPECT_TRUE(r.model.empty());
  EXPECT_TRUE(r.runs.empty());
}

TEST(Calibration, HashIsFnv1a64OfTheBytes) {
  const std::string path = temp_path("hash.bin");
  { std::ofstream(path, std::ios::binary) << "a"; }
  // The FNV-1a 64 test vectors: "" -> cbf29ce484222325, "a" -> af63dc4c8601ec8c.
  EXPECT_EQ(io::fnv1a64_file(path), "0xaf63dc4c8601ec8c");
  { std::ofstream(path, std::ios::binary | std::ios::trunc); }
  EXPECT_EQ(io::fnv1a64_file(path), "0xcbf29ce484222325");
  fs::remove(path);
  EXPECT_THROW(io::fnv1a64_file(path), IoError);
}

TEST(Calibration, BadInputNamesFileLineKeyAndRange) {
  EXPECT_EQ(problems_of("[drag]\nconstant = 0.02\n"), "");
  EXPECT_NE(
      problems_of("[drag]\nconstant = -0.02\n").find("cal.toml:2:12: drag.constant = -0.02 violates 1e-09 <= constant"),
      std::string::npos)
      << problems_of("[drag]\nconstant = -0.02\n");
  EXPECT_NE(problems_of("[drag]\nconstant = 0.02\nconstnat = 1\n").find("drag.constnat is not a known key"),
            std::string::npos);
  EXPECT_NE(problems_of("[drag]\nconstant = 0.02\npgv_exponent = 7\n").find("violates 0 < pgv_exponent <= 5"),
            std::string::npos);
  EXPECT_NE(problems_of("[drag]\nconstant = 0.02\nlaw = \"stokes\"\n").find("drag.law = 'stokes' is not a drag law"),
            std::string::npos);
  EXPECT_NE(problems_of("[fit]\nmodel = \"inertial\"\n").find("drag is missing"), std::string::npos);
  EXPECT_NE(problems_of("[drag]\nconstant = 0.02\n[fit]\nmodel = \"fast\"\n").find("fit.model = 'fast' is not one of"),
            std::string::npos);
  EXPECT_NE(problems_of("[drag]\nconstant = 0.02\n[[runs]]\nfile = \"a.csv\"\nfnv1a64 = \"12\"\npgv_m_s = 0.1\n")
                .find("runs[0].fnv1a64 = '12' is not 0x followed by 16 hex digits"),
            std::string::npos);
  EXPECT_NE(problems_of("[drag]\nconstant = 0.02\n[[runs]]\nfile = \"a.csv\"\nfnv1a64 = \"0x0123456789abcdef\"\n")
                .find("runs[0].pgv_m_s is missing"),
            std::string::npos);
  EXPECT_NE(problems_of("[drag]\nconstant = 0.02\n[extra]\n").find("extra is not a known key"), std::string::npos);
  EXPECT_NE(problems_of("[drag\n").find("cal.toml:1:"), std::string::npos);
  // All problems at once.
  try {
    io::parse_calibration("[drag]\nconstant = 0\npgv_reference = -1\n", "cal.toml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.problems().size(), 2u) << e.what();
  }
}

// A calibration applied to a scene: C and its s.e. replace the scene's drag, the provenance
// names the file, the fit's status, the s.e. and the runs' PGV range (and that no grain size
// is recorded), and a PGV outside that range gets an extrapolation note.
TEST(Calibration, AppliedItCarriesItsProvenanceAndPgvRange) {
  auto c = sample();
  c.source = "fits/x/drag.toml";
  io::LoadedScene scene;
  io::apply_calibration(scene, c);
  EXPECT_EQ(scene.scene.drag.constant, c.drag.constant);
  EXPECT_EQ(scene.scene.drag.constant_se, c.constant_se);
  EXPECT_TRUE(scene.drag_from_calibration);
  EXPECT_EQ(
      scene.drag_origin,
      "fits/x/drag.toml: fit status converged, s.e. of C 6.49e-05 m, 2 runs at PGV 0.02 .. 0.035 m/s; no grain size recorded");
  EXPECT_EQ(scene.drag_pgv_min, 0.02);
  EXPECT_EQ(scene.drag_pgv_max, 0.035);
  EXPECT_FALSE(io::calibration_range_note(c, 0.03));
  const auto note = io::calibration_range_note(c, 0.5);
  ASSERT_TRUE(note);
  EXPECT_EQ(*note,
            "PGV = 0.5 m/s is outside the PGV range of fits/x/drag.toml's runs, 0.02 .. 0.035 m/s: C is extrapolated");
}
