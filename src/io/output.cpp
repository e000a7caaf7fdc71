#include "liquefy/io/output.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "liquefy/core/error.hpp"
#include "liquefy/io/chart_style.hpp"

namespace liquefy::io {
namespace fs = std::filesystem;

void check_writable(const std::string& path) {
  const fs::path target(path);
  // Missing parent directories are made, as `sweep --out` and `--vtk` make theirs: a user's
  // `--out runs/x.csv` should not fail for want of a `mkdir runs`.
  if (target.has_parent_path() && !fs::is_directory(target.parent_path())) {
    std::error_code ec;
    fs::create_directories(target.parent_path(), ec);
    if (ec || !fs::is_directory(target.parent_path()))
      throw IoError(path, "directory " + target.parent_path().string() + " cannot be made (" +
                              (ec ? ec.message() : std::string("a file of that name is in the way")) + ")");
  }
  if (fs::is_directory(target)) throw IoError(path, "is a directory");
}

void write_atomically(const std::string& path, const std::function<void(std::ostream&)>& fill) {
  check_writable(path);
  const fs::path target(path);
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError(path, "cannot be written");
    out.precision(17);
    try {
      fill(out);
    } catch (...) {
      // A fill that fails part-way (a bad row of a batch) leaves no temporary behind either.
      out.close();
      std::error_code ec;
      fs::remove(tmp, ec);
      throw;
    }
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw IoError(path, "write failed (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw IoError(path, "cannot be renamed into place: " + ec.message());
  }
}

void remove_stale_temporaries(const std::string& path) {
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string prefix = target.filename().string() + ".tmp.";
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    // The writer's pid follows the prefix (then ".png" for charts).
    long pid = 0;
    std::size_t i = prefix.size();
    for (; i < name.size() && name[i] >= '0' && name[i] <= '9' && pid < 1L << 40; ++i) pid = pid * 10 + (name[i] - '0');
    if (i == prefix.size() || pid <= 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // still running (or not ours to ask)
    std::error_code rm;
    fs::remove(it->path(), rm);
  }
}

void write_trajectory_csv(const std::string& path, const sinking::SinkReport& r, const std::string& scene) {
  write_atomically(path, [&](std::ostream& os) {
    os << "# liquefy " << LIQUEFY_VERSION << " sink trajectory\n";
    os << "# scene: " << scene << "\n";
    os << "# regime: " << physics::regime_names.name(r.regime)
       << ", model: " << (r.choice.model ? sinking::model_names.name(*r.choice.model) : "none")
       << ", integrator: " << r.choice.integrator << "\n";
    os << "# h0_m: " << r.h0 << ", h_eq_m: " << (r.h_eq ? fmt(*r.h_eq, 17) : "none") << "\n";
    os << "# units: t_s time (s), h_m immersed depth of the intruder's lowest point below the surface "
          "(m, downward), v_m_s dh/dt (m/s), chi normalized emerged volume (1)\n";
    os << "t_s,h_m,v_m_s,chi\n";
    const auto& res = r.result;
    for (std::size_t i = 0; i < res.t.size(); ++i)
      os << res.t[i] << ',' << res.h[i] << ',' << res.v[i] << ',' << r.chi[i] << '\n';
  });
}

namespace {

// Runs gnuplot on `script` through its standard input, without a shell (no path in the
// script can be taken for a command). Returns gnuplot's exit status and what it printed.
int run_gnuplot(const std::string& script, std::string& output) {
  int in_pipe[2], out_pipe[2];
  if (::pipe(in_pipe) != 0) return -1;
  if (::pipe(out_pipe) != 0) {
    ::close(in_pipe[0]);
    ::close(in_pipe[1]);
    return -1;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in_pipe[0], 0);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 2);
  posix_spawn_file_actions_addclose(&actions, in_pipe[1]);
  posix_spawn_file_actions_addclose(&actions, out_pipe[0]);
  char arg0[] = "gnuplot";
  char* argv[] = {arg0, nullptr};
  pid_t pid = 0;
  const int spawned = ::posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(in_pipe[0]);
  ::close(out_pipe[1]);
  if (spawned != 0) {
    ::close(in_pipe[1]);
    ::close(out_pipe[0]);
    output = "gnuplot not found (install gnuplot-nox)";
    return -1;
  }
  // Write the whole script, then read what gnuplot said: it reads its input as it comes
  // and prints only short error lines, so neither pipe fills while the other waits.
  const char* data = script.data();
  std::size_t left = script.size();
  ::signal(SIGPIPE, SIG_IGN);
  while (left > 0) {
    const ssize_t w = ::write(in_pipe[1], data, left);
    if (w <= 0) break;
    data += w;
    left -= static_cast<std::size_t>(w);
  }
  ::close(in_pipe[1]);
  char buf[512];
  for (ssize_t r; (r = ::read(out_pipe[0], buf, sizeof buf)) > 0;) output.append(buf, static_cast<std::size_t>(r));
  ::close(out_pipe[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A gnuplot double-quoted string: no quotes or backslashes of its own, "\n" for newlines.
std::string gp_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '\n')
      out += "\\n";
    else if (c == '"' || c == '\\')
      out += '\'';
    else
      out += c;
  }
  return out + "\"";
}

// Runs a chart script that writes `png` (a temporary beside `path`) and renames it into
// place: the PNG appears complete or not at all. Throws IoError naming `path`.
void render_png(const std::string& path, const std::string& png, const std::string& script) {
  std::string output;
  const int status = run_gnuplot(script, output);
  std::error_code ec;
  if (status != 0 || !fs::exists(png)) {
    fs::remove(png, ec);
    throw IoError(path, "gnuplot failed: " + output);
  }
  fs::rename(png, path, ec);
  if (ec) throw IoError(path, "cannot be renamed into place: " + ec.message());
}

}  // namespace

