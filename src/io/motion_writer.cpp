// Writers of ground motions (motion_writer.hpp): AT2 and the corrected a, v, d CSV.
#include "liquefy/io/motion_writer.hpp"

#include <cstdio>
#include <ostream>

#include "liquefy/core/units.hpp"
#include "liquefy/io/output.hpp"

namespace liquefy::io {
namespace {

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

}  // namespace

void write_at2(std::ostream& out, const motion::GroundMotion& m, const std::vector<std::string>& title) {
  motion::validate(m);
  out << one_line(title.size() > 0 ? title[0] : "liquefy " LIQUEFY_VERSION " ground motion") << '\n';
  out << one_line(title.size() > 1 ? title[1] : "written by liquefy") << '\n';
  out << "ACCELERATION TIME SERIES IN UNITS OF G\n";
  char buf[64];
  std::snprintf(buf, sizeof buf, "NPTS= %7zu, DT= %.10g SEC\n", m.size(), m.dt);
  out << buf;
  for (std::size_t i = 0; i < m.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%17.9E", m.a[i] / standard_gravity);
    out << buf << ((i % 5 == 4 || i + 1 == m.size()) ? "\n" : "");
  }
}

void write_at2(const std::string& path, const motion::GroundMotion& m, const std::vector<std::string>& title) {
  motion::validate(m);
  write_atomically(path, [&](std::ostream& os) { write_at2(os, m, title); });
}

void write_motion_csv(const std::string& path, const motion::CorrectedMotion& c, const std::string& source) {
  write_atomically(path, [&](std::ostream& os) {
    os << "# liquefy " << LIQUEFY_VERSION << " motion\n";
    os << "# source: " << one_line(source) << "\n";
    os << "# baseline: linear-in-velocity (least-squares line of v removed), acceleration_offset_m_s2 = "
       << fmt(c.acceleration_offset, 17) << ", initial_velocity_m_s = " << fmt(c.initial_velocity, 17) << "\n";
    os << "# units: t_s time (s), a_m_s2 corrected acceleration (m/s^2), v_m_s velocity (m/s), d_m displacement (m)\n";
    os << "t_s,a_m_s2,v_m_s,d_m\n";
    const auto& m = c.motion;
    for (std::size_t i = 0; i < m.size(); ++i)
      os << fmt(m.time(i), 17) << ',' << fmt(m.a[i], 17) << ',' << fmt(c.v[i], 17) << ',' << fmt(c.d[i], 17) << '\n';
  });
}

}  // namespace liquefy::io
