// The one chart style of liquefy: every gnuplot chart takes its colours, dash types, point
// shapes, tick labels, title wrapping and canvas from here, so that charts read alike and a
// change of style is made once. Pure functions of their arguments (no gnuplot is run here).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace liquefy::io::chart_style {

// How the i-th series of a panel is drawn: a colour from a palette of 12 that stay apart on
// white (and for common colour-vision deficiencies as far as 12 can), then for the next 12
// the same colours dashed, and so on; each series also has its own point shape. So up to 48
// series differ by colour or dash, and marked series by shape too.
struct Look {
  std::string color;  // "#rrggbb"
  int dash = 1;       // gnuplot dt: 1 solid, 2 dashed, 3 dotted, 4 dash-dot, 5 dash-dot-dot
  int point = 7;      // gnuplot pt
};
inline constexpr std::size_t palette_size = 12;
Look series_look(std::size_t i);
const std::vector<std::string>& palette();

// Reference lines (boundaries, thresholds) draw from their own looks: black and dark
// colours in dash types, so they never take a series' colour.
Look reference_look(std::size_t i);

// Fills of the three regimes (rigid, H.L., G.E.L.) in regime maps and phase diagrams: light,
// so markers and lines stay readable on them.
inline constexpr const char* rigid_fill = "#c9d6e3";
inline constexpr const char* hl_fill = "#fbe3a6";
inline constexpr const char* gel_fill = "#f3b9b1";

// The ordered colour scale (series ordered by a value, e.g. the master curve by PGV): a
// perceptually ordered dark-blue .. green ramp (viridis without its pale yellow end), as a
// gnuplot `set palette defined` argument list.
std::string ordered_palette();

// A tick label in engineering notation: plain between 0.01 and 1e4 ("0.05", "250"), else a
// mantissa with an exponent that is a multiple of 3 ("25e-6", "1e-9", "120e3"). At most 3
// significant digits; exact zero is "0".
std::string eng(double x);

// Explicit gnuplot tics for an axis over [lo, hi] ("(\"1e-6\" 1e-06, ...)", plus unlabelled
// minor tics on a log axis): decades on a log axis (every 2nd or 3rd when there are many,
// with 2 and 5 when less than two decades show), steps of 1, 2 or 5 x 10^k on a linear one.
// Labels in engineering notation. lo < hi, both > 0 on a log axis.
std::string tics(double lo, double hi, bool log);

// `text` wrapped at spaces to lines of at most `width` characters (existing newlines kept).
// A word longer than `width` (a scene path) stands whole on its own line, never cut.
std::string wrap(const std::string& text, std::size_t width);

// Characters of the title font that fit across `pixels` (sans 11 pt: about 7.5 px each).
std::size_t title_chars(int pixels);

// The canvas: terminal, font, encoding.
std::string terminal(int width_px, int height_px);

}  // namespace liquefy::io::chart_style
