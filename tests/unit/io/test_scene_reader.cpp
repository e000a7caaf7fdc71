// The scene reader: what a valid file gives, how overrides apply, and that every problem
// is named with its place, key and allowed range, all at once.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/io/scene_reader.hpp"
#include "liquefy/physics/isostasy.hpp"

using liquefy::ConfigError;
using liquefy::io::parse_scene;

namespace {

const char* minimal = R"(
[medium]
grain_density = 1050.0
porosity = 0.355
friction = 0.48
[intruder]
shape = "sphere"
radius = 0.02
density = 1030.0
immersed_fraction = 0.12
)";

std::vector<liquefy::ConfigProblem> problems_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    parse_scene(text, "scene.toml", sets);
  } catch (const ConfigError& e) {
    return e.problems();
  }
  return {};
}

}  // namespace

TEST(SceneReader, MinimalSceneTakesDefaultsAndConvertsTheImmersedFraction) {
  const auto s = parse_scene(minimal, "scene.toml");
  EXPECT_TRUE(s.scene.medium.saturated);
  EXPECT_DOUBLE_EQ(s.scene.medium.fluid_density, 1000.0);
  EXPECT_FALSE(s.scene.shaking);
  const auto& in = s.scene.intruder;
  EXPECT_NEAR(liquefy::physics::immersed_volume(in.shape, in.initial_depth) / liquefy::physics::volume(in.shape), 0.12,
              1e-12);
  EXPECT_EQ(s.solver.model, "auto");
}

TEST(SceneReader, OverridesAreValidatedLikeTheFile) {
  const auto s = parse_scene(minimal, "scene.toml",
                             {"shaking.amplitude=0.0035", "shaking.frequency=1.6", "intruder.shape=sphere"});
  ASSERT_TRUE(s.scene.shaking);
  EXPECT_DOUBLE_EQ(s.scene.shaking->frequency, 1.6);
  const auto ps = problems_of(minimal, {"medium.porosity=1.3"});
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_EQ(ps[0].where, "--set medium.porosity=1.3");
  EXPECT_EQ(ps[0].key, "medium.porosity");
  EXPECT_NE(ps[0].message.find("0 < porosity < 1"), std::string::npos);
}

TEST(SceneReader, EveryProblemIsReportedWithLineAndColumn) {
  std::string text = minimal;
  text.replace(text.find("porosity = 0.355"), 16, "porosity = 1.355");
  text.replace(text.find("friction"), 8, "fricton");
  const auto ps = problems_of(text);
  // The out-of-range porosity, the unknown key, and the friction now missing.
  ASSERT_EQ(ps.size(), 3u);
  for (const auto& p : ps) EXPECT_EQ(p.where.rfind("scene.toml", 0), 0u) << p.str();
  EXPECT_EQ(ps[0].key, "medium.fricton");
  EXPECT_EQ(ps[0].where.rfind("scene.toml:5:", 0), 0u) << ps[0].where;
}

TEST(SceneReader, MalformedTomlReportsLineAndColumn) {
  const auto ps = problems_of("[medium]\nporosity = = 3\n");
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_EQ(ps[0].where.rfind("scene.toml:2:", 0), 0u) << ps[0].str();
}

TEST(SceneReader, BadSetSyntaxIsAProblemNotACrash) {
  for (const char* bad : {"porosity", "porosity=1", "medium.porosity", ".x=1", "a.b.c=1"}) {
    const auto ps = problems_of(minimal, {bad});
    ASSERT_EQ(ps.size(), 1u) << bad;
    EXPECT_EQ(ps[0].where, "--set");
  }
}

TEST(SceneReader, InitialDepthMustLieInsideTheShape) {
  std::string text = minimal;
  text.replace(text.find("immersed_fraction = 0.12"), 24, "initial_depth = 0.05");
  const auto ps = problems_of(text);
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_NE(ps[0].message.find("0 <= initial_depth <= 0.04"), std::string::npos) << ps[0].str();
}

TEST(SceneReader, BoxNeedsItsThreeSides) {
  std::string text = minimal;
  text.replace(text.find("shape = \"sphere\""), 16, "shape = \"box\"");
  const auto ps = problems_of(text);
  // width, length, height missing, radius does not apply to a box
  EXPECT_EQ(ps.size(), 4u);
}

TEST(SceneReader, WrongTypesAreNamed) {
  std::string text = minimal;
  text.replace(text.find("porosity = 0.355"), 16, "porosity = \"high\"");
  const auto ps = problems_of(text);
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_NE(ps[0].message.find("must be a number"), std::string::npos);
}

TEST(SceneReader, GammaAboveOneIsWarnedNotRefused) {
  const auto s = parse_scene(minimal, "scene.toml", {"shaking.amplitude=0.2", "shaking.frequency=3"});
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("Gamma"), std::string::npos);
}