namespace {
namespace cs = chart_style;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}
std::string rgb(const std::string& color) { return "rgb '" + color + "'"; }

struct Range {
  double lo = 0.0, hi = 0.0;
};

// The axis range: the data's extent, padded so nothing lies on the frame. A flat extent (a
// rigid intruder's constant h) is centred in a range of its own size (10 % each side), a
// log range is widened by a factor, a linear one by 5 % (`pad`) or not at all (a time axis
// of curves, which should span the frame).
Range padded(double lo, double hi, bool log, bool pad) {
  if (!(lo <= hi)) lo = hi = log ? 1.0 : 0.0;
  if (log) {
    if (hi / lo < 1.0 + 1e-9) lo /= 2.0, hi *= 2.0;
    const double f = pad ? 1.3 : 1.02;
    return {lo / f, hi * f};
  }
  const double span = hi - lo;
  if (span <= 1e-12 * std::max(std::abs(lo), std::abs(hi)) || span == 0.0) {
    const double h = lo == 0.0 ? 1.0 : 0.1 * std::abs(lo);
    return {lo - h, hi + h};
  }
  const double p = pad ? 0.05 * span : 0.0;
  return {lo - p, hi + p};
}

bool on_axis(double v, bool log) { return std::isfinite(v) && (!log || v > 0); }

// The points of a series that its panel's axes can show, as datablock rows.
std::string rows_of(const XYSeries& s, bool log_x, bool log_y, long& points) {
  std::ostringstream b;
  b.precision(10);
  points = 0;
  const bool band = s.style == SeriesStyle::band;
  for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
    if (!on_axis(s.x[i], log_x) || !on_axis(s.y[i], log_y)) continue;
    if (band && (i >= s.y_high.size() || !on_axis(s.y_high[i], log_y))) continue;
    b << s.x[i] << ' ' << s.y[i];
    if (band) b << ' ' << s.y_high[i];
    b << '\n';
    ++points;
  }
  return b.str();
}

void key_line(std::ostringstream& g, KeyPlace k) {
  switch (k) {
    // Just right of the frame, in the right margin kept for it (right_margin).
    case KeyPlace::right:
      g << "set key at graph 1.025, graph 1 left top vertical Left reverse samplen 2.5 spacing 1.1 font ',9'\n";
      break;
    case KeyPlace::below:
      g << "set key outside below center horizontal Left reverse samplen 2.5 spacing 1.1 font ',9'\n";
      break;
    case KeyPlace::none: g << "unset key\n"; break;
  }
}

