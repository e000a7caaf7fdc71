// The ground-motion readers and the AT2 writer: each format read, both AT2 count lines, BOM
// and CRLF accepted, detection, resampling, and every defect a ConfigError naming the line.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/io/motion_reader.hpp"
#include "liquefy/io/motion_writer.hpp"
#include "liquefy/motion/ground_motion.hpp"

namespace {

using namespace liquefy;
using io::MotionFormat;

io::LoadedMotion parse(const std::string& text, const io::MotionReadOptions& o = {}) {
  std::istringstream in(text);
  return io::parse_motion(in, "rec", o);
}

// The text of the first problem of the ConfigError that parsing `text` throws.
std::string error_of(const std::string& text, const io::MotionReadOptions& o = {}) {
  try {
    parse(text, o);
  } catch (const ConfigError& e) {
    return e.problems().front().str();
  }
  return "(no error)";
}

const std::string at2_head =
    "PEER NGA STRONG MOTION DATABASE RECORD\nTEST 1999, STATION, 090\nACCELERATION TIME SERIES IN UNITS OF G\n";

}  // namespace

TEST(MotionReader, ReadsBothAt2CountLinesInG) {
  for (const std::string counts : {"NPTS=      7, DT=   .0050 SEC", "7    0.00500    NPTS, DT"}) {
    const auto r = parse(at2_head + counts + "\n  .1000000E-01 -.2000000E-01  0.3E-01\n 0.0 1e-2\n -1.0E-02 2.5E-02\n");
    EXPECT_EQ(r.format, MotionFormat::at2) << counts;
    EXPECT_EQ(r.units, "g");
    EXPECT_DOUBLE_EQ(r.motion.dt, 0.005);
    ASSERT_EQ(r.motion.size(), 7u);
    EXPECT_DOUBLE_EQ(r.motion.a[1], -0.02 * standard_gravity);
    EXPECT_DOUBLE_EQ(r.motion.a[6], 0.025 * standard_gravity);
    EXPECT_EQ(r.header.at(1), "TEST 1999, STATION, 090");
  }
}

TEST(MotionReader, AcceptsAByteOrderMarkAndCrlf) {
  const auto r = parse("\xEF\xBB\xBFt_s,a_g\r\n0,0.1\r\n0.01,0.2\r\n0.02,-0.1\r\n");
  EXPECT_EQ(r.format, MotionFormat::csv);
  ASSERT_EQ(r.motion.size(), 3u);
  EXPECT_DOUBLE_EQ(r.motion.a[2], -0.1 * standard_gravity);
  const auto at2 = parse(
      "\xEF\xBB\xBF"
      "a\r\nb\r\nc\r\nNPTS= 2, DT= 0.01 SEC\r\n 0.1 0.2\r\n");
  EXPECT_EQ(at2.format, MotionFormat::at2);
  EXPECT_DOUBLE_EQ(at2.motion.a[1], 0.2 * standard_gravity);
}

TEST(MotionReader, CsvUnitsFollowTheColumnAndExtraColumnsAreIgnored) {
  EXPECT_DOUBLE_EQ(parse("t_s,a_cm_s2\n0,100\n0.5,50\n").motion.a[0], 1.0);
  const auto r = parse("# a comment\nt_s,a_m_s2,v_m_s,d_m\n1.0,2,0,0\n1.5,3,0,0\n");
  EXPECT_DOUBLE_EQ(r.motion.t0, 1.0);
  EXPECT_DOUBLE_EQ(r.motion.dt, 0.5);
  EXPECT_DOUBLE_EQ(r.motion.a[1], 3.0);
}

