// The DEM scene (the [dem] table with what it needs of [medium] and [intruder]), the packed
// bed by the paper's protocol, and the measures taken on it: porosity and water level.
#pragma once

#include "liquefy/core/error.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "liquefy/dem/engine.hpp"

namespace liquefy::dem {

struct DemScene {
  int count = 2000;                 // grains
  double grain_radius = 0.002;      // m, mean radius
  double radius_sd = 0.08;          // 1, relative s.d. of the radii (clipped at 3 s.d.)
  double box_width = 0.30;          // m
  std::optional<double> thickness;  // m, l; default 0.1 grain_radius (so dt = 1e-6 s is ~1/10 sqrt(m/k))
  double stiffness = 20000.0;       // N/m
  double damping = 0.3;             // N s/m
  std::optional<double> time_step;  // s; default min(sqrt(m/k) / 10, half the stability limit)
  // s, the step the bed is packed with; default time_step. Lets a time-step study shake one
  // packed bed at several steps (pack once), instead of comparing different packings.
  std::optional<double> packing_time_step;
  double output_interval = 1e-3;  // s
  std::uint64_t seed = 1;
  // 1, the intruder is at rest before shaking when its kinetic energy < this x m g r:
  // 1e-10 is a speed of ~5e-6 m/s, 10 um of creep over 2 s of shaking.
  double rest_energy = 1e-10;
  double accel_window = 0.01;  // s, the G.E.L. statistic's differencing window: why 10 ms, see accel.hpp
  // s, simulated time the intruder is given to come to rest before shaking. A run that does
  // not rest within it is an error unless the user allows it (then marked rest.rested = false).
  double settle_time = 5.0;
  // Whether the floor shakes with the lateral walls. The paper moves the lateral walls only,
  // but its thresholds assume the medium follows the imposed motion: with a fixed floor the
  // bed is sheared and the intruder sinks by ~3 % of chi per second even at Gamma = 0.01 on
  // the paper scene (0.15 % with the floor moving). Default true: the ground shakes.
  bool floor_moves = true;
  // From the rest of the scene.
  double grain_density = 1050.0, fluid_density = 1000.0, friction = 0.6;
  bool saturated = true;
  double intruder_radius = 0.012, intruder_density = 1000.0;

  [[nodiscard]] double l() const { return thickness.value_or(0.1 * grain_radius); }
  [[nodiscard]] double r_min() const { return grain_radius * (1.0 - 3.0 * radius_sd); }
  [[nodiscard]] double m_min() const;  // kg, lightest possible grain
  [[nodiscard]] ContactLaw law() const { return {stiffness, damping, friction}; }
  [[nodiscard]] double stability() const { return stability_limit(law(), m_min()); }
  [[nodiscard]] double default_time_step() const;
  [[nodiscard]] double dt() const { return time_step.value_or(default_time_step()); }
  [[nodiscard]] double packing_dt() const { return packing_time_step.value_or(dt()); }
  // Problems with the values, one per line ("time_step = 3e-6 exceeds the stability limit ...").
  [[nodiscard]] Problems problems() const;
  // A digest of everything the packed bed depends on, for the bed cache.
  [[nodiscard]] std::uint64_t bed_key() const;
  // The bed key and everything else a run's trajectory depends on but its shaking: the
  // shaking step (the bed's is packing_dt), the intruder, the fluid, the output and rest
  // settings. A checkpoint is resumed only under the same run key; a sweep's key adds the
  // duration to it.
  [[nodiscard]] std::uint64_t run_key() const;
};

struct Bed {
  Particles grains;
  double water_level = 0.0;   // m, mean centre height of the top layer
  double porosity = 0.0;      // 1, below the water level
  double packing_time = 0.0;  // s, simulated
  long particle_steps = 0;
  // Rows of the packing that hit the 2 s cap before coming to rest; -1: unknown (a bed cached
  // by a liquefy that did not record it).
  long unrested_rows = 0;
  std::vector<std::string> notes;
};

// Progress of long stages: what, simulated time, and a fraction done in [0, 1].
using Progress = std::function<void(const std::string& stage, double t, double fraction)>;

// Rows of 100 N_MAX random positions 2 r_mean above the highest grain, overlaps removed,
// each row falling to rest (dry), until `count` grains. Deterministic for a seed and thread count.
Bed pack_bed(const DemScene& scene, int threads, const Progress& progress = {});

// Water level: mean of the highest grain centre in columns 2 r_mean wide.
double top_layer_height(const Particles& grains, double box_width, double r_mean);
// The bed's surface beside particle `intruder`, from which the paper measures h ("between the
// surface of the medium and the bottom of the intruder"): the water level's own measure (the
// mean of the highest grain centre per column 2 r_mean wide) over the columns laid from 1 to 3
// intruder radii from its centre on each side (floor(2 r / 2 r_mean) columns per side; 6 for
// the paper's 12 mm intruder on 2 mm grains), taking only columns wholly inside the box
// [left, right] and holding a grain. Grains under or over the intruder (centre within one
// radius of its axis) are outside every column. Nothing when no column holds a grain.
std::optional<double> surface_beside(const Particles& grains, std::size_t intruder, double r_mean, double left,
                                     double right);
// Porosity of the box below `level`: 1 - (grain area below it) / (width x level).
double porosity_below(const Particles& grains, double box_width, double level);

// Runs until the mean kinetic energy per grain is below packing_rest_energy x m g r_mean and,
// if `watch` names a particle (the intruder), its own kinetic energy is below
// watch_rest_energy x its m g r; checked every millisecond; gives up after max_time (s).
// Returns whether it came to rest. The grains' mean plateaus near 2e-7 (a few rattlers
// bounce for ever in their cages), but the intruder must be truly still: a loose criterion
// lets it creep by per cents of chi once shaking starts, which reads as liquefaction at
// Gamma = 0.01 (DESIGN.md, trap 2).
// `energies`, when given, receives the kinetic energies and thresholds of the last check.
struct SettleEnergies {
  double grains = 0.0, grains_threshold = 0.0;    // J, every particle but the watched one
  double watched = 0.0, watched_threshold = 0.0;  // J, the watched particle (0 without one)
  double time = 0.0;                              // s, simulated until rest or the cap
};
bool settle(Engine& engine, const DemScene& scene, double max_time, long& particle_steps,
            std::optional<Instability>& failure, std::optional<std::size_t> watch = std::nullopt,
            double watch_rest_energy = 0.0, SettleEnergies* energies = nullptr);

// 1: rest of the grains (packing rows, and the bed under a settling intruder).
inline constexpr double packing_rest_energy = 1e-6;

void save_bed(std::ostream& out, const Bed& bed);
Bed load_bed(std::istream& in);

}  // namespace liquefy::dem
