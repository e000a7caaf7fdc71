// Writing ground motions: the PEER AT2 format (read back by io/motion_reader, so records
// made by liquefy round-trip) and the CSV of a baseline-corrected motion's a, v and d.
// Both are written atomically (io/output.hpp: temporary + rename).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "liquefy/motion/baseline.hpp"
#include "liquefy/motion/ground_motion.hpp"

namespace liquefy::io {

// AT2: `title` gives header lines 1 and 2 (missing ones are written as "liquefy ...", line
// breaks inside become blanks), line 3 `ACCELERATION TIME SERIES IN UNITS OF G`, line 4
// `NPTS=  N, DT= X SEC`, then the values in g, 5 to a line, with 10 significant digits
// (%.9E): a read-back value differs by at most 5e-10 relative. The record's t0 is not kept
// (AT2 starts at 0).
void write_at2(std::ostream& out, const motion::GroundMotion& m, const std::vector<std::string>& title);
void write_at2(const std::string& path, const motion::GroundMotion& m, const std::vector<std::string>& title);

// `# liquefy VERSION motion` header lines (the source, the correction), then
// t_s,a_m_s2,v_m_s,d_m of the corrected motion (a_m_s2 the corrected acceleration, whose
// exact integrals v and d are), 17 significant digits.
void write_motion_csv(const std::string& path, const motion::CorrectedMotion& c, const std::string& source);

}  // namespace liquefy::io
