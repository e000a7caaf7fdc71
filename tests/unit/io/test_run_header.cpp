// The DEM run header's one owner (io/run_header.hpp): what the writer writes the reader reads
// back field by field; an old header (before the effective scene) still reads; bad values
// are named at their line with their key and range; the effective scene round-trips into a
// scene equal to the one the run used, and an edited block is refused at its line.
#include <gtest/gtest.h>

#include <sstream>

#include "liquefy/analysis/run_analysis.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/io/run_header.hpp"
#include "liquefy/io/sweep.hpp"
#include "liquefy/io/trajectory_reader.hpp"

namespace {

using namespace liquefy;

// A header as `liquefy dem` builds it, on a scene with --set-like changes (150 grains, 5 cm box).
analysis::RunHeader sample_header(const dem::DemScene& scene, const dem::ShakeSpec& shake) {
  analysis::RunHeader h;
  h.scene = "models/paper_dem.toml";
  h.seed = scene.seed;
  h.amplitude = shake.amplitude, h.frequency = shake.frequency, h.duration = shake.duration;
  h.gamma = 0.2, h.pgv = 0.0260218;
  h.count = scene.count, h.porosity = 0.232375, h.water_level = 0.0365619698, h.saturated = true;
  h.radius = 0.012, h.density = 1000.0, h.h0 = 0.00648301167, h.h0_level = 0.00383683066;
  h.h_iso = 0.0220979437, h.h_iso_given = true;
  h.rest = analysis::RunRest{true, 4.65833e-17, 1.06511e-15, 4.98718e-12, 6.26489e-12, 0.344, 0};
  h.floor_moves = true;
  h.dt = 1e-6, h.output_interval = 1e-3, h.accel_window = 0.01;
  h.accel = analysis::RunAccel{0.38513882228458857, 1e-4, 0.01, 1901, {0.005, 0.01}, {0.656325017, 0.385138822}};
  h.effective_scene = io::make_effective_scene(io::effective_scene_toml(scene, shake, 0.232375));
  return h;
}

dem::DemScene small_scene() {
  dem::DemScene d;
  d.count = 150;
  d.box_width = 0.05;
  d.seed = 7;
  d.time_step = 1e-6;
  return d;
}

// The header lines as a CSV with two rows, parsed by the trajectory reader.
std::string csv_of(const std::vector<std::string>& lines) {
  std::string text = "# liquefy 0.1.0 dem trajectory of the intruder\n";
  for (const auto& l : lines) text += "# " + l + "\n";
  return text + "t_s,h_m,chi,ay_m_s2\n0,0.0065,1,0\n0.5,0.0066,0.99,0.1\n";
}
analysis::Trajectory parse(const std::string& text, const std::string& name = "runs/a.csv") {
  std::istringstream in(text);
  return io::parse_trajectory_csv(in, name);
}

}  // namespace

TEST(RunHeader, WhatTheWriterWritesTheReaderReadsBack) {
  const auto scene = small_scene();
  const dem::ShakeSpec shake{0.000345125282, 12.0, 0.5};
  const auto h = sample_header(scene, shake);
  const auto back = parse(csv_of(io::run_header_lines(h))).header;
  EXPECT_EQ(back.scene, h.scene);
  EXPECT_EQ(back.seed, h.seed);
  // Written to 9 significant digits (gamma and PGV to 6): read back to that precision.
  EXPECT_NEAR(*back.amplitude, *h.amplitude, 1e-9 * *h.amplitude);
  EXPECT_EQ(back.frequency, h.frequency);
  EXPECT_EQ(back.duration, h.duration);
  EXPECT_NEAR(*back.gamma, *h.gamma, 1e-6);
  EXPECT_NEAR(*back.pgv, *h.pgv, 1e-6 * *h.pgv);
  EXPECT_EQ(back.count, h.count);
  EXPECT_NEAR(*back.porosity, *h.porosity, 1e-6);
  EXPECT_EQ(back.saturated, true);
  EXPECT_NEAR(*back.h0, *h.h0, 1e-9 * *h.h0);
  EXPECT_NEAR(*back.h_iso, *h.h_iso, 1e-9 * *h.h_iso);
  EXPECT_TRUE(back.h_iso_given);
  ASSERT_TRUE(back.rest);
  EXPECT_TRUE(back.rest->rested);
  EXPECT_EQ(back.rest->packing_rows_unrested, 0);
  EXPECT_EQ(back.floor_moves, true);
  EXPECT_EQ(back.dt, 1e-6);
  EXPECT_EQ(back.accel_window, 0.01);
  ASSERT_TRUE(back.accel);
  // sd_m_s2 to 17 digits: bit for bit, so analyze classifies exactly as the run did.
  EXPECT_EQ(back.accel->sd, h.accel->sd);
  EXPECT_EQ(back.accel->windows, h.accel->windows);
  EXPECT_EQ(back.accel->accelerations, 1901);
  ASSERT_TRUE(back.effective_scene);
  EXPECT_EQ(back.effective_scene->toml, h.effective_scene->toml);
  EXPECT_EQ(back.effective_scene->fnv1a64, io::fnv1a64(h.effective_scene->toml));
}