// The left margin (characters): room for a categorical axis's names.
int left_margin(const XYChart& c) {
  std::size_t longest = 0;
  for (const auto& cat : c.y_categories) longest = std::max(longest, cat.second.size());
  return std::max(11, static_cast<int>(longest) + 3);
}

// The right margin (characters) a panel needs for its key beside it or its colour bar.
int right_margin(const XYChart& c) {
  if (!c.color_scale.empty() &&
      std::any_of(c.series.begin(), c.series.end(), [](const XYSeries& s) { return s.order.has_value(); }))
    return 14;
  if (c.key != KeyPlace::right) return 3;
  std::size_t longest = 0;
  for (const auto& s : c.series) longest = std::max(longest, s.title.size());
  for (const auto& l : c.hlines) longest = std::max(longest, l.title.size());
  return longest == 0 ? 3 : static_cast<int>(0.85 * static_cast<double>(longest)) + 9;
}

// One panel of a figure: its datablocks were written as $p<panel>s<series>. `rmargin`: the
// right margin of its column, so that panels stacked in a column share their frame's width.
void panel_script(std::ostringstream& g, const XYChart& c, std::size_t p, const std::vector<long>& points, int width,
                  int lmargin, int rmargin, const std::string& path) {
  // The extent of what is drawn (series, reference lines, bands' finite edges).
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  bool markers = false;
  for (std::size_t s = 0; s < c.series.size(); ++s) {
    const auto& ser = c.series[s];
    markers |= ser.style == SeriesStyle::points || ser.style == SeriesStyle::linespoints;
    for (std::size_t i = 0; i < ser.x.size() && i < ser.y.size(); ++i) {
      if (!on_axis(ser.x[i], c.log_x) || !on_axis(ser.y[i], c.log_y)) continue;
      x0 = std::min(x0, ser.x[i]), x1 = std::max(x1, ser.x[i]);
      y0 = std::min(y0, ser.y[i]), y1 = std::max(y1, ser.y[i]);
      if (i < ser.y_high.size() && on_axis(ser.y_high[i], c.log_y))
        y0 = std::min(y0, ser.y_high[i]), y1 = std::max(y1, ser.y_high[i]);
    }
  }
  if (!(x0 <= x1) && !c.x_range) throw IoError(path, "no point to plot (every series is empty or off its log axis)");
  for (const auto& l : c.hlines)
    if (on_axis(l.y, c.log_y)) y0 = std::min(y0, l.y), y1 = std::max(y1, l.y);
  for (const auto& cat : c.y_categories) y0 = std::min(y0, cat.first - 0.6), y1 = std::max(y1, cat.first + 0.6);
  const Range xr = c.x_range ? Range{c.x_range->first, c.x_range->second} : padded(x0, x1, c.log_x, markers);
  const Range yr = c.y_range                ? Range{c.y_range->first, c.y_range->second}
                   : c.y_categories.empty() ? padded(y0, y1, c.log_y, true)
                                            : Range{y0, y1};

  g << "unset label\nunset object\nunset logscale\nunset colorbox\nunset cblabel\n"
    << "set title " << gp_string(c.title.empty() ? "" : cs::wrap(c.title, cs::title_chars(width))) << " font ',10'\n"
    << "set xlabel " << gp_string(c.x_label) << "\nset ylabel " << gp_string(c.y_label) << "\n"
    << "set grid xtics ytics mxtics mytics lc rgb '#d9d9d9' lw 0.6 dt 1\nset grid back\nset border lw 1\n";
  key_line(g, c.key);
  if (c.log_x) g << "set logscale x\n";
  if (c.log_y) g << "set logscale y\n";
  g << "set xrange [" << num(xr.lo) << ":" << num(xr.hi) << "]\nset yrange [" << num(yr.lo) << ":" << num(yr.hi)
    << "]\n";
  g << "set xtics " << cs::tics(xr.lo, xr.hi, c.log_x) << "\n";
  if (c.y_categories.empty()) {
    g << "set ytics " << cs::tics(yr.lo, yr.hi, c.log_y) << "\n";
  } else {
    g << "set ytics (";
    for (std::size_t i = 0; i < c.y_categories.size(); ++i)
      g << (i ? ", " : "") << gp_string(c.y_categories[i].second) << " " << num(c.y_categories[i].first);
    g << ")\n";
  }
  // Regime bands behind everything, each named inside itself at the left.
  int object = 1;
  for (const auto& b : c.hbands) {
    const double lo = std::max(b.low, yr.lo), hi = std::min(b.high, yr.hi);
    if (!(lo < hi)) continue;
    g << "set object " << object++ << " rect from graph 0, first " << num(lo) << " to graph 1, first " << num(hi)
      << " behind fillcolor " << rgb(b.rgb) << " fillstyle solid 1.0 noborder\n";
    // At the right, a third of the way up: clear of the lines at the band's edges and, in
    // diagrams whose markers start at the left, of those.
    const double at = c.log_y ? lo * std::pow(hi / lo, 1.0 / 3.0) : lo + (hi - lo) / 3.0;
    if (!b.label.empty())
      g << "set label " << gp_string(b.label) << " at graph 0.985, first " << num(at)
        << " right front font ',9' tc rgb '#404040'\n";
  }
  for (const auto& l : c.labels)
    g << "set label " << gp_string(l.text) << " at first " << num(l.x) << ", first " << num(l.y)
      << (l.centred         ? " center"
          : l.right_aligned ? " right"
                            : " left")
      << " front font ',9'\n";
  const bool ordered =
      std::any_of(c.series.begin(), c.series.end(), [](const XYSeries& s) { return s.order.has_value(); });
  if (ordered) {
    double c0 = INFINITY, c1 = -INFINITY;
    for (const auto& s : c.series)
      if (s.order && on_axis(*s.order, c.log_color_scale)) c0 = std::min(c0, *s.order), c1 = std::max(c1, *s.order);
    const Range cr = padded(c0, c1, c.log_color_scale, false);
    g << "set palette defined " << cs::ordered_palette()
      << "\nset colorbox vertical user origin graph 1.03, graph 0 size graph 0.03, graph 1\n"
      << (c.log_color_scale ? "set logscale cb\n" : "") << "set cbrange [" << num(cr.lo) << ":" << num(cr.hi) << "]\n"
      << "set cbtics " << cs::tics(cr.lo, cr.hi, c.log_color_scale) << "\nset cblabel " << gp_string(c.color_scale)
      << "\n";
  }
  g << "set lmargin " << lmargin << "\nset rmargin " << rmargin << "\n";
  g << "plot ";
  bool first = true;
  auto sep = [&] {
    if (!first) g << ", \\\n  ";
    first = false;
  };
  auto title = [&](const std::string& t) { return t.empty() ? std::string(" notitle") : " title " + gp_string(t); };
  int next_look = 0;
  for (std::size_t s = 0; s < c.series.size(); ++s) {
    const auto& ser = c.series[s];
    const bool band = ser.style == SeriesStyle::band;
    const cs::Look look = cs::series_look(
        static_cast<std::size_t>(ser.look >= 0 ? ser.look : (band && !ser.rgb.empty() ? 0 : next_look++)));
    const std::string color = ser.order ? "palette cb " + num(*ser.order) : rgb(ser.rgb.empty() ? look.color : ser.rgb);
    // Ordered series differ by colour alone (the scale): solid unless asked otherwise.
    const int base_dash = ser.order ? 1 : look.dash;
    const int dash = ser.dash > 0 ? ser.dash : ser.dashed ? (base_dash == 2 ? 3 : 2) : base_dash;
    const int pt = ser.point_type > 0 ? ser.point_type : look.point;
    sep();
    // A series with nothing on the axes keeps its key entry (a method that never succeeded).
    const std::string data =
        points[s] > 0 ? "$p" + std::to_string(p) + "s" + std::to_string(s) + " using 1:2" + (band ? ":3" : "") : "NaN";
    g << data << " with ";
    switch (ser.style) {
      case SeriesStyle::band:
        g << "filledcurves fillcolor " << color << " fillstyle transparent solid 0.6 noborder";
        break;
      case SeriesStyle::points: g << "points pt " << pt << " ps 1.3 lw 1.5 lc " << color; break;
      case SeriesStyle::linespoints:
        g << "linespoints pt " << pt << " ps 0.9 lw 1.5 dt " << dash << " lc " << color;
        break;
      case SeriesStyle::line: g << "lines lw 1.6 dt " << dash << " lc " << color; break;
    }
    g << title(ser.title);
  }
  // Reference lines as constant functions: they span the axis and appear in the key.
  for (std::size_t k = 0; k < c.hlines.size(); ++k) {
    const auto& l = c.hlines[k];
    if (!on_axis(l.y, c.log_y)) continue;
    const cs::Look look = cs::reference_look(k);
    sep();
    g << num(l.y) << " with lines lw 1.4 dt " << look.dash << " lc " << rgb(look.color) << title(l.title);
  }
  if (first) g << "NaN notitle";
  g << "\n";
}

