// Writing results: every file is written to a temporary beside its target and renamed into
// place, so a crash leaves the old file or the new one, never a truncated one.
// Trajectory CSVs carry a '#' header (scene, program version, units); charts go through
// gnuplot; JSON objects are written by a small writer that never emits NaN.
#pragma once

#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "liquefy/sinking/sink.hpp"

namespace liquefy::io {

// Throws IoError unless `path` could be created: its directory exists and it is not a
// directory itself. Checked for every output before any is written, so a run that
// cannot write all its outputs writes none.
void check_writable(const std::string& path);

// Writes through `fill` into `path` atomically (temporary + rename). Throws IoError.
void write_atomically(const std::string& path, const std::function<void(std::ostream&)>& fill);

// The trajectory CSV: columns t_s,h_m,v_m_s,chi.
void write_trajectory_csv(const std::string& path, const sinking::SinkReport& report, const std::string& scene);

// A chart: panels stacked vertically over one x axis, each with its curves (the first solid,
// the others dashed), written as PNG through gnuplot. Throws IoError if gnuplot is missing
// or fails; the PNG appears complete or not at all.
struct PlotCurve {
  std::string title;
  std::vector<double> y;
};
struct PlotPanel {
  std::string y_label;
  std::string key;  // gnuplot key position, e.g. "top right"
  std::vector<PlotCurve> curves;
};
void plot_panels(const std::string& path, const std::string& title, const std::vector<double>& x,
                 const std::string& x_label, const std::vector<PlotPanel>& panels);

// A log-log chart of (x, y) series, one line with points each; a series marked `failed` is
// drawn as crosses only (where a method failed, its y a placeholder the caller chooses).
// PNG through gnuplot, written atomically. Throws IoError if gnuplot is missing or fails.
struct XySeries {
  std::string title;
  std::vector<double> x, y;  // positive, finite
  bool failed = false;
};
void plot_log_log(const std::string& path, const std::string& title, const std::string& x_label,
                  const std::string& y_label, const std::vector<XySeries>& series);

// A PNG of chi(t) and h(t) through gnuplot. Throws IoError if gnuplot is missing or fails.
void plot_trajectory(const std::string& path, const sinking::SinkReport& report, const std::string& title);

// A flat JSON object, keys in insertion order. Non-finite numbers and absent optionals
// are written as null.
class JsonObject {
 public:
  JsonObject& add(const std::string& key, double x);
  JsonObject& add(const std::string& key, const std::optional<double>& x);
  JsonObject& add(const std::string& key, const std::string& s);
  JsonObject& add(const std::string& key, const char* s) { return add(key, std::string(s)); }
  JsonObject& add(const std::string& key, bool b);
  JsonObject& add(const std::string& key, long n);
  JsonObject& add(const std::string& key, const std::vector<std::string>& list);
  [[nodiscard]] std::string str() const;

 private:
  std::vector<std::pair<std::string, std::string>> fields_;
};

std::string json_quote(const std::string& s);

}  // namespace liquefy::io
