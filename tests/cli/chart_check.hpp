// Checks on a rendered chart: the PNG decoded (zlib) and measured, and the gnuplot script
// written beside it (LIQUEFY_PLOT_SCRIPT=1 gives PNG.gp) read for the series it names.
#pragma once

#include <zlib.h>

#include <cstdint>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace liquefy::test {

struct PngStats {
  unsigned width = 0, height = 0;
  double ink = 0.0;         // share of pixels that differ from the top-left (background) one
  std::size_t colours = 0;  // distinct colours, counted up to 4096
  std::string error;        // empty: decoded
};

// Decodes an 8-bit RGB or RGBA, non-interlaced PNG (what gnuplot's pngcairo writes).
inline PngStats png_stats(const std::string& path) {
  PngStats st;
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < 8 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) return st.error = "not a PNG", st;
  auto be32 = [&](std::size_t at) {
    return (std::uint32_t(std::uint8_t(bytes[at])) << 24) | (std::uint32_t(std::uint8_t(bytes[at + 1])) << 16) |
           (std::uint32_t(std::uint8_t(bytes[at + 2])) << 8) | std::uint32_t(std::uint8_t(bytes[at + 3]));
  };
  std::string idat;
  int depth = 0, type = 0, interlace = 0;
  for (std::size_t at = 8; at + 8 <= bytes.size();) {
    const std::uint32_t len = be32(at);
    const std::string kind = bytes.substr(at + 4, 4);
    if (at + 12 + len > bytes.size()) return st.error = "truncated chunk " + kind, st;
    if (kind == "IHDR") {
      st.width = be32(at + 8), st.height = be32(at + 12);
      depth = std::uint8_t(bytes[at + 16]), type = std::uint8_t(bytes[at + 17]),
      interlace = std::uint8_t(bytes[at + 20]);
    } else if (kind == "IDAT") {
      idat += bytes.substr(at + 8, len);
    }
    at += 12 + len;
  }
  if (depth != 8 || (type != 2 && type != 6) || interlace != 0)
    return st.error = "not 8-bit RGB(A), non-interlaced", st;
  const std::size_t bpp = type == 6 ? 4 : 3, stride = st.width * bpp;
  std::vector<unsigned char> raw((stride + 1) * st.height);
  uLongf raw_len = raw.size();
  if (uncompress(raw.data(), &raw_len, reinterpret_cast<const Bytef*>(idat.data()), idat.size()) != Z_OK ||
      raw_len != raw.size())
    return st.error = "IDAT does not inflate to the image", st;
  std::vector<unsigned char> img(stride * st.height), prev(stride, 0);
  for (unsigned y = 0; y < st.height; ++y) {
    const unsigned char f = raw[y * (stride + 1)];
    const unsigned char* src = &raw[y * (stride + 1) + 1];
    unsigned char* row = &img[y * stride];
    for (std::size_t x = 0; x < stride; ++x) {
      const int a = x >= bpp ? row[x - bpp] : 0, b = prev[x], c = x >= bpp ? prev[x - bpp] : 0;
      int pred = 0;
      if (f == 1)
        pred = a;
      else if (f == 2)
        pred = b;
      else if (f == 3)
        pred = (a + b) / 2;
      else if (f == 4) {
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        pred = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      row[x] = static_cast<unsigned char>(src[x] + pred);
    }
    std::copy(row, row + stride, prev.begin());
  }
  std::set<std::uint32_t> seen;
  std::size_t inked = 0;
  auto pixel = [&](std::size_t i) {
    return (std::uint32_t(img[i * bpp]) << 16) | (std::uint32_t(img[i * bpp + 1]) << 8) | img[i * bpp + 2];
  };
  const std::uint32_t background = pixel(0);
  const std::size_t n = std::size_t(st.width) * st.height;
  for (std::size_t i = 0; i < n; ++i) {
    const auto p = pixel(i);
    inked += p != background;
    if (seen.size() < 4096) seen.insert(p);
  }
  st.ink = double(inked) / double(n);
  st.colours = seen.size();
  return st;
}

// The titles of each plot command of a gnuplot script (one command per panel), in order.
inline std::vector<std::vector<std::string>> panel_titles(const std::string& script) {
  std::vector<std::vector<std::string>> panels;
  std::istringstream in(script);
  bool in_plot = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("plot ", 0) == 0) panels.emplace_back(), in_plot = true;
    if (!in_plot) continue;
    for (std::size_t at = line.find(" title \""); at != std::string::npos; at = line.find(" title \"", at + 1)) {
      const std::size_t from = at + 8, to = line.find('"', from);
      panels.back().push_back(line.substr(from, to - from));
    }
    if (line.empty() || line.back() != '\\') in_plot = false;
  }
  return panels;
}

// How often each title occurs within one panel, the most of all panels: 1 when every panel
// names each of its series once.
inline int most_repeated_title(const std::string& script) {
  int most = 0;
  for (const auto& p : panel_titles(script)) {
    std::map<std::string, int> count;
    for (const auto& t : p) most = std::max(most, ++count[t]);
  }
  return most;
}

// Whether some panel has a series titled `title` (or, with `prefix`, starting with it).
inline bool names_series(const std::string& script, const std::string& title, bool prefix = false) {
  for (const auto& p : panel_titles(script))
    for (const auto& t : p)
      if (prefix ? t.rfind(title, 0) == 0 : t == title) return true;
  return false;
}

}  // namespace liquefy::test