std::string build_script(const Figure& f, const std::string& png, const std::string& path) {
  if (f.panels.empty()) throw IoError(path, "a chart needs a panel");
  const int columns = std::clamp(f.columns, 1, static_cast<int>(f.panels.size()));
  const int rows = static_cast<int>((f.panels.size() + columns - 1) / columns);
  const int width = columns * f.panel_width;
  const std::string title = cs::wrap(f.title, cs::title_chars(width));
  const int title_lines = title.empty() ? 0 : 1 + static_cast<int>(std::count(title.begin(), title.end(), '\n'));
  std::ostringstream g;
  g.precision(10);
  // Data inline (gnuplot datablocks): no temporary data files to clean up.
  std::vector<std::vector<long>> points(f.panels.size());
  for (std::size_t p = 0; p < f.panels.size(); ++p) {
    const auto& c = f.panels[p];
    for (std::size_t s = 0; s < c.series.size(); ++s) {
      long n = 0;
      const std::string block = rows_of(c.series[s], c.log_x, c.log_y, n);
      points[p].push_back(n);
      if (n > 0) g << "$p" << p << "s" << s << " << EOD\n" << block << "EOD\n";
    }
  }
  g << cs::terminal(width, rows * f.panel_height + 18 * title_lines + (title_lines ? 16 : 0)) << "set output "
    << gp_string(png) << "\n"
    << "set multiplot layout " << rows << "," << columns;
  if (!title.empty()) g << " title " << gp_string(title) << " font ',11'";
  g << "\n";
  // Margins per column, so that the panels of a column share their frame.
  std::vector<int> lmargins(static_cast<std::size_t>(columns), 11), rmargins(static_cast<std::size_t>(columns), 3);
  for (std::size_t p = 0; p < f.panels.size(); ++p) {
    const std::size_t col = p % static_cast<std::size_t>(columns);
    lmargins[col] = std::max(lmargins[col], left_margin(f.panels[p]));
    rmargins[col] = std::max(rmargins[col], right_margin(f.panels[p]));
  }
  for (std::size_t p = 0; p < f.panels.size(); ++p) {
    const std::size_t col = p % static_cast<std::size_t>(columns);
    panel_script(g, f.panels[p], p, points[p], f.panel_width, lmargins[col], rmargins[col], path);
  }
  g << "unset multiplot\n";
  return g.str();
}

}  // namespace

