// The trajectory reader: the header's metadata as the DEM and `sink` write it, and that every
// defect is a ConfigError naming file:line, the column and the rule.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "liquefy/core/error.hpp"
#include "liquefy/io/trajectory_reader.hpp"

using liquefy::ConfigError;
using liquefy::IoError;
using liquefy::io::read_trajectory_csv;

namespace {

namespace fs = std::filesystem;

// A file in the temp directory, removed at the end of the test.
struct TempCsv {
  std::string path;
  TempCsv(const std::string& name, const std::string& text)
      : path((fs::temp_directory_path() / ("liquefy_reader_" + std::to_string(::getpid()) + "_" + name)).string()) {
    std::ofstream(path) << text;
  }
  ~TempCsv() {
    std::error_code ec;
    fs::remove(path, ec);
  }
};

// The header `liquefy dem` writes (src/cli/dem_command.cpp), three rows.
const std::string dem_header =
    "# liquefy 0.1.0 dem trajectory of the intruder\n"
    "# scene: models/paper_dem.toml\n"
    "# seed: 1\n"
    "# shaking: amplitude_m = 0.0005, frequency_Hz = 12, duration_s = 0.05, gamma = 0.289792, pgv_m_s = 0.0376991\n"
    "# bed: count = 120, porosity = 0.2, water_level_m = 0.02, saturated = true\n"
    "# intruder: radius_m = 0.012, density_kg_m3 = 1000, h0_m = 0.012, h_iso_m = none\n"
    "# floor_moves: true\n"
    "# dt_s = 1e-06, output_interval_s = 0.001, accel_window_s = 0.01\n"
    "# units: t_s time since shaking started (s); x_m, y_m intruder centre (m)\n"
    "t_s,x_m,y_m,h_m,chi,vx_m_s,vy_m_s,ax_m_s2,ay_m_s2,box_x_m\n";

std::vector<liquefy::ConfigProblem> problems_of(const std::string& name, const std::string& text) {
  TempCsv f(name, text);
  try {
    read_trajectory_csv(f.path);
  } catch (const ConfigError& e) {
    return e.problems();
  }
  return {};
}

}  // namespace

TEST(TrajectoryReader, ReadsTheDemHeaderIntoSectionKeys) {
  TempCsv f("dem.csv", dem_header + "0,0,0,0.012,1,0,0,0,0.5,0\n0.001,0,0,0.0121,0.99,0,0,0,-0.5,0\n");
  const auto t = read_trajectory_csv(f.path);
  EXPECT_EQ(t.source, f.path);
  EXPECT_EQ(t.meta.at("version"), "0.1.0");
  EXPECT_EQ(t.meta.at("scene"), "models/paper_dem.toml");
  EXPECT_EQ(t.meta.at("seed"), "1");
  EXPECT_EQ(t.meta.at("shaking.pgv_m_s"), "0.0376991");
  EXPECT_EQ(t.meta.at("shaking.frequency_Hz"), "12");
  EXPECT_EQ(t.meta.at("bed.porosity"), "0.2");
  EXPECT_EQ(t.meta.at("bed.saturated"), "true");
  EXPECT_EQ(t.meta.at("intruder.h_iso_m"), "none");
  EXPECT_EQ(t.meta.at("floor_moves"), "true");
  EXPECT_EQ(t.meta.at("accel_window_s"), "0.01");  // a line of pairs without a section
  EXPECT_EQ(t.meta_line.at("shaking.gamma"), 4);
  ASSERT_EQ(t.t.size(), 2u);
  EXPECT_DOUBLE_EQ(t.h[1], 0.0121);
  EXPECT_DOUBLE_EQ(t.chi[1], 0.99);
  ASSERT_EQ(t.ay.size(), 2u);
  EXPECT_DOUBLE_EQ(t.ay[1], -0.5);
}

TEST(TrajectoryReader, ReadsTheSinkCsvWithoutAcceleration) {
  // The header `liquefy sink --out` writes (src/io/output.cpp).
  TempCsv f("sink.csv",
            "# liquefy 0.1.0 sink trajectory\n# scene: models/lab_experiment.toml\n"
            "# regime: hl, model: inertial, integrator: cvode-bdf\n# h0_m: 0.0086, h_eq_m: 0.0389\n"
            "# units: t_s time (s), h_m immersed depth (m, downward), v_m_s dh/dt (m/s), chi (1)\n"
            "t_s,h_m,v_m_s,chi\r\n0,0.0086,0,1\r\n0.5,0.02,0.01,0.6\r\n");
  const auto t = read_trajectory_csv(f.path);
  EXPECT_EQ(t.meta.at("regime"), "hl, model: inertial, integrator: cvode-bdf");
  EXPECT_EQ(t.meta.at("h0_m"), "0.0086, h_eq_m: 0.0389");
  ASSERT_EQ(t.t.size(), 2u);
  EXPECT_DOUBLE_EQ(t.chi[1], 0.6);
  EXPECT_TRUE(t.ay.empty());
}

