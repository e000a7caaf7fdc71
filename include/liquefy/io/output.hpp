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

// Removes the temporaries `path.tmp.PID...` that a process of this machine killed mid-write
// left beside `path` (PID no longer running), so a resumed run leaves no partial files. Only
// for outputs one process owns: a temporary of a live process on another host that shares
// the directory would look stale here.
void remove_stale_temporaries(const std::string& path);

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

// A chart of series that each have their own x: curves (master curves) or markers (phase
// diagrams), optional log axes, and horizontal reference lines listed in the key. Points
// that a log axis cannot show (<= 0) and non-finite ones are left out; at least one point
// must remain. Throws IoError if gnuplot is missing or fails; the PNG appears complete or
// not at all.
// line; points (markers only; point_type 2 with a thick pen draws crosses, e.g. failures);
// linespoints (a curve through its marked samples, e.g. a work-precision curve).
enum class SeriesStyle { line, points, linespoints };
struct XYSeries {
  std::string title;
  std::vector<double> x, y;
  SeriesStyle style = SeriesStyle::line;
  int point_type = 7;  // gnuplot pt: 7 filled circle, 5 filled square, 9 filled triangle, 6/4/8 their open forms
  int color = 0;        // gnuplot lc index; 0: the next in gnuplot's cycle
  bool dashed = false;  // e.g. a model drawn over the data in the same colour
};
struct HLine {
  std::string title;
  double y = 0.0;
};
struct XYChart {
  std::string title, x_label, y_label;
  std::string key = "top right";  // gnuplot key position
  bool log_x = false, log_y = false;
  std::vector<XYSeries> series;
  std::vector<HLine> hlines;
};
void plot_xy(const std::string& path, const XYChart& chart);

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
  // An array of numbers, absent or non-finite ones as null.
  JsonObject& add(const std::string& key, const std::vector<std::optional<double>>& list);
  [[nodiscard]] std::string str() const;

 private:
  std::vector<std::pair<std::string, std::string>> fields_;
};

std::string json_quote(const std::string& s);

}  // namespace liquefy::io