std::string figure_script(const Figure& figure, const std::string& png) { return build_script(figure, png, png); }

void plot_figure(const std::string& path, const Figure& figure) {
  check_writable(path);
  const std::string png = path + ".tmp." + std::to_string(::getpid()) + ".png";
  render_png(path, png, build_script(figure, png, path));
  if (const char* keep = std::getenv("LIQUEFY_PLOT_SCRIPT"); keep && *keep)
    write_atomically(path + ".gp", [&](std::ostream& os) { os << build_script(figure, path, path); });
}

void plot_xy(const std::string& path, const XYChart& chart) {
  Figure f{chart.title, {chart}};
  f.panels[0].title.clear();
  plot_figure(path, f);
}

Figure panels_figure(const std::string& title, const std::vector<double>& x, const std::string& x_label,
                     const std::vector<PlotPanel>& panels) {
  Figure f{title, {}, 1, 900, 300};
  for (const auto& p : panels) {
    XYChart c;
    c.x_label = x_label;
    c.y_label = p.y_label;
    c.key = p.key;
    for (std::size_t k = 0; k < p.curves.size(); ++k) {
      XYSeries s;
      s.title = p.curves[k].title;
      s.x = x;
      s.y = p.curves[k].y;
      s.look = static_cast<int>(k);
      s.dashed = k > 0;
      c.series.push_back(std::move(s));
    }
    f.panels.push_back(std::move(c));
  }
  return f;
}

