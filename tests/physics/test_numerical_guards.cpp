// Numerical guards: the corners of the valid input space of `thresholds` and `sink` (every
// bound of io::scene_limits, rho_B equal to rho_eff exactly and within an ulp, Gamma from 1e-9
// to its maximum, the smallest and largest intruders, friction, porosity and duration
// extremes), taken through the scene reader (which defines what is valid), physics:: and
// sinking::run_sink. Every scene either is refused with a ConfigError, stops with a
// NumericalError or a non-success status that says why, or gives finite numbers everywhere:
// never NaN or infinity, never a crash. SI units throughout.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/io/scene_reader.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/physics/thresholds.hpp"
#include "liquefy/sinking/sink.hpp"

namespace {

using namespace liquefy;
namespace lim = io::scene_limits;

// The extreme allowed values of a limit: an open end at 0 gives the smallest normal double.
double lo(lim::Limit l) {
  if (!l.lo_open) return l.lo;
  return l.lo == 0.0 ? std::numeric_limits<double>::min() : std::nextafter(l.lo, INFINITY);
}
double hi(lim::Limit l) { return l.hi_open ? std::nextafter(l.hi, 0.0) : l.hi; }

std::string num(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x);
  std::string s = b;
  // TOML floats need a '.' or an exponent.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// One point of the input space; rho_b < 0 means "rho_eff times -rho_b", nudged by `ulps`.
struct Point {
  double grain = 2650, fluid = 1000, porosity = 0.4, friction = 0.6;
  bool saturated = true;
  std::string shape = "sphere";
  double radius = 0.02, width = 1, length = 1, height = 1;
  double rho_b = 1500;
  int ulps = 0;
  double fraction = 0.1;
  double gamma = 0.2, frequency = 2;
  double amplitude = 0;  // m; 0: from gamma and frequency
  double duration = 0;   // 0: none, shake until settled
  double constant = 0.02, exponent = 1, reference = 0.01;
  std::string model = "auto";
};

double rho_eff_of(const Point& p) {
  physics::Medium m;
  m.grain_density = p.grain;
  m.fluid_density = p.fluid;
  m.porosity = p.porosity;
  m.saturated = p.saturated;
  return physics::effective_density(m);
}

std::string toml(const Point& p) {
  double rho_b = p.rho_b < 0 ? -p.rho_b * rho_eff_of(p) : p.rho_b;
  for (int i = 0; i < std::abs(p.ulps); ++i) rho_b = std::nextafter(rho_b, p.ulps > 0 ? INFINITY : 0.0);
  const double w = 2 * pi * p.frequency;
  std::string s = "[medium]\ngrain_density = " + num(p.grain) + "\nfluid_density = " + num(p.fluid) +
                  "\nporosity = " + num(p.porosity) + "\nfriction = " + num(p.friction) +
                  "\nsaturated = " + (p.saturated ? "true" : "false") + "\n[intruder]\nshape = \"" + p.shape + "\"\n";
  if (p.shape == "box")
    s += "width = " + num(p.width) + "\nlength = " + num(p.length) + "\nheight = " + num(p.height) + "\n";
  else
    s += "radius = " + num(p.radius) + "\n";
  s += "density = " + num(rho_b) + "\nimmersed_fraction = " + num(p.fraction) + "\n";
  s += "[shaking]\namplitude = " + num(p.amplitude > 0 ? p.amplitude : p.gamma * standard_gravity / (w * w)) +
       "\nfrequency = " + num(p.frequency) + "\n";
  if (p.duration > 0) s += "duration = " + num(p.duration) + "\n";
  s += "[drag]\nconstant = " + num(p.constant) + "\npgv_exponent = " + num(p.exponent) +
       "\npgv_reference = " + num(p.reference) + "\n";
  // Fewer points than a user's default: the guards are about values, not resolution.
  s += "[solver]\nmodel = \"" + p.model + "\"\noutput_points = 20\n";
  return s;
}

struct Tally {
  int finite = 0, refused = 0, stopped = 0;
};

// Runs one point; records a failure naming the scene for any non-finite number.
void check(const Point& p, Tally& tally) {
  const std::string text = toml(p);
  io::LoadedScene loaded;
  try {
    loaded = io::parse_scene(text, "corner.toml");
  } catch (const ConfigError&) {
    ++tally.refused;  // outside the valid space, with a message: fine
    return;
  }
  bool ok = true;
  auto finite = [&](double v, const char* what) {
    if (!std::isfinite(v)) {
      ADD_FAILURE() << what << " = " << v << " for\n" << text;
      ok = false;
    }
  };
  const auto& sc = loaded.scene;
  const double rho_eff = physics::effective_density(sc.medium);
  finite(rho_eff, "rho_eff");
  const auto t =
      physics::compute_thresholds(sc.medium, sc.intruder.shape, sc.intruder.density, sc.intruder.initial_depth);
  finite(t.gamma_hl, "gamma_hl");
  finite(t.gamma_gel, "gamma_gel");
  finite(t.gamma_gel_immersed, "gamma_gel_immersed");
  if (const auto h = physics::isostatic_depth(sc.intruder.shape, sc.intruder.density, rho_eff)) finite(*h, "h_eq");
  try {
    const auto r = sinking::run_sink(sc, loaded.solver);
    const std::pair<const char*, double> numbers[] = {{"gamma", r.gamma},
                                                      {"pga", r.pga},
                                                      {"pgv", r.pgv},
                                                      {"h0", r.h0},
                                                      {"drag_t_half", r.drag_t_half},
                                                      {"alpha", r.alpha},
                                                      {"beta", r.beta},
                                                      {"inertial_time", r.inertial_time},
                                                      {"h_final", r.h_final},
                                                      {"settlement", r.settlement},
                                                      {"t_end", r.t_end}};
    for (const auto& [name, v] : numbers) finite(v, name);
    if (r.h_eq) finite(*r.h_eq, "h_eq");
    if (r.t_half) finite(*r.t_half, "t_half");
    const std::pair<const char*, const std::vector<double>*> series[] = {
        {"t(i)", &r.result.t}, {"h(i)", &r.result.h}, {"v(i)", &r.result.v}, {"chi(i)", &r.chi}};
    for (const auto& [name, values] : series)
      for (double v : *values)
        if (!std::isfinite(v)) {
          finite(v, name);
          break;
        }
    const auto st = r.result.status;
    const bool answered =
        !r.integrated || st == sinking::IntegrationStatus::reached_end || st == sinking::IntegrationStatus::settled ||
        st == sinking::IntegrationStatus::reached_bottom || st == sinking::IntegrationStatus::fully_immersed;
    if (!answered) {
      // A run that stopped short must say why, in the report the user sees.
      EXPECT_FALSE(r.notes.empty() && r.result.message.empty()) << "silent " << r.stop_reason << " for\n" << text;
      ++tally.stopped;
    } else if (ok) {
      ++tally.finite;
    }
  } catch (const ConfigError&) {
    ++tally.refused;
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()), "") << text;
    ++tally.stopped;
  }
}