TEST(SceneReader, IntruderDimensionsOutsideTheirRangeAreRefused) {
  // 1e-300 m or 1e300 m radii gave V = 0 or inf and NaN downstream.
  for (const char* r : {"1e-300", "1e300", "1e-10", "2e6"}) {
    const auto ps = problems_of(minimal, {std::string("intruder.radius=") + r});
    ASSERT_EQ(ps.size(), 1u) << r;
    EXPECT_EQ(ps[0].key, "intruder.radius");
    EXPECT_NE(ps[0].message.find("1e-09 <= radius <= 1e+06"), std::string::npos) << ps[0].str();
  }
  for (const char* r : {"1e-9", "1e6"})
    EXPECT_TRUE(problems_of(minimal, {std::string("intruder.radius=") + r}).empty()) << r;
  const auto ps = problems_of(
      minimal, {"intruder.shape=box", "intruder.width=1e300", "intruder.length=1", "intruder.height=1e-300"});
  std::vector<std::string> keys;
  for (const auto& p : ps) keys.push_back(p.key);
  EXPECT_NE(std::find(keys.begin(), keys.end(), "intruder.width"), keys.end());
  EXPECT_NE(std::find(keys.begin(), keys.end(), "intruder.height"), keys.end());
  EXPECT_EQ(std::find(keys.begin(), keys.end(), "intruder.length"), keys.end());
}

TEST(SceneReader, AnUnknownTableFromSetNamesTheFlag) {
  const auto ps = problems_of(minimal, {"foo.bar=1"});
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_EQ(ps[0].where, "--set foo.bar=1") << ps[0].str();
  EXPECT_EQ(ps[0].key, "foo");
  EXPECT_EQ(ps[0].str().find(":0:0"), std::string::npos) << ps[0].str();
}

TEST(SceneReader, RunSizesAreBounded) {
  struct Case {
    const char* set;
    const char* key;
    const char* range;
  };
  for (const Case& c :
       {Case{"solver.output_points=10000000000", "solver.output_points", "2 <= output_points <= 1000000"},
        Case{"solver.output_points=1000001", "solver.output_points", "<= 1000000"},
        Case{"solver.max_time_factor=1e300", "solver.max_time_factor", "max_time_factor <= 1e+06"},
        Case{"solver.max_time_factor=1e-300", "solver.max_time_factor", "1 <= max_time_factor"},
        Case{"shaking.duration=1e300", "shaking.duration", "duration <= 1e+07"},
        Case{"shaking.duration=1e-300", "shaking.duration", "1e-06 <= duration"}}) {
    const auto ps = problems_of(minimal, {"shaking.amplitude=0.0035", "shaking.frequency=1.6", c.set});
    ASSERT_EQ(ps.size(), 1u) << c.set;
    EXPECT_EQ(ps[0].key, c.key) << c.set;
    EXPECT_NE(ps[0].message.find(c.range), std::string::npos) << ps[0].str();
  }
  const auto s = parse_scene(minimal, "scene.toml",
                             {"solver.output_points=1000000", "solver.max_time_factor=1e6", "shaking.amplitude=0.0035",
                              "shaking.frequency=1.6", "shaking.duration=1e7"});
  EXPECT_EQ(s.solver.output_points, 1000000);
  EXPECT_EQ(s.solver.max_time_factor, 1e6);
}

TEST(SceneReader, SolverChoicesRememberWhereTheyWereSet) {
  std::string text = std::string(minimal) + "[solver]\nintegrator = \"closed-form\"\n";
  auto s = parse_scene(text, "scene.toml");
  EXPECT_EQ(s.solver.integrator_origin.key, "solver.integrator");
  EXPECT_EQ(s.solver.integrator_origin.where.rfind("scene.toml:12:", 0), 0u) << s.solver.integrator_origin.where;
  s = parse_scene(minimal, "scene.toml", {"solver.model=linear"});
  EXPECT_EQ(s.solver.model_origin.where, "--set solver.model=linear");
  EXPECT_EQ(s.solver.model_origin.key, "solver.model");
  // An unknown integrator names the registered ones.
  const auto ps = problems_of(minimal, {"solver.integrator=rk99"});
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_NE(ps[0].message.find("auto | " + liquefy::sinking::integrator_choices()), std::string::npos) << ps[0].str();
}

