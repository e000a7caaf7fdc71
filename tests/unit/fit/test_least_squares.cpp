// fit::least_squares with a block-structured Jacobian (JacobianBlocks: shared parameters, and
// one of its own per block of rows, as the drag fit's factor per run) finds what the same
// problem finds with its dense Jacobian, and a layout that does not match the problem is refused.
#include <gtest/gtest.h>

#include <cmath>

#include "liquefy/core/error.hpp"
#include "liquefy/fit/optimizer.hpp"

using namespace liquefy;
using namespace liquefy::fit;

namespace {

// Block b (rows t_i = 0..1): y = s_b exp(-k t_i), k shared, s_b the block's own; the data made
// with k = 2, s = 1, 1.5, 0.7, plus a deterministic ripple so the optimum has residuals.
constexpr std::size_t blocks = 3, per_block = 50;
const double truth_s[blocks] = {1.0, 1.5, 0.7};

double t_of(std::size_t i) { return static_cast<double>(i % per_block) / (per_block - 1); }
double data(std::size_t i) {
  return truth_s[i / per_block] * std::exp(-2.0 * t_of(i)) + 0.01 * std::sin(37.0 * static_cast<double>(i));
}

// x = [k, s_0, s_1, s_2]; dense: jac[i 4 + j]; blocked: jac[i 2 + 0] = dr/dk, jac[i 2 + 1] = dr/ds_b.
void residuals(std::span<const double> x, std::span<double> r, std::span<double> jac, bool dense) {
  for (std::size_t i = 0; i < blocks * per_block; ++i) {
    const std::size_t b = i / per_block;
    const double e = std::exp(-x[0] * t_of(i));
    r[i] = x[1 + b] * e - data(i);
    if (jac.empty()) continue;
    if (dense) {
      for (std::size_t j = 0; j < 4; ++j) jac[i * 4 + j] = 0.0;
      jac[i * 4] = -t_of(i) * x[1 + b] * e;
      jac[i * 4 + 1 + b] = e;
    } else {
      jac[i * 2] = -t_of(i) * x[1 + b] * e;
      jac[i * 2 + 1] = e;
    }
  }
}

}  // namespace

TEST(LeastSquares, BlockedJacobianFindsTheDenseOptimum) {
  const std::vector<double> x0{1.0, 1.0, 1.0, 1.0}, lo{0.1, 0.1, 0.1, 0.1}, hi{10.0, 10.0, 10.0, 10.0};
  const std::size_t m = blocks * per_block;
  const auto dense = least_squares([](auto x, auto r, auto j) { residuals(x, r, j, true); }, m, x0, lo, hi, {});
  const JacobianBlocks layout{1, true, {per_block, per_block, per_block}};
  const auto blocked =
      least_squares([](auto x, auto r, auto j) { residuals(x, r, j, false); }, m, x0, lo, hi, {}, {}, layout);
  ASSERT_EQ(dense.status, OptimizeStatus::converged) << dense.code;
  ASSERT_EQ(blocked.status, OptimizeStatus::converged) << blocked.code;
  // Both converge to x_rel_tol 1e-10 of the same minimum: 1e-8 leaves room for their paths.
  for (std::size_t j = 0; j < 4; ++j) EXPECT_NEAR(blocked.x[j], dense.x[j], 1e-8 * std::abs(dense.x[j])) << j;
  EXPECT_NEAR(dense.x[0], 2.0, 0.02) << "the ripple moves k by less than 1 %";
  for (std::size_t b = 0; b < blocks; ++b) EXPECT_NEAR(dense.x[1 + b], truth_s[b], 0.01 * truth_s[b]);
  EXPECT_NEAR(blocked.f, dense.f, 1e-12 * dense.f);
  // The optimum only needs J^T r right; the path needs J^T J too. With the same J^T J the two
  // take the same steps (to rounding), so a wrong blocked J^T J shows as another path.
  EXPECT_EQ(blocked.iterations, dense.iterations);
  EXPECT_EQ(blocked.evaluations, dense.evaluations);
}

TEST(LeastSquares, ABlockLayoutThatDoesNotMatchIsRefused) {
  const std::vector<double> x0{1.0, 1.0, 1.0, 1.0}, lo{0.1, 0.1, 0.1, 0.1}, hi{10.0, 10.0, 10.0, 10.0};
  auto f = [](auto x, auto r, auto j) { residuals(x, r, j, false); };
  for (const JacobianBlocks& bad : {JacobianBlocks{1, true, {per_block, per_block}},  // 100 rows, 3 columns
                                    JacobianBlocks{2, true, {per_block, per_block, per_block}}}) {  // 5 columns
    try {
      least_squares(f, blocks * per_block, x0, lo, hi, {}, {}, bad);
      FAIL() << "a layout that does not add up must be refused";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("fit.jacobian"), std::string::npos) << e.what();
    }
  }
}