TEST(RunHeader, TheEffectiveSceneIsTheSceneTheRunUsed) {
  auto scene = small_scene();
  scene.saturated = false;
  scene.floor_moves = false;
  scene.packing_time_step = 1.2e-6;
  const dem::ShakeSpec shake{0.0005, 5.0, 0.05};
  const auto back = parse(csv_of(io::run_header_lines(sample_header(scene, shake)))).header;
  const auto loaded = io::run_scene_of(back);
  ASSERT_TRUE(loaded && loaded->dem);
  const auto& d = *loaded->dem;
  EXPECT_EQ(d.count, 150);
  EXPECT_EQ(d.box_width, 0.05);
  EXPECT_EQ(d.seed, 7u);
  EXPECT_FALSE(d.saturated);
  EXPECT_FALSE(d.floor_moves);
  EXPECT_EQ(d.packing_time_step, 1.2e-6);
  EXPECT_EQ(d.dt(), scene.dt());
  EXPECT_EQ(d.l(), scene.l());  // the default thickness made explicit
  // Everything a run depends on, to the bit: the checkpoint key of the scene read back is the run's.
  EXPECT_EQ(d.run_key(), scene.run_key());
  ASSERT_TRUE(loaded->scene.shaking);
  EXPECT_EQ(loaded->scene.shaking->amplitude, 0.0005);
  EXPECT_EQ(loaded->scene.shaking->duration, 0.05);
  EXPECT_EQ(io::describe_scene(*loaded), "2D DEM, 150 grains, 5 cm box, dry");
}

TEST(RunHeader, AnEditedEffectiveSceneIsRefusedAtItsLine) {
  auto text = csv_of(io::run_header_lines(sample_header(small_scene(), {0.0003, 12.0, 0.5})));
  const auto at = text.find("# | count = 150");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 15, "# | count = 999");
  const int line = static_cast<int>(std::count(
                       text.begin(), text.begin() + static_cast<long>(text.find("# effective_scene")), '\n')) +
                   1;
  try {
    parse(text);
    FAIL() << "an edited block was read";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.problems().size(), 1u) << e.what();
    EXPECT_EQ(e.problems()[0].where, "runs/a.csv:" + std::to_string(line));
    EXPECT_EQ(e.problems()[0].key, "effective_scene.fnv1a64");
    EXPECT_NE(e.problems()[0].message.find("edited after the run"), std::string::npos) << e.what();
  }
  // A line removed from the block is caught too (the count of lines, then the hash).
  auto shorter = csv_of(io::run_header_lines(sample_header(small_scene(), {0.0003, 12.0, 0.5})));
  shorter.erase(shorter.find("# | seed = 7\n"), 13);
  EXPECT_THROW(parse(shorter), ConfigError);
}

