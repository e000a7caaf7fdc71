// Writing results: every file is written to a temporary beside its target and renamed into
// place, so a crash leaves the old file or the new one, never a truncated one.
// Trajectory CSVs carry a '#' header (scene, program version, units); charts go through
// gnuplot; JSON objects are written by a small writer that never emits NaN.
#pragma once

#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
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

// Charts, written as PNG through gnuplot in the one style of io/chart_style.hpp. Every chart
// is a Figure of panels (small multiples on a grid); each panel is an XYChart. Points that a
// log axis cannot show (<= 0) and non-finite ones are left out; a panel needs one point left.
// Throws IoError if gnuplot is missing or fails; the PNG appears complete or not at all.
// With the environment variable LIQUEFY_PLOT_SCRIPT set (non-empty), the gnuplot script is
// also written beside the PNG as PNG.gp (data inline), for inspection and restyling.
//
// line; points (markers only); linespoints (a curve through its marked samples); band (the
// area between y and y_high filled, e.g. a regime between two boundary curves).
enum class SeriesStyle { line, points, linespoints, band };
struct XYSeries {
  std::string title;  // in the key; empty: not in the key
  std::vector<double> x, y;
  SeriesStyle style = SeriesStyle::line;
  int look = -1;                // chart_style::series_look index (colour, dash, point); -1: the panel's next
  int point_type = 0;           // gnuplot pt instead of the look's; 0: the look's
  bool dashed = false;          // dashed in its look's colour (a model drawn over its data)
  int dash = 0;                 // gnuplot dt instead of the look's (3: dotted guide lines); 0: the look's
  std::vector<double> y_high;   // band: the upper edge
  std::string rgb;              // "#rrggbb" instead of the look's colour (a band's fill)
  std::optional<double> order;  // position on the panel's colour scale: coloured by it (ordered series)
};
inline XYSeries make_series(std::string title, std::vector<double> x, std::vector<double> y,
                            SeriesStyle style = SeriesStyle::line, int look = -1) {
  XYSeries s;
  s.title = std::move(title);
  s.x = std::move(x);
  s.y = std::move(y);
  s.style = style;
  s.look = look;
  return s;
}
// A horizontal reference line across the panel, in the key.
struct HLine {
  std::string title;
  double y = 0.0;
};
// A horizontal band across the whole panel (a regime between constant boundaries), named
// by a label inside it at the left; infinite bounds reach the frame.
struct HBand {
  std::string label;
  double low = 0.0, high = 0.0;
  std::string rgb;
};
// Text at a point in data coordinates: a direct label (a boundary's formula and value).
struct Label {
  std::string text;
  double x = 0.0, y = 0.0;
  bool right_aligned = false;
  bool centred = false;
};
// Where the key goes: beside the plot, below it, or none (direct labels, a colour bar, or
// one key said in the figure's title for small multiples).
enum class KeyPlace { right, below, none };
struct XYChart {
  std::string title, x_label, y_label;
  KeyPlace key = KeyPlace::right;
  bool log_x = false, log_y = false;
  std::optional<std::pair<double, double>> x_range, y_range;  // default: the data's, padded
  std::vector<std::pair<double, std::string>> y_categories;   // a categorical y axis: value, name
  std::vector<XYSeries> series;
  std::vector<HLine> hlines;
  std::vector<HBand> hbands;
  std::vector<Label> labels;
  std::string color_scale;  // ordered series: the colour bar's label ("PGV (m/s)")
  bool log_color_scale = false;
};
struct Figure {
  std::string title;  // wrapped to the canvas
  std::vector<XYChart> panels;
  int columns = 1;
  int panel_width = 900, panel_height = 560;  // px of each grid cell
};
void plot_figure(const std::string& path, const Figure& figure);
// The gnuplot script plot_figure runs, writing `png`: exposed so tests can read it.
std::string figure_script(const Figure& figure, const std::string& png);

// One panel alone.
void plot_xy(const std::string& path, const XYChart& chart);

// Panels stacked vertically over one x axis, each with its curves (the first solid, the
// others dashed reference curves).
struct PlotCurve {
  std::string title;
  std::vector<double> y;
};
struct PlotPanel {
  std::string y_label;
  KeyPlace key = KeyPlace::right;
  std::vector<PlotCurve> curves;
};
Figure panels_figure(const std::string& title, const std::vector<double>& x, const std::string& x_label,
                     const std::vector<PlotPanel>& panels);
void plot_panels(const std::string& path, const std::string& title, const std::vector<double>& x,
                 const std::string& x_label, const std::vector<PlotPanel>& panels);

// A PNG of chi(t) and h(t) through gnuplot. Throws IoError if gnuplot is missing or fails.
Figure trajectory_figure(const sinking::SinkReport& report, const std::string& title);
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