// Every corner value of one dimension, the others at a middle scene.
struct Axis {
  const char* name;
  std::vector<std::function<void(Point&)>> corners;
};

std::vector<Axis> axes() {
  const double eps = 1e-12;
  return {
      {"grain_density",
       {[](Point& p) {
          p.grain = lo(lim::density);
          p.fluid = lo(lim::density);
          p.saturated = false;
        },
        [](Point& p) { p.grain = hi(lim::density); }}},
      {"fluid_density",
       {[](Point& p) { p.fluid = lo(lim::density); },
        [](Point& p) {
          p.grain = hi(lim::density);
          p.fluid = std::nextafter(hi(lim::density), 0.0);
        }}},
      {"density",
       {[](Point& p) { p.rho_b = lo(lim::density); }, [](Point& p) { p.rho_b = hi(lim::density); },
        [](Point& p) { p.rho_b = -1; }, [](Point& p) { p.rho_b = -1, p.ulps = 1; },
        [](Point& p) { p.rho_b = -1, p.ulps = -1; }, [](Point& p) { p.rho_b = -(1 + 1e-9); },
        [](Point& p) { p.rho_b = -(1 - 1e-9); }, [](Point& p) { p.rho_b = -(1 + 2e-9); }}},
      {"porosity", {[=](Point& p) { p.porosity = eps; }, [=](Point& p) { p.porosity = 1 - eps; }}},
      {"friction",
       {[](Point& p) { p.friction = lo(lim::friction); }, [](Point& p) { p.friction = hi(lim::friction); }}},
      {"shape",
       {[](Point& p) { p.radius = lo(lim::dimension); }, [](Point& p) { p.radius = hi(lim::dimension); },
        [](Point& p) { p.shape = "disc", p.radius = lo(lim::dimension); },
        [](Point& p) { p.shape = "disc", p.radius = hi(lim::dimension); },
        [](Point& p) { p.shape = "box", p.width = p.length = p.height = lo(lim::dimension); },
        [](Point& p) { p.shape = "box", p.width = p.length = p.height = hi(lim::dimension); },
        [](Point& p) {
          p.shape = "box", p.width = hi(lim::dimension), p.length = hi(lim::dimension), p.height = lo(lim::dimension);
        },
        [](Point& p) {
          p.shape = "box", p.width = lo(lim::dimension), p.length = lo(lim::dimension), p.height = hi(lim::dimension);
        }}},
      {"immersed_fraction", {[](Point& p) { p.fraction = 0; }, [](Point& p) { p.fraction = 1; }}},
      {"gamma",
       {[](Point& p) { p.gamma = 1e-9; }, [](Point& p) { p.gamma = lim::gamma_max; },
        [](Point& p) { p.gamma = 1e-9, p.frequency = lo(lim::frequency); },
        [](Point& p) { p.gamma = lim::gamma_max, p.frequency = hi(lim::frequency); },
        [](Point& p) { p.gamma = 1e-9, p.frequency = hi(lim::frequency); }}},
      {"amplitude",
       {[](Point& p) { p.amplitude = lo(lim::amplitude); },
        [](Point& p) { p.amplitude = lo(lim::amplitude), p.frequency = hi(lim::frequency); },
        [](Point& p) { p.amplitude = hi(lim::amplitude), p.frequency = lo(lim::frequency); },
        [](Point& p) { p.amplitude = hi(lim::amplitude), p.frequency = 0.5; }}},
      {"duration",
       {[](Point& p) { p.duration = lo(lim::duration); }, [](Point& p) { p.duration = hi(lim::duration); }}},
      {"drag",
       {[](Point& p) { p.constant = lo(lim::drag_constant); }, [](Point& p) { p.constant = hi(lim::drag_constant); },
        [](Point& p) { p.exponent = 5, p.reference = lo(lim::pgv_reference); },
        [](Point& p) { p.exponent = 5, p.reference = hi(lim::pgv_reference); },
        [](Point& p) { p.exponent = 1e-9, p.reference = hi(lim::pgv_reference); }}},
      {"model",
       {[](Point& p) { p.model = "inertial"; }, [](Point& p) { p.model = "overdamped"; },
        [](Point& p) { p.model = "linear"; }}},
  };
}

}  // namespace

