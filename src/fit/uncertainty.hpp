// Gauss-Newton standard errors of a weighted least-squares fit (internal to fit: keeps Eigen
// out of the public headers).
#pragma once

#include <optional>
#include <vector>

namespace liquefy::fit::detail {

struct Uncertainty {
  std::vector<std::optional<double>> se;  // none where not identifiable
  std::vector<bool> identifiable;
};

// jacobian[j][i] = d r_i / d x_j (one column per parameter) of the unweighted residuals r,
// weights w_i of the objective sum w_i r_i^2, scale[j] a typical size of x_j (conditioning),
// sigma2 the residual variance RSS / (n - k). Covariance by the sandwich
// sigma2 A^-1 (J^T W^2 J) A^-1 with A = J^T W J: for equal weights it is sigma2 (J^T J)^-1, and
// with unequal weights (runs of different lengths) it stays right for iid noise.
Uncertainty gauss_newton(const std::vector<std::vector<double>>& jacobian, const std::vector<double>& weights,
                         const std::vector<double>& scale, double sigma2);

}  // namespace liquefy::fit::detail
