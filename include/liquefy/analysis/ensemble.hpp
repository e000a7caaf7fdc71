// Seed ensembles of DEM runs (`sweep --seeds`): the realizations of one grid point, and the
// statistics reported over them (the median and a percentile-bootstrap interval). Pure.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "liquefy/analysis/trajectory.hpp"

namespace liquefy::analysis {

// The median (mean of the two middle values for an even count); NaN for an empty sample.
double median(std::vector<double> values);

// The q-quantile (0 <= q <= 1) of a sample by linear interpolation between order statistics
// (Hyndman & Fan type 7, R's default); NaN for an empty sample.
double quantile(std::vector<double> values, double q);

struct Interval {
  double lo = 0.0, hi = 0.0;
};

// The percentile-bootstrap interval of the median at `level` (0.95: the 2.5 % and 97.5 %
// quantiles of the medians of `resamples` resamples with replacement). The generator is
// std::mt19937_64 seeded with `rng_seed` and indices are drawn by a multiply-shift of its
// output, so the interval is the same on every platform. NaN ends for an empty sample.
inline constexpr int default_resamples = 2000;
inline constexpr std::uint64_t default_bootstrap_seed = 20240611;
Interval bootstrap_median_interval(const std::vector<double>& values, double level = 0.95,
                                   int resamples = default_resamples, std::uint64_t rng_seed = default_bootstrap_seed);

// The exponent b of y = a x^b, by least squares on (ln x, ln y) over every sample of every
// group (a group: the realizations of one grid point), and its percentile-bootstrap interval
// over the realizations: each resample draws, within each group, as many samples as it has,
// with replacement (the seeds are the unit of chance; the grid points stay as they are), after
// widening each group's ln y about its mean by sqrt(n / (n - 1)) (resampling n values keeps
// only (n - 1) / n of their variance). Samples with a non-finite or non-positive x or y are
// left out. The exponent is NaN with fewer than two distinct x; the interval also with fewer
// than two groups of two samples or more (the scatter is then unknown). Same RNG conventions
// as bootstrap_median_interval.
struct PowerLaw {
  double exponent = NAN;
  Interval ci{NAN, NAN};
  long groups = 0, samples = 0;  // those with a usable sample, and the samples used
  long replicated = 0;           // groups with two samples or more
  long distinct_x = 0;           // distinct x among the samples
};
PowerLaw power_law_exponent(const std::vector<std::vector<std::pair<double, double>>>& groups, double level = 0.95,
                            int resamples = default_resamples, std::uint64_t rng_seed = default_bootstrap_seed);

// s, t_50: when the intruder first got half way from its first sampled depth to its last
// (linear interpolation between samples); NaN when it did not sink. Model-free, unlike the
// paper's t_half (a straight ln H over >= 3 s), which short or levelling runs often lack.
double half_settlement_time(const Trajectory& t);

// What makes runs realizations of one grid point: the same effective scene (header block)
// but its seed and measured porosity; for runs written before the block, the same scene file,
// shaking, bed size, medium, intruder, floor motion, time step and output interval. Whatever
// their seed: the packing's porosity, water level and h0 differ per seed and are not compared.
// Empty for a run without a `seed` header line (not a DEM run): it is an ensemble of its own.
std::string ensemble_key(const Trajectory& t);

// Runs grouped into grid points: the runs that share an ensemble_key are realizations of one
// point, each seed once (a run copied into two directories is one realization: a later run
// with a seed its point already has is listed as a duplicate of the first); a run without a
// key is a point of its own. Points in the order of their first run, members in input order.
struct Realizations {
  struct Point {
    std::vector<std::size_t> runs;  // indices into the trajectories, one per seed
    bool keyed = false;             // false: a run without a seed line, alone
  };
  struct Duplicate {
    std::size_t run = 0, first = 0;  // the repeated run and the earlier one with its seed
    std::size_t point = 0;           // the point they belong to
  };
  std::vector<Point> points;
  std::vector<Duplicate> duplicates;
};
Realizations realization_groups(const std::vector<Trajectory>& runs);

}  // namespace liquefy::analysis
