// The chart style: tick labels in engineering notation, tics that cover the axis, titles
// wrapped without cutting a word, looks that stay distinct, and the script builder's
// promises (every series named once, bands behind, an ordered scale).
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "liquefy/core/error.hpp"
#include "liquefy/io/chart_style.hpp"
#include "liquefy/io/output.hpp"

namespace cs = liquefy::io::chart_style;
namespace io = liquefy::io;

TEST(ChartStyle, TickLabelsAreEngineeringNotationOutsideTheReadableRange) {
  EXPECT_EQ(cs::eng(0.0), "0");
  EXPECT_EQ(cs::eng(0.05), "0.05");
  EXPECT_EQ(cs::eng(250.0), "250");
  EXPECT_EQ(cs::eng(1000.0), "1000");
  EXPECT_EQ(cs::eng(1e-6), "1e-6");  // the work-precision chart read "0.0000010"
  EXPECT_EQ(cs::eng(2.5e-5), "25e-6");
  EXPECT_EQ(cs::eng(5e-3), "5e-3");
  EXPECT_EQ(cs::eng(1.2e5), "120e3");
  EXPECT_EQ(cs::eng(-3e-9), "-3e-9");
  EXPECT_EQ(cs::eng(999.96e-6), "1e-3") << "rounding carries the mantissa into the next exponent";
}

TEST(ChartStyle, LogTicsLabelDecadesAndLinearTicsNiceSteps) {
  const std::string log = cs::tics(1e-7, 1e-1, true);
  for (const char* label : {"\"100e-9\" 1e-07", "\"1e-6\" 1e-06", "\"1e-3\" 0.001", "\"0.1\" 0.1"})
    EXPECT_NE(log.find(label), std::string::npos) << label << " in " << log;
  // Under two decades, 2 and 5 are labelled too.
  const std::string short_log = cs::tics(0.03, 0.6, true);
  for (const char* label : {"\"0.05\" 0.05", "\"0.1\" 0.1", "\"0.2\" 0.2", "\"0.5\" 0.5"})
    EXPECT_NE(short_log.find(label), std::string::npos) << label << " in " << short_log;
  const std::string lin = cs::tics(-0.004, 0.041, false);
  for (const char* label : {"\"0\" 0", "\"0.01\" 0.01", "\"0.04\" 0.04"})
    EXPECT_NE(lin.find(label), std::string::npos) << label << " in " << lin;
  EXPECT_EQ(lin.find("0.05"), std::string::npos) << "no tic beyond the axis";
  // One notation along an axis: 0.005 beside 0.01 stays plain; small values share an exponent.
  const std::string mixed = cs::tics(-0.012, 0.018, false);
  EXPECT_NE(mixed.find("\"0.005\" 0.005"), std::string::npos) << mixed;
  const std::string tiny = cs::tics(0.0, 2e-5, false);
  for (const char* label : {"\"0\" 0", "\"4e-6\" 4e-06", "\"10e-6\" 1e-05", "\"20e-6\" 2e-05"})
    EXPECT_NE(tiny.find(label), std::string::npos) << label << " in " << tiny;
}

TEST(ChartStyle, TitlesWrapAtSpacesAndNeverCutAPath) {
  const std::string path = "models/a_rather_long_scene_directory/lab_experiment_with_a_long_name.toml";
  const std::string w = cs::wrap(path + ": stiffness, cost to max error 1e-6 of the motion, inertial model", 40);
  EXPECT_NE(w.find(path), std::string::npos) << "the path stays whole: " << w;
  std::size_t start = 0;
  for (std::size_t nl = w.find('\n'); nl != std::string::npos; start = nl + 1, nl = w.find('\n', start)) {
    const std::string line = w.substr(start, nl - start);
    EXPECT_TRUE(line.size() <= 40 || line.find(' ') == std::string::npos) << line;
  }
  EXPECT_EQ(cs::wrap("a b\nc", 80), "a b\nc") << "newlines kept";
}

TEST(ChartStyle, TwelveColoursThenDashesKeepFortyEightSeriesApart) {
  std::set<std::string> colours;
  for (std::size_t i = 0; i < cs::palette_size; ++i) colours.insert(cs::series_look(i).color);
  EXPECT_EQ(colours.size(), 12u);
  std::set<std::pair<std::string, int>> looks;
  for (std::size_t i = 0; i < 48; ++i) looks.insert({cs::series_look(i).color, cs::series_look(i).dash});
  EXPECT_EQ(looks.size(), 48u);
  // Reference lines never take a series colour of the first few series.
  for (std::size_t k = 1; k < 4; ++k) EXPECT_EQ(colours.count(cs::reference_look(k).color), 0u) << k;
}

TEST(ChartStyle, ScriptNamesEverySeriesOnceAndDrawsBandsAndScales) {
  io::XYChart c;
  c.log_y = true;
  for (int i = 0; i < 14; ++i)
    c.series.push_back(io::make_series("run " + std::to_string(i), {1, 2, 3}, {0.1, 0.2 * (i + 1), 0.3}));
  c.series.push_back(io::make_series("off the log axis", {1}, {-1.0}));  // kept in the key, no data
  c.hbands = {{"rigid", -INFINITY, 0.05, cs::rigid_fill}};
  c.hlines = {{"boundary", 0.05}};
  io::Figure f{"a title", {c, c}, 2};
  f.panels[1].series[0].order = 1.0;
  f.panels[1].color_scale = "PGV (m/s)";
  const std::string s = io::figure_script(f, "out.png");
  for (int i = 0; i < 14; ++i) {
    const std::string t = "title \"run " + std::to_string(i) + "\"";
    const auto first = s.find(t);
    ASSERT_NE(first, std::string::npos) << t;
    const auto second = s.find(t, first + 1);
    ASSERT_NE(second, std::string::npos) << "once per panel";
    EXPECT_EQ(s.find(t, second + 1), std::string::npos) << t;
  }
  EXPECT_NE(s.find("NaN with lines"), std::string::npos) << "an empty series keeps its key entry";
  EXPECT_NE(s.find("rect from graph 0, first"), std::string::npos);
  EXPECT_NE(s.find("set palette defined"), std::string::npos);
  EXPECT_NE(s.find("lc palette cb 1"), std::string::npos);
  EXPECT_NE(s.find("set multiplot layout 1,2"), std::string::npos);
  // A panel with nothing to draw is an error naming the output, not an empty chart.
  io::XYChart empty;
  empty.series.push_back(io::make_series("x", {1}, {NAN}));
  EXPECT_THROW(io::figure_script(io::Figure{"", {empty}}, "e.png"), liquefy::IoError);
}
