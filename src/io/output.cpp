#include "liquefy/io/output.hpp"

#include <unistd.h>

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

void plot_trajectory(const std::string& path, const sinking::SinkReport& r, const std::string& title) {
  // Data and script go to temporary files; the PNG itself is written atomically by
  // letting gnuplot draw into a temporary name that we rename.
  check_writable(path);
  const std::string base = path + ".tmp." + std::to_string(::getpid());
  const std::string data = base + ".dat", script = base + ".gp", png = base + ".png";
  {
    std::ofstream d(data);
    d.precision(12);
    for (std::size_t i = 0; i < r.result.t.size(); ++i)
      d << r.result.t[i] << ' ' << r.result.h[i] << ' ' << r.chi[i] << '\n';
  }
  {
    std::ofstream g(script);
    // A gnuplot double-quoted string: no quotes or backslashes of its own, "\n" for newlines.
    auto esc = [](const std::string& s) {
      std::string out;
      for (char c : s) {
        if (c == '\n') out += "\\n";
        else if (c == '"' || c == '\\') out += '\'';
        else out += c;
      }
      return out;
    };
    g << "set terminal pngcairo noenhanced size 900,700 font 'sans,10'\n"
      << "set output \"" << esc(png) << "\"\n"
      << "set multiplot layout 2,1 title \"" << esc(title) << "\"\n"
      << "set key top right\n"
      << "set grid\nset xlabel 't (s)'\n"
      << "set ylabel 'chi (1)'\nset yrange [*:*]\n"
      << "plot \"" << esc(data) << "\" using 1:3 with lines lw 2 title 'chi(t), normalized emerged volume'\n";
    g << "set ylabel 'h (m)'\nset key bottom right\n"
      << "plot \"" << esc(data) << "\" using 1:2 with lines lw 2 title 'h(t), immersed depth'"
      << (r.h_eq ? ", " + fmt(*r.h_eq, 12) + " with lines dt 2 title 'h_eq (isostatic)'" : std::string()) << "\n"
      << "unset multiplot\n";
  }
  const std::string cmd = "gnuplot \"" + script + "\" 2>&1";
  std::string output;
  int status = -1;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof buf, p)) output += buf;
    status = ::pclose(p);
  }
  std::error_code ec;
  fs::remove(data, ec);
  fs::remove(script, ec);
  if (status != 0 || !fs::exists(png)) {
    fs::remove(png, ec);
    throw IoError(path, "gnuplot failed (is gnuplot-nox installed?): " + output);
  }
  fs::rename(png, path, ec);
  if (ec) throw IoError(path, "cannot be renamed into place: " + ec.message());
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
