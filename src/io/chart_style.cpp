#include "liquefy/io/chart_style.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace liquefy::io::chart_style {

const std::vector<std::string>& palette() {
  // Okabe-Ito's eight (blue, vermillion, bluish green, reddish purple, orange, sky blue,
  // black, yellow darkened to olive so it shows on white), then four of Tol's muted set
  // that stay apart from them (wine, indigo, teal, brown).
  static const std::vector<std::string> colors{"#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00", "#56b4e9",
                                               "#000000", "#999933", "#882255", "#332288", "#44aa99", "#8c564b"};
  return colors;
}

Look series_look(std::size_t i) {
  static const int points[] = {7, 5, 9, 11, 13, 15,
                               6, 4, 8, 10, 12, 14};  // filled circle, square, triangles, diamond, pentagon, open forms
  static const int dashes[] = {1, 2, 4, 5};
  return {palette()[i % palette_size], dashes[(i / palette_size) % 4], points[i % 12]};
}

Look reference_look(std::size_t i) {
  static const char* colors[] = {"#000000", "#b2182b", "#2166ac", "#1b7837", "#762a83"};
  static const int dashes[] = {2, 4, 5, 3, 2};
  return {colors[i % 5], dashes[i % 5], 1};
}

std::string ordered_palette() { return "(0 '#440154', 1 '#3b528b', 2 '#21918c', 3 '#5ec962', 4 '#a8d520')"; }

std::string eng(double x) {
  if (x == 0.0 || !std::isfinite(x)) return "0";
  const double a = std::abs(x);
  char buf[40];
  if (a >= 0.01 && a < 1e4) {
    std::snprintf(buf, sizeof buf, "%.4g", x);
    return buf;
  }
  int e3 = 3 * static_cast<int>(std::floor(std::log10(a) / 3.0));
  double m = x / std::pow(10.0, e3);
  // Rounding to 3 digits can carry the mantissa to 1000 (999.7e-6 -> 1e-3).
  std::snprintf(buf, sizeof buf, "%.3g", m);
  if (std::abs(std::atof(buf)) >= 1000.0) e3 += 3, m /= 1000.0, std::snprintf(buf, sizeof buf, "%.3g", m);
  return std::string(buf) + "e" + std::to_string(e3);
}

namespace {
std::string tic(const std::string& label, double v, int level) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return "\"" + label + "\" " + buf + (level ? " 1" : "");
}
}  // namespace

std::string tics(double lo, double hi, bool log) {
  std::vector<std::string> out;
  if (log) {
    const int d0 = static_cast<int>(std::ceil(std::log10(lo) - 1e-9)),
              d1 = static_cast<int>(std::floor(std::log10(hi) + 1e-9));
    const int decades = d1 - d0 + 1;
    const int stride = decades > 16 ? 4 : decades > 10 ? 3 : decades > 7 ? 2 : 1;
    // Labelled decades, and 2 and 5 between them when the axis spans under two decades.
    for (int d = static_cast<int>(std::floor(std::log10(lo))); d <= d1 + 1; ++d)
      for (int k = 1; k <= 9; ++k) {
        const double v = k * std::pow(10.0, d);
        if (v < lo * (1 - 1e-9) || v > hi * (1 + 1e-9)) continue;
        const bool major = k == 1 && ((d - d0) % stride + stride) % stride == 0;
        const bool mid = decades < 2 && (k == 2 || k == 5);
        if (major || mid)
          out.push_back(tic(eng(v), v, 0));
        else if (decades <= 8)
          out.push_back(tic("", v, 1));
      }
  } else {
    const double raw = (hi - lo) / 6.0;
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    const double step = raw / p < 1.5 ? p : raw / p < 3.5 ? 2 * p : raw / p < 7.5 ? 5 * p : 10 * p;
    std::vector<double> values;
    for (long k = static_cast<long>(std::ceil(lo / step - 1e-9)); k * step <= hi + 1e-9 * step; ++k)
      values.push_back(std::abs(k * step) < 1e-9 * step ? 0.0 : k * step);
    // One notation along the axis: plain when its largest tic reads plainly (0, 0.005, 0.01),
    // else every tic in the engineering exponent of the largest (0, 5e-6, 10e-6, 15e-6).
    double top = 0.0;
    for (double v : values) top = std::max(top, std::abs(v));
    const bool plain = top == 0.0 || (top >= 0.01 && top < 1e4);
    const int e3 = plain ? 0 : 3 * static_cast<int>(std::floor(std::log10(top) / 3.0 + 1e-9));
    for (double v : values) {
      char buf[40];
      if (plain || v == 0.0)
        std::snprintf(buf, sizeof buf, "%.4g", v);
      else
        std::snprintf(buf, sizeof buf, "%.3ge%d", v / std::pow(10.0, e3), e3);
      out.push_back(tic(buf, v, 0));
    }
  }
  std::string s = "(";
  for (std::size_t i = 0; i < out.size(); ++i) s += (i ? ", " : "") + out[i];
  return s + ")";
}

std::string wrap(const std::string& text, std::size_t width) {
  std::string out, line;
  std::istringstream lines(text);
  for (std::string para; std::getline(lines, para);) {
    std::istringstream words(para);
    line.clear();
    for (std::string w; words >> w;) {
      if (!line.empty() && line.size() + 1 + w.size() > width) out += line + "\n", line.clear();
      line += (line.empty() ? "" : " ") + w;
    }
    out += line + "\n";
  }
  if (!out.empty()) out.pop_back();
  return out;
}

std::size_t title_chars(int pixels) { return static_cast<std::size_t>(std::max(20.0, (pixels - 40) / 7.5)); }

std::string terminal(int width_px, int height_px) {
  return "set encoding utf8\nset terminal pngcairo noenhanced size " + std::to_string(width_px) + "," +
         std::to_string(height_px) + " font 'sans,10' linewidth 1.2\n";
}

}  // namespace liquefy::io::chart_style
