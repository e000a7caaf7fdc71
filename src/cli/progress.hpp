// A one-line progress bar on stderr, shown only when stderr is a terminal: what runs,
// simulated time, wall time and ETA. Shared by the long commands (dem, sweep).
#pragma once

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <string>

#include "liquefy/core/units.hpp"

namespace liquefy::cli {

class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : on_(enabled && ::isatty(2)), start_(std::chrono::steady_clock::now()) {}
  // `t` of `total` simulated seconds (total <= 0: unknown); `fraction` of the work done.
  void show(const std::string& stage, double t, double total, double fraction) {
    if (!on_) return;
    const double wall = elapsed();
    const int width = 30, filled = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * width);
    std::cerr << "\r" << stage << " [" << std::string(static_cast<std::size_t>(filled), '#')
              << std::string(static_cast<std::size_t>(width - filled), '.') << "] t = " << fmt(t, 4);
    if (total > 0) std::cerr << " / " << fmt(total, 4);
    std::cerr << " s  wall " << fmt(wall, 3) << " s";
    if (fraction > 0.01) std::cerr << "  ETA " << fmt(wall * (1.0 - fraction) / fraction, 3) << " s";
    std::cerr << "   " << std::flush;
  }
  // A free-form line in place of the bar (the sweep's "3/24 runs ...").
  void line(const std::string& text) {
    if (on_) std::cerr << "\r" << text << "   " << std::flush;
  }
  void done() {
    if (on_) std::cerr << "\n";
  }
  [[nodiscard]] bool enabled() const { return on_; }
  [[nodiscard]] double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  bool on_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace liquefy::cli
