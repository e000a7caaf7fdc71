// Calibration files (fits/<name>/drag.toml, DESIGN.md section 3): the fitted drag law with its
// standard errors, how it was fitted (model, algorithm, status, misfit, AIC, program version,
// date) and the runs it was fitted to, each by file and FNV-1a 64-bit hash of its bytes.
// Written atomically; read back with every key and range checked (ConfigError naming the file,
// the line, the key and the allowed range). `liquefy sink --calibration` reads the [drag] table.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "liquefy/fit/bootstrap.hpp"
#include "liquefy/fit/drag_fit.hpp"
#include "liquefy/io/scene_reader.hpp"
#include "liquefy/physics/drag.hpp"

namespace liquefy::io {

struct CalibrationRun {
  std::string file;         // path as given to `liquefy fit`
  std::string fnv1a64;      // "0x" + 16 hex digits: FNV-1a 64 of the file's bytes
  double rms_misfit = 0.0;  // 1, chi
  double pgv_m_s = 0.0;     // m/s
  // 1, h_inf / h_iso fitted for this run alone (`fit --depth-factor-per-run`); absent: the
  // shared drag.final_depth_factor.
  std::optional<double> final_depth_factor;
  std::optional<double> final_depth_factor_se;  // 1
};

struct Calibration {
  physics::DragLaw drag;              // law, constant (m), pgv_exponent (1), pgv_reference (m/s)
  std::optional<double> constant_se;  // m; absent: not estimated
  // m, C's 95 % interval over seeds (`fit --bootstrap N`: N refits on resamples of each grid
  // point's seeds) and the refits it came from; absent: not measured. sink's settlement
  // interval spans it when given (physics::DragLaw::constant_interval).
  std::optional<std::pair<double, double>> constant_interval;
  long constant_interval_resamples = 0;
  std::optional<double> pgv_exponent_se;        // 1; absent: n held
  double final_depth_factor = 1.0;              // 1, h_inf / h_iso
  std::optional<double> final_depth_factor_se;  // 1; absent: held
  // [fit]: all optional in a hand-written file.
  std::string model, algorithm, status, program_version, date;
  long evaluations = 0;
  long points = 0;
  double rms_misfit = 0.0;    // 1
  std::optional<double> aic;  // 1
  // "sound" | "weak" (fit::FitResult::quality), "" when not recorded; a weak fit's reasons.
  std::string quality;
  std::vector<std::string> weak_reasons;
  std::vector<CalibrationRun> runs;
  std::string source;  // the file it was read from
};

// FNV-1a 64 of the file's bytes as "0x%016x". Throws IoError if it cannot be read.
std::string fnv1a64_file(const std::string& path);

// The calibration of a fit; `files[i]` is the file of fit.runs[i] (hashed here); with the
// fit's bootstrap over seeds, its interval of C (SeedBootstrap's interval and resamples).
Calibration calibration_from_fit(const fit::FitResult& fit, const std::vector<std::string>& files,
                                 const std::string& date, const fit::SeedBootstrap* bootstrap = nullptr);

// The current UTC time as ISO 8601, "2024-05-01T12:00:00Z".
std::string utc_now();

// Where a calibration's C comes from, for a report: the file, the fit's status, C's standard
// error and the range of validity the file records (its runs' PGVs; it records no grain size).
std::string calibration_provenance(const Calibration& c);
// A note when the calibration's fit is weak, with its reasons (what `sink --calibration` repeats).
std::optional<std::string> calibration_weak_note(const Calibration& c);
// A note when `pgv` (m/s) lies outside the PGV range of the calibration's runs: an extrapolation.
std::optional<std::string> calibration_range_note(const Calibration& c, double pgv);

// A scene with the calibration's drag law in place of its [drag]: C, its s.e., the provenance
// (calibration_provenance) and the runs' PGV range.
void apply_calibration(LoadedScene& scene, const Calibration& c);

void write_calibration(const std::string& path, const Calibration& c);
Calibration read_calibration(const std::string& path);
Calibration parse_calibration(std::string_view text, const std::string& source);

}  // namespace liquefy::io
