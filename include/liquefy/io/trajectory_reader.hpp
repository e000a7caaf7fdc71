// Reading trajectory CSVs (DESIGN.md section 3): a `#` header, a column line, rows of numbers.
// Required columns t_s, h_m, chi; ay_m_s2 when present. Any defect (missing column, a
// non-number, NaN, time not strictly increasing, a short row) is a ConfigError naming the
// file, the line and the column.
#pragma once

#include <iosfwd>
#include <string>

#include "liquefy/analysis/trajectory.hpp"

namespace liquefy::io {

analysis::Trajectory read_trajectory_csv(const std::string& path);
// The same from a stream; `source` names it in messages.
analysis::Trajectory parse_trajectory_csv(std::istream& in, const std::string& source);

}  // namespace liquefy::io
