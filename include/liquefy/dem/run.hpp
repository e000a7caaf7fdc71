// One DEM run as the paper does it: water added to a packed bed, the intruder placed at the
// middle of the surface and released to rest, then both lateral walls shaken as A sin(w t)
// while the intruder's trajectory is recorded at a fixed interval. Restartable: save() and
// restore() continue the run bit for bit (same thread count). No file I/O here.
#pragma once

#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "liquefy/dem/accel.hpp"
#include "liquefy/dem/bed.hpp"

namespace liquefy::dem {

// The shaking a run asks for: a sine of amplitude and frequency, or a record (the walls then
// follow it, engine.hpp WallRecord, and amplitude and frequency are the record's equivalent
// sine, A = PGV^2 / PGA and f = PGA / (2 pi PGV), for reports and the one-period rule). The
// walls rest after a record that ends before `duration`.
struct ShakeSpec {
  double amplitude = 0.0;  // m
  double frequency = 0.0;  // Hz
  double duration = 0.0;   // s
  std::shared_ptr<const WallRecord> record{};
};

// One output row: the DEM trajectory columns of DESIGN.md section 3. h is the immersed depth
// of the intruder's lowest point below the bed surface beside it (surface_beside(), bed.hpp),
// h_level the same below the fixed water level (what h was before; the surface rises as the
// intruder displaces the bed, by about V_im / box width).
struct DemRow {
  double t = 0, x = 0, y = 0, h = 0, chi = 0, vx = 0, vy = 0, ax = 0, ay = 0, box_x = 0, h_level = 0;
};

// How settling the intruder before shaking ended: at rest (both energies below their
// thresholds, bed.hpp settle()), or at the dem.settle_time cap with the energies it reached.
struct RestState {
  bool rested = true;
  double intruder_ke = 0.0, intruder_threshold = 0.0;  // J; threshold dem.rest_energy x m g r
  double grains_ke = 0.0, grains_threshold = 0.0;      // J; threshold packing_rest_energy x m g r_mean x N
  double settle_time = 0.0;                            // s, simulated settling (the cap when not rested)
  long packing_unrested_rows = 0;                      // packing rows that hit their 2 s cap; -1 unknown
  // "the intruder's kinetic energy 3e-12 J > threshold 1e-13 J, the grains' 2e-9 J < 4e-7 J
  // after 5 s of settling"
  [[nodiscard]] std::string str() const;
};

// The intruder's vertical-acceleration s.d. as the run measured it (accel.hpp): the
// velocity sampled every `sample_interval` of shaking, differenced over `window`; the same
// for the sensitivity windows (5, 10, 15, 20 ms) alongside.
struct AccelSummary {
  double sd = 0.0;                   // m/s^2, over dem.accel_window: the G.E.L. criterion
  double window = 0.0;               // s, dem.accel_window rounded to whole samples
  double sample_interval = 0.0;      // s, accel_sample_interval rounded to whole steps
  long accelerations = 0;            // differences in sd (0: shaking shorter than the window)
  std::vector<double> windows, sds;  // s and m/s^2, accel_sensitivity_windows
};

// What the run measured; its regime is for the analysis module to tell (cli does).
struct DemSummary {
  double chi_final = 1.0;                      // 1
  double h0 = 0.0;                             // m, immersed depth at rest before shaking, below the surface beside it
  double h_final = 0.0;                        // m, the same at the end
  double h0_level = 0.0, h_final_level = 0.0;  // m, the same two below the fixed water level
  std::optional<double> h_iso;                 // m, isostatic depth in the bed's effective density
  std::optional<double> h_final_over_iso;
  double porosity = 0.0, water_level = 0.0, rho_eff = 0.0;
  double gamma = 0.0, pgv = 0.0;
  double dt = 0.0;
  long particle_steps = 0;  // over the whole run: settling and shaking (not packing)
  RestState rest;
  AccelSummary accel;
  std::vector<std::string> notes;
};

class DemRun {
 public:
  // Adds water (saturated scenes), places and settles the intruder for up to
  // scene.settle_time. Throws NumericalError if that becomes unstable; a settling that hits
  // the cap is not an error here: rest() says so, and the caller decides.
  DemRun(const DemScene& scene, const Bed& bed, const ShakeSpec& shake, int threads, const Progress& progress = {});
  // Continues a run saved by save(); throws IoError-free std::runtime_error on a mismatch.
  static DemRun restore(const DemScene& scene, const ShakeSpec& shake, int threads, std::istream& in);
  void save(std::ostream& out) const;

  // Advances the shaking by up to `seconds` (never past the duration), recording rows.
  // Returns the instability that stopped it, if any; the rows so far stay valid.
  std::optional<Instability> advance(double seconds);

  [[nodiscard]] bool done() const;
  [[nodiscard]] double shake_time() const;  // s since shaking started
  [[nodiscard]] const std::vector<DemRow>& rows() const { return rows_; }
  [[nodiscard]] const Engine& engine() const { return engine_; }
  [[nodiscard]] DemSummary summary() const;
  [[nodiscard]] const ShakeSpec& shake() const { return shake_; }
  [[nodiscard]] const RestState& rest() const { return rest_; }

 private:
  DemRun(const DemScene& scene, const ShakeSpec& shake, Engine engine);
  void record();
  void sample_accel();
  // m, the immersed depth of the intruder's lowest point below the surface beside it, and
  // below the water level (the first where no column beside it holds a grain).
  [[nodiscard]] std::pair<double, double> depths() const;

  DemScene scene_;
  ShakeSpec shake_;
  Engine engine_;
  double water_level_ = 0.0, porosity_ = 0.0;
  double h0_ = 0.0;       // m, below the surface beside the intruder
  long shake_step0_ = 0;  // engine step at which shaking started
  long steps_per_row_ = 1;
  long steps_per_sample_ = 1;  // steps between the acceleration statistic's velocity samples
  AccelSampler accel_;         // window 0: dem.accel_window; then accel_sensitivity_windows
  long settle_particle_steps_ = 0;
  RestState rest_;
  std::vector<DemRow> rows_;
  std::vector<std::string> notes_;
};

}  // namespace liquefy::dem
