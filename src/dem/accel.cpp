#include "liquefy/dem/accel.hpp"

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>
#include <stdexcept>

namespace liquefy::dem {

double RunningStats::sd() const { return std::sqrt(variance()); }

AccelSampler::AccelSampler(double interval, const std::vector<double>& windows) : interval_(interval) {
  if (!(interval > 0.0) || windows.empty())
    throw std::invalid_argument("AccelSampler: interval > 0 and a window needed");
  std::int64_t longest = 1;
  for (double w : windows) {
    lags_.push_back(std::max<std::int64_t>(1, std::llround(w / interval)));
    longest = std::max(longest, lags_.back());
  }
  stats_.resize(lags_.size());
  ring_.assign(static_cast<std::size_t>(longest + 1), 0.0);
}

void AccelSampler::add(double v) {
  const auto size = static_cast<std::int64_t>(ring_.size());
  ring_[static_cast<std::size_t>(count_ % size)] = v;
  for (std::size_t k = 0; k < lags_.size(); ++k) {
    if (count_ < lags_[k]) continue;
    const double old = ring_[static_cast<std::size_t>((count_ - lags_[k]) % size)];
    stats_[k].add((v - old) / (static_cast<double>(lags_[k]) * interval_));
  }
  ++count_;
}

void AccelSampler::save(std::ostream& out) const {
  auto put = [&](const auto& v) { out.write(reinterpret_cast<const char*>(&v), sizeof v); };
  put(interval_);
  put(static_cast<std::uint64_t>(lags_.size()));
  for (std::size_t k = 0; k < lags_.size(); ++k) {
    put(lags_[k]);
    put(stats_[k].n);
    put(stats_[k].mean);
    put(stats_[k].m2);
  }
  put(static_cast<std::uint64_t>(ring_.size()));
  for (double v : ring_) put(v);
  put(count_);
}

void AccelSampler::load(std::istream& in) {
  auto get = [&](auto& v) {
    if (!in.read(reinterpret_cast<char*>(&v), sizeof v)) throw std::runtime_error("truncated checkpoint");
  };
  get(interval_);
  std::uint64_t n = 0;
  get(n);
  if (!(interval_ > 0.0) || n == 0 || n > 64) throw std::runtime_error("corrupt checkpoint (acceleration windows)");
  lags_.resize(n);
  stats_.resize(n);
  std::int64_t longest = 1;
  for (std::size_t k = 0; k < n; ++k) {
    get(lags_[k]);
    get(stats_[k].n);
    get(stats_[k].mean);
    get(stats_[k].m2);
    if (lags_[k] < 1 || lags_[k] > (1 << 24)) throw std::runtime_error("corrupt checkpoint (acceleration window)");
    longest = std::max(longest, lags_[k]);
  }
  std::uint64_t m = 0;
  get(m);
  if (m != static_cast<std::uint64_t>(longest + 1))
    throw std::runtime_error("corrupt checkpoint (acceleration samples)");
  ring_.resize(m);
  for (double& v : ring_) get(v);
  get(count_);
  if (count_ < 0) throw std::runtime_error("corrupt checkpoint (acceleration samples)");
}

}  // namespace liquefy::dem
