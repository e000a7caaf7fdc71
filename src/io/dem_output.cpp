#include "liquefy/io/dem_output.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "liquefy/core/error.hpp"
#include "liquefy/core/hash.hpp"
#include "liquefy/io/output.hpp"

namespace liquefy::io {
namespace fs = std::filesystem;

void write_dem_csv(const std::string& path, const std::vector<dem::DemRow>& rows,
                   const std::vector<std::string>& header) {
  write_atomically(path, [&](std::ostream& os) {
    os << "# liquefy " << LIQUEFY_VERSION << " dem trajectory of the intruder\n";
    for (const auto& h : header) os << "# " << h << "\n";
    os << "# units: t_s time since shaking started (s); x_m, y_m intruder centre (m); h_m immersed depth of its lowest "
          "point below the bed surface beside it (m, downward; the surface: mean highest grain centre in columns "
          "2 r_mean wide from 1 to 3 intruder radii either side of its centre); chi normalized emerged volume, from "
          "h_m (1); vx_m_s, vy_m_s velocity (m/s); ax_m_s2, ay_m_s2 acceleration, velocity differenced over the stated "
          "window (m/s^2); box_x_m lateral walls' displacement (m); h_level_m the depth of the lowest point below the "
          "fixed water level (m, downward)\n";
    os << "t_s,x_m,y_m,h_m,chi,vx_m_s,vy_m_s,ax_m_s2,ay_m_s2,box_x_m,h_level_m\n";
    for (const auto& r : rows)
      os << r.t << ',' << r.x << ',' << r.y << ',' << r.h << ',' << r.chi << ',' << r.vx << ',' << r.vy << ',' << r.ax
         << ',' << r.ay << ',' << r.box_x << ',' << r.h_level << '\n';
  });
}

void write_vtk_frame(const std::string& dir, int index, const dem::Engine& engine, double wall_height) {
  char name[32];
  std::snprintf(name, sizeof name, "%05d.vtk", index);
  const auto& p = engine.particles();
  const auto contacts = engine.contact_counts();
  write_atomically((fs::path(dir) / ("grains_" + std::string(name))).string(), [&](std::ostream& os) {
    os.precision(9);
    os << "# vtk DataFile Version 3.0\nliquefy grains t = " << engine.time()
       << " s (SI units)\nASCII\nDATASET POLYDATA\n";
    os << "POINTS " << p.size() << " double\n";
    for (std::size_t i = 0; i < p.size(); ++i) os << p.x[i] << ' ' << p.y[i] << " 0\n";
    os << "VERTICES " << p.size() << ' ' << 2 * p.size() << "\n";
    for (std::size_t i = 0; i < p.size(); ++i) os << "1 " << i << '\n';
    os << "POINT_DATA " << p.size() << "\nSCALARS radius_m double 1\nLOOKUP_TABLE default\n";
    for (double r : p.r) os << r << '\n';
    os << "VECTORS velocity_m_s double\n";
    for (std::size_t i = 0; i < p.size(); ++i) os << p.vx[i] << ' ' << p.vy[i] << " 0\n";
    os << "SCALARS omega_rad_s double 1\nLOOKUP_TABLE default\n";
    for (double w : p.w) os << w << '\n';
    os << "SCALARS contacts int 1\nLOOKUP_TABLE default\n";
    for (int c : contacts) os << c << '\n';
  });
  write_atomically((fs::path(dir) / ("walls_" + std::string(name))).string(), [&](std::ostream& os) {
    const double off = engine.wall_offset(), w = engine.config().box.width;
    os << "# vtk DataFile Version 3.0\nliquefy walls t = " << engine.time()
       << " s (SI units)\nASCII\nDATASET POLYDATA\n";
    os << "POINTS 4 double\n"
       << off << ' ' << wall_height << " 0\n"
       << off << " 0 0\n"
       << w + off << " 0 0\n"
       << w + off << ' ' << wall_height << " 0\n";
    os << "LINES 1 5\n4 0 1 2 3\n";
  });
}

std::string default_cache_dir() {
  if (const char* c = std::getenv("LIQUEFY_CACHE"); c && *c) return c;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return (fs::path(x) / "liquefy").string();
  if (const char* h = std::getenv("HOME"); h && *h) return (fs::path(h) / ".cache" / "liquefy").string();
  return (fs::temp_directory_path() / "liquefy-cache").string();
}

std::string bed_cache_path(const std::string& dir, const dem::DemScene& scene) {
  return (fs::path(dir) / ("bed-" + hex16(scene.bed_key()) + ".bin")).string();
}

std::optional<dem::Bed> load_cached_bed(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  try {
    return dem::load_bed(in);
  } catch (const std::exception&) {
    return std::nullopt;  // a stale or foreign file: pack anew and overwrite it
  }
}

void save_cached_bed(const std::string& path, const dem::Bed& bed) {
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  write_atomically(path, [&](std::ostream& os) { dem::save_bed(os, bed); });
}

void save_checkpoint(const std::string& path, const dem::DemRun& run) {
  write_atomically(path, [&](std::ostream& os) { run.save(os); });
}

std::optional<dem::DemRun> load_checkpoint(const std::string& path, const dem::DemScene& scene,
                                           const dem::ShakeSpec& shake, int threads) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  try {
    return dem::DemRun::restore(scene, shake, threads, in);
  } catch (const std::exception& e) {
    throw IoError(path, std::string("cannot resume from it: ") + e.what() + " (remove it to start afresh)");
  }
}

}  // namespace liquefy::io
