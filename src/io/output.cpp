#include "liquefy/io/output.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "liquefy/core/error.hpp"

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
    os << "# regime: " << physics::regime_names.name(r.regime) << ", model: "
       << (r.choice.model ? sinking::model_names.name(*r.choice.model) : "none")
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
    if (c == '\n') out += "\\n";
    else if (c == '"' || c == '\\') out += '\'';
    else out += c;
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

void plot_panels(const std::string& path, const std::string& title, const std::vector<double>& x,
                 const std::string& x_label, const std::vector<PlotPanel>& panels) {
  check_writable(path);
  std::ostringstream g;
  g.precision(10);
  // Data inline (gnuplot datablocks): no temporary data files to clean up.
  g << "$data << EOD\n";
  for (std::size_t i = 0; i < x.size(); ++i) {
    g << x[i];
    for (const auto& p : panels)
      for (const auto& c : p.curves) g << ' ' << (i < c.y.size() ? c.y[i] : 0.0);
    g << '\n';
  }
  g << "EOD\n";
  const std::string png = path + ".tmp." + std::to_string(::getpid()) + ".png";
  g << "set terminal pngcairo noenhanced size 900," << 250 + 230 * panels.size() << " font 'sans,10'\n"
    << "set output " << gp_string(png) << "\n"
    << "set multiplot layout " << panels.size() << ",1 title " << gp_string(title) << "\n"
    << "set grid\nset xlabel " << gp_string(x_label) << "\n";
  int column = 2;
  for (const auto& p : panels) {
    g << "set ylabel " << gp_string(p.y_label) << "\nset key " << p.key << "\nplot ";
    for (std::size_t c = 0; c < p.curves.size(); ++c)
      g << (c ? ", " : "") << "$data using 1:" << column++ << " with lines lw " << (c ? 1 : 2)
        << (c ? " dt 2" : "") << " title " << gp_string(p.curves[c].title);
    g << "\n";
  }
  g << "unset multiplot\n";
  render_png(path, png, g.str());
}

void plot_xy(const std::string& path, const XYChart& c) {
  check_writable(path);
  const auto shown = [&](double x, double y) {
    return std::isfinite(x) && std::isfinite(y) && (!c.log_x || x > 0) && (!c.log_y || y > 0);
  };
  std::ostringstream g;
  g.precision(10);
  // One datablock per series with data: series need not share x.
  std::vector<std::size_t> drawn;
  for (std::size_t s = 0; s < c.series.size(); ++s) {
    const auto& ser = c.series[s];
    std::ostringstream block;
    block.precision(10);
    long points = 0;
    for (std::size_t i = 0; i < ser.x.size() && i < ser.y.size(); ++i)
      if (shown(ser.x[i], ser.y[i])) block << ser.x[i] << ' ' << ser.y[i] << '\n', ++points;
    if (points == 0) continue;
    g << "$s" << s << " << EOD\n" << block.str() << "EOD\n";
    drawn.push_back(s);
  }
  if (drawn.empty()) throw IoError(path, "no point to plot (every series is empty or off its log axis)");
  const std::string png = path + ".tmp." + std::to_string(::getpid()) + ".png";
  g << "set terminal pngcairo noenhanced size 900,650 font 'sans,10'\n"
    << "set output " << gp_string(png) << "\n"
    << "set title " << gp_string(c.title) << "\nset grid\nset key " << c.key << "\n"
    << "set xlabel " << gp_string(c.x_label) << "\nset ylabel " << gp_string(c.y_label) << "\n"
    << (c.log_x ? "set logscale x\n" : "") << (c.log_y ? "set logscale y\n" : "");
  // Markers on the frame's edge (or all at one x, as a sweep at one frequency) stay visible.
  if (std::any_of(c.series.begin(), c.series.end(), [](const XYSeries& s) { return s.style == SeriesStyle::points; }))
    g << "set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n";
  g << "plot ";
  bool first = true;
  for (std::size_t s : drawn) {
    const auto& ser = c.series[s];
    g << (first ? "" : ", ") << "$s" << s << " using 1:2 with "
      << (ser.style == SeriesStyle::points        ? "points pt " + std::to_string(ser.point_type) + " ps 1.5 lw 2"
          : ser.style == SeriesStyle::linespoints ? "linespoints pt " + std::to_string(ser.point_type) + " ps 0.8 lw 1.5"
                                                  : std::string("lines lw 1.5"))
      << (ser.color > 0 ? " lc " + std::to_string(ser.color) : std::string()) << (ser.dashed ? " dt 2" : "")
      << " title " << gp_string(ser.title);
    first = false;
  }
  // Reference lines as constant functions: they span the axis and appear in the key.
  for (const auto& l : c.hlines)
    if (std::isfinite(l.y) && (!c.log_y || l.y > 0))
      g << ", " << fmt(l.y, 10) << " with lines lw 1 dt 2 title " << gp_string(l.title);
  g << "\n";
  render_png(path, png, g.str());
}

void plot_trajectory(const std::string& path, const sinking::SinkReport& r, const std::string& title) {
  PlotPanel chi{"chi (1)", "top right", {{"chi(t), normalized emerged volume", r.chi}}};
  PlotPanel h{"h (m)", "bottom right", {{"h(t), immersed depth", r.result.h}}};
  if (r.h_eq) h.curves.push_back({"h_eq (isostatic)", std::vector<double>(r.result.t.size(), *r.h_eq)});
  plot_panels(path, title, r.result.t, "t (s)", {chi, h});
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