TEST(RunHeader, AnOldHeaderWithoutTheBlockStillReads) {
  // fits/dt_study's format: no h0_level, no rest, no accel line, no effective scene.
  const auto t = parse(
      "# liquefy 0.1.0 dem trajectory of the intruder\n# scene: models/paper_dem.toml\n# seed: 1\n"
      "# shaking: amplitude_m = 0.000345125282, frequency_Hz = 12, duration_s = 2, gamma = 0.2, "
      "pgv_m_s = 0.0260218\n"
      "# bed: count = 1000, porosity = 0.195642, water_level_m = 0.0999074218, saturated = true\n"
      "# intruder: radius_m = 0.012, density_kg_m3 = 1000, h0_m = 0.00929238851, h_iso_m = none\n"
      "# floor_moves: false (lateral walls only)\n"
      "# dt_s = 1.39e-06, output_interval_s = 0.001, accel_window_s = 0.01\n"
      "t_s,h_m,chi\n0,0.0093,1\n2,0.0094,0.99\n");
  const auto& h = t.header;
  EXPECT_EQ(h.scene, "models/paper_dem.toml");
  EXPECT_EQ(h.floor_moves, false);
  EXPECT_TRUE(h.h_iso_given);
  EXPECT_FALSE(h.h_iso);
  EXPECT_FALSE(h.rest);
  EXPECT_FALSE(h.accel);
  EXPECT_FALSE(h.effective_scene);
  EXPECT_FALSE(io::run_scene_of(h));
  EXPECT_EQ(h.where("bed.porosity"), "runs/a.csv:5");
}

TEST(RunHeader, BadValuesAreNamedAtTheirLineWithKeyAndRange) {
  try {
    parse(
        "# liquefy 0.1.0 dem trajectory of the intruder\n# shaking: frequency_Hz = 0, gamma = abc, pgv_m_s = 0.01\n"
        "# bed: count = 1.5, porosity = 1, saturated = yes\n# seed: -1\nt_s,h_m,chi\n0,0,1\n");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    std::string all;
    for (const auto& p : e.problems()) all += p.str() + "\n";
    for (const char* part :
         {"runs/a.csv:2: shaking.frequency_Hz = 0 violates 0 < shaking.frequency_Hz",
          "runs/a.csv:2: shaking.gamma = 'abc' is not a number (0 <= shaking.gamma)",
          "runs/a.csv:3: bed.count = '1.5' is not an integer >= 0",
          "runs/a.csv:3: bed.porosity = 1 violates 0 < bed.porosity < 1",
          "runs/a.csv:3: bed.saturated = 'yes' is not true | false", "runs/a.csv:4: seed = '-1' is not a seed"})
      EXPECT_NE(all.find(part), std::string::npos) << part << " in\n" << all;
  }
}

TEST(RunHeader, ARunShorterThanOnePeriodIsTooShortNotRigid) {
  // Gamma = 0.5 at 5 Hz for 0.05 s (a quarter period; issue 13 item 8): chi barely moves, which
  // the criteria alone would call rigid.
  const auto t = parse(
      "# liquefy 0.1.0 dem trajectory of the intruder\n"
      "# shaking: amplitude_m = 0.00497, frequency_Hz = 5, duration_s = 0.05, gamma = 0.5, pgv_m_s = 0.156\n"
      "# bed: porosity = 0.2, saturated = true\n# intruder: h0_m = 0.006, h_iso_m = 0.022\n"
      "# accel: sd_m_s2 = 0.1\nt_s,h_m,chi\n0,0.006,1\n0.025,0.006,0.999\n0.05,0.006,0.998\n");
  const auto c = analysis::classify_trajectory(t);
  EXPECT_TRUE(c.too_short);
  EXPECT_EQ(c.label(), "too_short");
  EXPECT_FALSE(c.is(physics::Regime::rigid));
  const auto a = analysis::analyze_trajectory(t);
  EXPECT_EQ(a.half_life.status, analysis::HalfLifeStatus::too_short);
  // One whole period (0.2 s at 5 Hz) is a run: rigid by its chi drop.
  auto whole = t;
  whole.header.duration = 0.2;
  whole.t.back() = 0.2;
  EXPECT_FALSE(analysis::classify_trajectory(whole).too_short);
  EXPECT_EQ(analysis::classify_trajectory(whole).label(), "rigid");
  // The sweep index applies the same rule to a finished run's row.
  io::IndexRow row;
  row.status = "done", row.regime = "rigid", row.frequency = 5.0, row.duration = 0.05;
  EXPECT_NE(row.csv().find(",too_short,too_short,"), std::string::npos) << row.csv();
  row.duration = 0.2;
  EXPECT_NE(row.csv().find(",done,rigid,"), std::string::npos) << row.csv();
}