TEST(TrajectoryReader, MissingColumnNamesFileLineAndColumn) {
  const auto p = problems_of("nochi.csv", "# liquefy 0.1.0 x\nt_s,h_m\n0,1\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].where.find("nochi.csv:2"), std::string::npos) << p[0].str();
  EXPECT_EQ(p[0].key, "chi");
  EXPECT_NE(p[0].message.find("missing"), std::string::npos);
}

TEST(TrajectoryReader, TimeNotStrictlyIncreasingIsNamedWithItsLine) {
  const auto p = problems_of("back.csv", "t_s,h_m,chi\n0,0,1\n0.2,0,1\n0.2,0,1\n0.1,0,1\n");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NE(p[0].where.find("back.csv:4"), std::string::npos) << p[0].str();
  EXPECT_EQ(p[0].key, "t_s");
  EXPECT_NE(p[0].message.find("increase strictly"), std::string::npos);
  EXPECT_NE(p[1].where.find("back.csv:5"), std::string::npos) << p[1].str();
}

TEST(TrajectoryReader, NanInfAndTextAreNamedWithColumn) {
  const auto p = problems_of("nan.csv", "t_s,h_m,chi\n0,nan,1\n1,0,inf\n2,x,1\n");
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NE(p[0].where.find("nan.csv:2"), std::string::npos);
  EXPECT_EQ(p[0].key, "h_m");
  EXPECT_NE(p[0].message.find("not finite"), std::string::npos);
  EXPECT_EQ(p[1].key, "chi");
  EXPECT_NE(p[2].where.find("nan.csv:4"), std::string::npos);
  EXPECT_NE(p[2].message.find("not a number"), std::string::npos);
}

TEST(TrajectoryReader, ShortAndLongRowsAreNamed) {
  const auto p = problems_of("short.csv", "t_s,h_m,chi\n0,0,1\n1,0\n2,0,1,4\n");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NE(p[0].where.find("short.csv:3"), std::string::npos);
  EXPECT_NE(p[0].message.find("2 fields"), std::string::npos) << p[0].str();
  EXPECT_NE(p[1].where.find("short.csv:4"), std::string::npos);
}

TEST(TrajectoryReader, EmptyFileAndNoRowsAreErrors) {
  const auto empty = problems_of("empty.csv", "");
  ASSERT_EQ(empty.size(), 1u);
  EXPECT_NE(empty[0].str().find("empty.csv: is empty"), std::string::npos) << empty[0].str();
  const auto header_only = problems_of("norows.csv", "# liquefy 0.1.0 x\nt_s,h_m,chi\n");
  ASSERT_EQ(header_only.size(), 1u);
  EXPECT_NE(header_only[0].message.find("no data rows"), std::string::npos);
}

TEST(TrajectoryReader, UnreadableFileIsAnIoError) {
  EXPECT_THROW(read_trajectory_csv("/nonexistent/liquefy/run.csv"), IoError);
  EXPECT_THROW(read_trajectory_csv(fs::temp_directory_path().string()), IoError);
}

// A UTF-8 byte-order mark before the first header line (a spreadsheet's "CSV UTF-8") is
// skipped: the file reads as it would without it.
TEST(TrajectoryReader, AByteOrderMarkIsSkipped) {
  TempCsv plain("plain.csv", dem_header + "0,0,0,0.012,1,0,0,0,0,0\n0.001,0,0,0.0121,0.99,0,0,0,0,0\n");
  TempCsv bom("bom.csv", "\xEF\xBB\xBF" + dem_header + "0,0,0,0.012,1,0,0,0,0,0\n0.001,0,0,0.0121,0.99,0,0,0,0,0\n");
  const auto a = read_trajectory_csv(plain.path);
  const auto b = read_trajectory_csv(bom.path);
  EXPECT_EQ(b.meta, a.meta);
  EXPECT_EQ(b.h, a.h);
  // Without a header, the BOM sits before the column line itself.
  TempCsv bare("bare.csv", "\xEF\xBB\xBFt_s,h_m,chi\n0,0.01,1\n0.1,0.011,0.9\n");
  EXPECT_EQ(read_trajectory_csv(bare.path).t.size(), 2u);
}