TEST(MotionReader, ResamplesAnUnevenCsvAtTheMedianInterval) {
  // Intervals 0.1, 0.1, 0.2, 0.1: median 0.1; a linear in t is reproduced exactly.
  const auto r = parse("t_s,a_m_s2\n0,0\n0.1,1\n0.2,2\n0.4,4\n0.5,5\n");
  ASSERT_TRUE(r.resampled.has_value());
  EXPECT_NEAR(r.motion.dt, 0.1, 1e-15);
  ASSERT_EQ(r.motion.size(), 6u);
  EXPECT_NEAR(r.motion.a[3], 3.0, 1e-12);
  io::MotionReadOptions even;
  even.resample = false;
  const auto e = error_of("t_s,a_m_s2\n0,0\n0.1,1\n0.2,2\n0.4,4\n0.5,5\n", even);
  EXPECT_NE(e.find("an even time column is required"), std::string::npos) << e;
  EXPECT_NE(e.find("rec:"), std::string::npos) << e;
}

TEST(MotionReader, TwoColumnsTakeTheirDtAndUnitsFromTheCallerOrAComment) {
  const auto r = parse("# dt = 0.01 s, units = gal\n0.00 10\n0.01 20\n0.02 30\n");
  EXPECT_EQ(r.format, MotionFormat::two_column);
  EXPECT_DOUBLE_EQ(r.motion.dt, 0.01);
  EXPECT_DOUBLE_EQ(r.motion.a[2], 0.3);
  io::MotionReadOptions o;
  o.dt = 0.5;
  o.units = "g";
  const auto s = parse("0 0.1\n0.5 0.2\n", o);
  EXPECT_DOUBLE_EQ(s.motion.a[1], 0.2 * standard_gravity);
  EXPECT_NE(error_of("0 0.1\n0.5 0.2\n").find("dt is not stated"), std::string::npos);
  o.dt = 0.25;
  EXPECT_NE(error_of("0 0.1\n0.5 0.2\n", o).find("rec:2: t = 0.5 is not t0 + 1 dt"), std::string::npos)
      << error_of("0 0.1\n0.5 0.2\n", o);
}

TEST(MotionReader, DefectsNameTheLineAndWhatWasExpected) {
  struct Case {
    std::string text, want;
  };
  for (const auto& c : std::vector<Case>{
           {"", "rec: is empty"},
           {"\xEF\xBB\xBF\r\n  \r\n", "rec: is empty"},
           {at2_head + "NPTS= 4, DT= 0.01 SEC\n0.1 0.2 0.3\n",
            "rec:5: NPTS the header (line 4) says NPTS = 4, but the file ends after 3 values"},
           {at2_head + "NPTS= 2, DT= 0.01 SEC\n0.1 0.2\n0.3\n",
            "rec:6: NPTS the header (line 4) says NPTS = 2, but value 3 is here"},
           {at2_head + "NPTS= 3, DT= 0.01 SEC\n0.1 x 0.3\n", "rec:5: value 2 = 'x' is not a number"},
           {at2_head + "NPTS= 3, DT= 0.01 SEC\n0.1 nan 0.3\n", "rec:5: value 2 = nan is not finite"},
           {at2_head + "NPTS= 3, DT= 0 SEC\n0.1 0.2 0.3\n", "rec:4: DT = 0 violates DT > 0"},
           {"a\nb\nNPTS= 3\n", "AT2 file has 4 header lines"},
           {"t_s,a_g\n0,0.1\n0.01,abc\n", "rec:3: a_g = 'abc' is not a number"},
           {"t_s,a_g\n0,0.1\n0.01,NaN\n", "rec:3: a_g = NaN is not finite"},
           {"t_s,a_g\n0,0.1\n0,0.2\n", "rec:3: t_s = 0 is not after 0"},
           {"t_s,a_g,a_m_s2\n0,0.1,1\n", "a second acceleration column"},
           {"t_s,v_m_s\n0,1\n1,2\n", "rec:1: a_m_s2 column is missing"},
           {"t_s,a_g\n0,0.1\n", "at least 2 are needed"},
           {"# dt = 0.1\n0 1\n0.1 2 3\n", "rec:3: has 3 fields"},
           {"# dt = 0.1\n0 1\n0.1 inf\n", "rec:3: acceleration = inf is not finite"},
           {"# dt = 0.1\n0 1\n0.1 2\n0.25 3\n", "rec:4: t = 0.25 is not t0 + 2 dt = 0.2"},
       }) {
    EXPECT_NE(error_of(c.text).find(c.want), std::string::npos) << "input:\n"
                                                                << c.text << "\ngot: " << error_of(c.text);
  }
}

