// Gauss-Newton standard errors of a weighted least-squares fit (internal to fit: keeps Eigen
// out of the public headers).
#pragma once

#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

namespace liquefy::fit::detail {

struct Uncertainty {
  std::vector<std::optional<double>> se;  // none where not identifiable
  std::vector<bool> identifiable;
};

// The normal matrices of a weighted least-squares fit with k parameters, accumulated row by
// row from each row's nonzero Jacobian entries (a DEM fit's row touches the shared parameters
// and its own run's factor only: O(rows w^2) with w = 2 or 3, not O(rows k^2), and no dense
// rows x k matrix). Columns are scaled by `scale[j]`, a typical size of x_j (gauss_newton
// then equilibrates them to unit norm for its eigenvalue test).
class NormalMatrices {
 public:
  explicit NormalMatrices(std::vector<double> scale)
      : k_(scale.size()), scale_(std::move(scale)), a_(k_ * k_), b_(k_ * k_) {}
  // One row: d r / d x_{cols[c]} = values[c] (unscaled), its weight w in sum w r^2.
  void add_row(const std::vector<std::size_t>& cols, const std::vector<double>& values, double w);
  [[nodiscard]] std::size_t size() const { return k_; }
  [[nodiscard]] const std::vector<double>& scale() const { return scale_; }
  [[nodiscard]] const std::vector<double>& a() const { return a_; }  // J^T W J, row-major, scaled
  [[nodiscard]] const std::vector<double>& b() const { return b_; }  // J^T W^2 J, row-major, scaled

 private:
  std::size_t k_;
  std::vector<double> scale_, a_, b_;
  std::vector<double> scaled_;  // add_row's scratch: a row's values times their scales
};

// Standard errors from the normal matrices, sigma2 the residual variance RSS / (n - k).
// Covariance by the sandwich sigma2 A^-1 (J^T W^2 J) A^-1 with A = J^T W J: for equal weights
// it is sigma2 (J^T J)^-1, and with unequal weights (runs of different lengths) it stays right
// for iid noise.
Uncertainty gauss_newton(const NormalMatrices& normal, double sigma2);

}  // namespace liquefy::fit::detail