// Each corner alone, on a middle scene: quartz sand in water (Gamma_HL = 0.6 x 1650 / 2650 =
// 0.37, Gamma_GEL_im = 0.6 (1 - 0.1 x 1000 / 1500) = 0.56), at Gamma = 0.2 (rigid: answered
// without integrating) and 0.45 (H.L.: the ODE is integrated).
TEST(NumericalGuards, EveryCornerAloneGivesFiniteNumbersOrAClearError) {
  Tally tally;
  for (double gamma : {0.2, 0.45})
    for (const auto& axis : axes())
      for (const auto& corner : axis.corners) {
        Point p;
        p.gamma = gamma;
        corner(p);
        SCOPED_TRACE(axis.name);
        check(p, tally);
      }
  // Most corners lie inside the valid space and are answered, not refused.
  EXPECT_GT(tally.finite, 2 * (tally.refused + tally.stopped))
      << tally.finite << " finite, " << tally.refused << " refused, " << tally.stopped << " stopped";
}

// Corners of several dimensions at once: 600 points drawn (fixed seed) from the product of
// every axis' corners and its middle value.
TEST(NumericalGuards, CornersCombinedGiveFiniteNumbersOrAClearError) {
  const auto all = axes();
  std::mt19937 rng(7);
  Tally tally;
  for (int i = 0; i < 600; ++i) {
    Point p;
    p.gamma = i % 2 ? 0.45 : 0.2;
    for (const auto& axis : all) {
      std::uniform_int_distribution<std::size_t> pick(0, axis.corners.size());  // size(): middle value
      if (const auto k = pick(rng); k < axis.corners.size()) axis.corners[k](p);
    }
    check(p, tally);
  }
  RecordProperty("finite", tally.finite);
  RecordProperty("refused", tally.refused);
  RecordProperty("stopped", tally.stopped);
  EXPECT_GT(tally.finite, 0);
}