TEST(MotionReader, AFormatThatStatesItsUnitsRefusesOthers) {
  io::MotionReadOptions o;
  o.units = "m/s^2";
  EXPECT_NE(error_of("t_s,a_g\n0,0.1\n1,0.2\n", o).find("states its units (g)"), std::string::npos);
  EXPECT_NE(error_of(at2_head + "NPTS= 2, DT= 0.01 SEC\n0.1 0.2\n", o).find("states its units (g)"), std::string::npos);
  o.units = "g";
  EXPECT_NO_THROW(parse("t_s,a_g\n0,0.1\n1,0.2\n", o));
  o.units = "furlongs";
  EXPECT_NE(error_of("t_s,a_g\n0,0.1\n1,0.2\n", o).find("is not one of"), std::string::npos);
}

TEST(MotionReader, AnExplicitFormatOverridesDetection) {
  io::MotionReadOptions o;
  o.format = MotionFormat::at2;
  EXPECT_NE(error_of("t_s,a_g\n0,0.1\n1,0.2\n1.5,0\n2,0\n", o).find("is not an AT2 count line"), std::string::npos);
}

TEST(MotionWriter, At2RoundTripsTheValuesItWasWrittenFrom) {
  motion::GroundMotion m = motion::sine_motion(0.01, 3.0, 2.0, 0.005);
  for (std::size_t i = 0; i < m.size(); ++i) m.a[i] *= std::exp(-0.3 * m.time(i));
  std::ostringstream out;
  io::write_at2(out, m, {"a title", "a description"});
  std::istringstream in(out.str());
  const auto r = io::parse_motion(in, "written");
  EXPECT_EQ(r.format, MotionFormat::at2);
  EXPECT_EQ(r.header.at(0), "a title");
  EXPECT_DOUBLE_EQ(r.motion.dt, 0.005);
  ASSERT_EQ(r.motion.size(), m.size());
  double pga = 0.0;
  for (double x : m.a) pga = std::max(pga, std::abs(x));
  for (std::size_t i = 0; i < m.size(); ++i)
    EXPECT_NEAR(r.motion.a[i], m.a[i], 5e-10 * std::abs(m.a[i]) + 1e-15 * pga) << "sample " << i;
}

TEST(MotionReader, TheBundledSyntheticRecordGivesBackTheValuesItWasWrittenFrom) {
  // models/motions/decaying_pulse.AT2, as its header says:
  // a(t) = 0.25 g (t / 1.5 s) exp(1 - t / 1.5 s) sin(2 pi 2 Hz t), t = i 0.01 s, i = 0..1200,
  // written with 10 significant digits.
  const auto r = io::read_motion(LIQUEFY_SOURCE_DIR "/models/motions/decaying_pulse.AT2");
  EXPECT_EQ(r.format, MotionFormat::at2);
  EXPECT_DOUBLE_EQ(r.motion.dt, 0.01);
  ASSERT_EQ(r.motion.size(), 1201u);
  for (std::size_t i = 0; i < r.motion.size(); ++i) {
    const double t = static_cast<double>(i) * 0.01;
    const double want = 0.25 * standard_gravity * (t / 1.5) * std::exp(1.0 - t / 1.5) * std::sin(2.0 * pi * 2.0 * t);
    EXPECT_NEAR(r.motion.a[i], want, 5e-10 * std::abs(want) + 1e-15) << "sample " << i;
  }
}