// intruder.density = 0.3 (meant as g/cm^3) on the lab sphere 12 % immersed: the pore fluid's
// buoyancy on the immersed part alone is 400 times its weight, Gamma_GEL_im = -192. The scene
// is refused at the density's line, saying why and what unit is expected.
TEST(SceneReader, ANegativeGammaGelImmersedIsRefusedSayingWhy) {
  const std::string text = std::string(minimal).replace(std::string(minimal).find("1030.0"), 6, "0.3");
  const auto ps = problems_of(text);
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_EQ(ps[0].key, "intruder.density");
  EXPECT_EQ(ps[0].where.rfind("scene.toml:", 0), 0u) << ps[0].where;
  EXPECT_NE(ps[0].message.find("gives Gamma_GEL_im = mu (1 - V_im(h0) rho_w / (V rho_B)) = -"), std::string::npos)
      << ps[0].message;
  EXPECT_NE(ps[0].message.find("kg/m^3: a value in g/cm^3?"), std::string::npos) << ps[0].message;
  // Resting on the surface there is no immersed part: allowed (and warned as a unit slip).
  const auto s = parse_scene(text, "scene.toml", {"intruder.immersed_fraction=0"});
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("intruder.density = 0.3 kg/m^3 is below 100 kg/m^3"), std::string::npos)
      << s.warnings[0];
  // A dry medium has no pore fluid to float in.
  EXPECT_NO_THROW(parse_scene(text, "scene.toml", {"medium.saturated=false"}));
}

// Values plausible only in another unit are warned, not refused: a density below 100 kg/m^3,
// a frequency above 50 Hz, an amplitude above 1 m; each warning names the place. A dry
// medium's light pore fluid (air) is not warned.
TEST(SceneReader, UnitSlipsAreWarnedButAllowed) {
  const std::string shaken = std::string(minimal) + "[shaking]\namplitude = 2.0\nfrequency = 0.3\n";
  std::string all;
  for (const auto& w : parse_scene(shaken, "scene.toml",
                                   {"medium.grain_density=2.65", "medium.saturated=false", "medium.fluid_density=1.2"})
                           .warnings)
    all += w + "\n";
  for (const auto& w : parse_scene(shaken, "scene.toml", {"shaking.amplitude=1e-5", "shaking.frequency=60"}).warnings)
    all += w + "\n";
  EXPECT_NE(all.find("--set medium.grain_density=2.65: medium.grain_density = 2.65 kg/m^3 is below 100 kg/m^3"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("shaking.frequency = 60 Hz is above 50 Hz"), std::string::npos) << all;
  EXPECT_NE(all.find("rad/s"), std::string::npos) << all;
  EXPECT_NE(all.find("shaking.amplitude = 2 m is above 1 m"), std::string::npos) << all;
  EXPECT_EQ(all.find("fluid_density"), std::string::npos) << all;
  EXPECT_TRUE(parse_scene(minimal, "scene.toml").warnings.empty());
}

// The friction as a repose angle in degrees, tan of it, exclusive with friction, in (0, 84].
TEST(SceneReader, FrictionAngleInDegreesGivesItsTangent) {
  std::string text(minimal);
  text.replace(text.find("friction = 0.48"), 15, "friction_angle_deg = 31.0");
  EXPECT_NEAR(parse_scene(text, "scene.toml").scene.medium.friction, std::tan(31.0 * liquefy::pi / 180.0), 1e-15);
  auto ps = problems_of(minimal, {"medium.friction_angle_deg=31"});
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_EQ(ps[0].key, "medium.friction_angle_deg");
  EXPECT_EQ(ps[0].message, "and medium.friction both given: give one");
  ps = problems_of(text, {"medium.friction_angle_deg=90"});
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_EQ(ps[0].message, "= 90 violates 0 < friction_angle_deg <= 84");
}

// drag.constant_se (m) is read, range-checked like the other keys, and where drag.constant
// was set is kept for the report; without it the origin is empty (the default).
TEST(SceneReader, DragConstantStandardErrorAndOriginAreRead) {
  const auto plain = parse_scene(minimal, "scene.toml");
  EXPECT_FALSE(plain.scene.drag.constant_se);
  EXPECT_TRUE(plain.drag_origin.empty());
  const auto s = parse_scene(std::string(minimal) + "[drag]\nconstant = 0.03\nconstant_se = 0.004\n", "scene.toml");
  EXPECT_EQ(s.scene.drag.constant_se, 0.004);
  EXPECT_EQ(s.drag_origin, "scene.toml:12:12");
  const auto ps = problems_of(minimal, {"drag.constant_se=-1"});
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_EQ(ps[0].where, "--set drag.constant_se=-1");
  EXPECT_EQ(ps[0].message, "= -1 violates 0 <= constant_se <= 1e+06");
}

// A bad shape leaves the sizes unread (which apply is unknown), not the intruder's density.
TEST(SceneReader, ABadShapeStillReportsTheIntrudersOtherKeys) {
  const auto ps = problems_of(minimal, {"intruder.shape=cube", "intruder.density=x", "intruder.width=1"});
  std::vector<std::string> keys;
  for (const auto& p : ps) keys.push_back(p.key);
  EXPECT_EQ(keys, (std::vector<std::string>{"intruder.shape", "intruder.density"}));
}
