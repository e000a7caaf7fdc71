#include "liquefy/io/output.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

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
  if (target.has_parent_path() && !fs::is_directory(target.parent_path()))
    throw IoError(path, "directory " + target.parent_path().string() + " does not exist");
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
    fill(out);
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
  std::string output;
  const int status = run_gnuplot(g.str(), output);
  std::error_code ec;
  if (status != 0 || !fs::exists(png)) {
    fs::remove(png, ec);
    throw IoError(path, "gnuplot failed: " + output);
  }
  fs::rename(png, path, ec);
  if (ec) throw IoError(path, "cannot be renamed into place: " + ec.message());
}

void plot_log_log(const std::string& path, const std::string& title, const std::string& x_label,
                  const std::string& y_label, const std::vector<XySeries>& series) {
  check_writable(path);
  std::ostringstream g;
  g.precision(10);
  // One datablock per series: series have their own x values.
  for (std::size_t i = 0; i < series.size(); ++i) {
    g << "$s" << i << " << EOD\n";
    for (std::size_t k = 0; k < series[i].x.size(); ++k) g << series[i].x[k] << ' ' << series[i].y[k] << '\n';
    g << "EOD\n";
  }
  const std::string png = path + ".tmp." + std::to_string(::getpid()) + ".png";
  g << "set terminal pngcairo noenhanced size 1000,700 font 'sans,10'\n"
    << "set output " << gp_string(png) << "\n"
    << "set title " << gp_string(title) << "\nset grid\nset logscale xy\nset format xy '%.0e'\n"
    << "set xlabel " << gp_string(x_label) << "\nset ylabel " << gp_string(y_label) << "\n"
    << "set key outside right top\nplot ";
  bool first = true;
  for (std::size_t i = 0; i < series.size(); ++i) {
    if (series[i].x.empty()) continue;
    g << (first ? "" : ", ") << "$s" << i << " using 1:2 "
      << (series[i].failed ? "with points pt 2 ps 2 lw 2" : "with linespoints pt 7 ps 0.8") << " title "
      << gp_string(series[i].title);
    first = false;
  }
  if (first) g << "1/0 notitle";  // nothing to draw: an empty chart, still a PNG
  g << "\n";
  std::string output;
  const int status = run_gnuplot(g.str(), output);
  std::error_code ec;
  if (status != 0 || !fs::exists(png)) {
    fs::remove(png, ec);
    throw IoError(path, "gnuplot failed: " + output);
  }
  fs::rename(png, path, ec);
  if (ec) throw IoError(path, "cannot be renamed into place: " + ec.message());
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
std::string JsonObject::str() const {
  std::string out = "{";
  for (std::size_t i = 0; i < fields_.size(); ++i)
    out += (i ? ", " : "") + json_quote(fields_[i].first) + ": " + fields_[i].second;
  return out + "}";
}

}  // namespace liquefy::io