void plot_panels(const std::string& path, const std::string& title, const std::vector<double>& x,
                 const std::string& x_label, const std::vector<PlotPanel>& panels) {
  plot_figure(path, panels_figure(title, x, x_label, panels));
}

Figure trajectory_figure(const sinking::SinkReport& r, const std::string& title) {
  std::vector<double> t = r.result.t, h = r.result.h, chi = r.chi;
  // A scene answered without integrating (rigid, dry) has its one state at t = 0: drawn as
  // a constant over a nominal second, so that the line shows (a single point draws nothing).
  const bool still = t.size() < 2 || !(t.back() > t.front());
  if (still && !t.empty()) t = {0.0, 1.0}, h = {h.front(), h.front()}, chi = {chi.front(), chi.front()};
  PlotPanel chi_panel{"chi (1)", KeyPlace::right, {{"chi(t), normalized emerged volume", chi}}};
  PlotPanel h_panel{"h (m)", KeyPlace::right, {{still ? "h = h0: no sinking" : "h(t), immersed depth", h}}};
  if (r.h_eq) h_panel.curves.push_back({"h_eq (isostatic)", std::vector<double>(t.size(), *r.h_eq)});
  return panels_figure(title, t, still ? "t (s): no motion, any span" : "t (s)", {chi_panel, h_panel});
}

void plot_trajectory(const std::string& path, const sinking::SinkReport& r, const std::string& title) {
  plot_figure(path, trajectory_figure(r, title));
}

std::string json_quote(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

JsonObject& JsonObject::add(const std::string& key, double x) {
  fields_.emplace_back(key, std::isfinite(x) ? fmt(x, 17) : "null");
  return *this;
}
JsonObject& JsonObject::add(const std::string& key, const std::optional<double>& x) {
  return x ? add(key, *x) : (fields_.emplace_back(key, "null"), *this);
}
JsonObject& JsonObject::add(const std::string& key, const std::string& s) {
  fields_.emplace_back(key, json_quote(s));
  return *this;
}
JsonObject& JsonObject::add(const std::string& key, bool b) {
  fields_.emplace_back(key, b ? "true" : "false");
  return *this;
}
JsonObject& JsonObject::add(const std::string& key, long n) {
  fields_.emplace_back(key, std::to_string(n));
  return *this;
}
JsonObject& JsonObject::add(const std::string& key, const std::vector<std::string>& list) {
  std::string v = "[";
  for (std::size_t i = 0; i < list.size(); ++i) v += (i ? "," : "") + json_quote(list[i]);
  fields_.emplace_back(key, v + "]");
  return *this;
}
JsonObject& JsonObject::add(const std::string& key, const std::vector<std::optional<double>>& list) {
  std::string v = "[";
  for (std::size_t i = 0; i < list.size(); ++i)
    v += (i ? "," : "") + (list[i] && std::isfinite(*list[i]) ? fmt(*list[i], 17) : std::string("null"));
  fields_.emplace_back(key, v + "]");
  return *this;
}
std::string JsonObject::str() const {
  std::string out = "{";
  for (std::size_t i = 0; i < fields_.size(); ++i)
    out += (i ? ", " : "") + json_quote(fields_[i].first) + ": " + fields_[i].second;
  return out + "}";
}

}  // namespace liquefy::io
