// Reading ground-motion records into motion::GroundMotion (m/s^2), one owner for each format:
//  - PEER NGA .AT2: 4 header lines, the 4th `NPTS=  16396, DT=   0.005 SEC` or the older
//    `3930 0.00500 NPTS, DT`; then NPTS values in g, any number to a line;
//  - CSV: `#` comment lines, a column line with t_s and exactly one of a_m_s2, a_g, a_cm_s2
//    (other columns are ignored, so `liquefy motion --out` reads back), rows of numbers with
//    time increasing strictly. Even sampling is used as is; an uneven time column is resampled
//    (linear interpolation of a at t0 + k dt, dt the median interval; peaks between the new
//    samples can shrink, so the report says so) or, with resample = false, refused;
//  - two-column text: lines `t a` (blanks or a comma between), `#` comments; dt stated by the
//    caller or by a `# dt = 0.01` comment, and the time column must follow it evenly; units
//    from the caller or a `# units = g` comment, else m/s^2.
// The format is detected from the content when not given. A UTF-8 byte-order mark and CRLF
// line ends are accepted. Every defect (a header that lies about NPTS, a non-number, NaN, an
// uneven time column where even is required, an empty file) is a ConfigError naming
// file:line, the key and what was expected; so is a file that cannot be opened (as for scenes).
#pragma once

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "liquefy/core/names.hpp"
#include "liquefy/motion/ground_motion.hpp"

namespace liquefy::io {

enum class MotionFormat { at2, csv, two_column };
inline constexpr auto motion_format_names =
    make_names(std::pair{MotionFormat::at2, "at2"}, std::pair{MotionFormat::csv, "csv"},
               std::pair{MotionFormat::two_column, "two-column"});

// m/s^2 per unit of "g" (9.81), "m/s^2" (1), "cm/s^2" or "gal" (0.01); nullopt for another name.
std::optional<double> acceleration_unit(const std::string& name);
inline constexpr const char* acceleration_unit_choices = "g | m/s^2 | cm/s^2 | gal";

struct MotionReadOptions {
  std::optional<MotionFormat>
      format;                // absent: detected (NPTS in the first 4 lines: at2; a t_s column: csv; else two-column)
  std::optional<double> dt;  // s, two-column only: the sample interval (else its `# dt =` comment)
  std::optional<std::string> units;  // two-column: the values' units; a format that states its own refuses another
  bool resample = true;              // csv: resample an uneven time column (false: refuse it)
};

struct LoadedMotion {
  motion::GroundMotion motion;  // m/s^2, t0 = the file's first time (0 for AT2)
  MotionFormat format = MotionFormat::at2;
  std::string units;                     // the units the file's values were in
  std::string source;                    // the path, for reports
  std::vector<std::string> header;       // AT2: header lines 1-3; csv, two-column: the comment lines
  std::optional<std::string> resampled;  // csv: how an uneven time column was resampled
};

LoadedMotion read_motion(const std::string& path, const MotionReadOptions& options = {});
// The same from a stream; `source` names it in messages.
LoadedMotion parse_motion(std::istream& in, const std::string& source, const MotionReadOptions& options = {});

}  // namespace liquefy::io
