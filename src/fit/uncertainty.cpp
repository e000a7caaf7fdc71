#include "uncertainty.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace liquefy::fit::detail {

// Eigenvalues of the equilibrated A below this fraction of the largest are a null direction: the
// data do not constrain that combination (e.g. C and n from runs at one PGV, whose columns are
// parallel up to the finite-difference noise, ~1e-5 relative, i.e. ~1e-10 in the eigenvalues).
constexpr double null_eigenvalue_fraction = 1e-8;
// A parameter with a component above this in a null direction is reported unidentifiable.
constexpr double null_component = 0.1;

void NormalMatrices::add_row(const std::vector<std::size_t>& cols, const std::vector<double>& values, double w) {
  const std::size_t n = cols.size();
  scaled_.resize(n);
  for (std::size_t c = 0; c < n; ++c) scaled_[c] = values[c] * scale_[cols[c]];
  for (std::size_t c = 0; c < n; ++c) {
    if (scaled_[c] == 0.0) continue;
    for (std::size_t d = 0; d < n; ++d) {
      const double p = scaled_[c] * scaled_[d];
      a_[cols[c] * k_ + cols[d]] += w * p;
      b_[cols[c] * k_ + cols[d]] += w * w * p;
    }
  }
}

Uncertainty gauss_newton(const NormalMatrices& normal, double sigma2) {
  const auto k = static_cast<Eigen::Index>(normal.size());
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  // Equilibrated: every column of J to unit norm (E = diag(A)^-1/2), so that whether a
  // direction is null does not depend on the parameters' units or sizes. The columns come
  // scaled by |x_j|, which alone would make a parameter near zero (n at a bound of 1e-3)
  // look unconstrained. cov = A^-1 B A^-1 = E A_e^-1 B_e A_e^-1 E with A_e = E A E, B_e = E B E.
  Eigen::VectorXd e(k);
  for (Eigen::Index j = 0; j < k; ++j) {
    const double d = normal.a()[static_cast<std::size_t>(j * k + j)];
    e(j) = d > 0.0 ? 1.0 / std::sqrt(d) : 1.0;  // a zero column stays zero: a null direction
  }
  const Eigen::MatrixXd A = e.asDiagonal() * Eigen::Map<const RowMajor>(normal.a().data(), k, k) * e.asDiagonal();
  const Eigen::MatrixXd B = e.asDiagonal() * Eigen::Map<const RowMajor>(normal.b().data(), k, k) * e.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A);
  Uncertainty u;
  u.se.assign(static_cast<std::size_t>(k), std::nullopt);
  u.identifiable.assign(static_cast<std::size_t>(k), true);
  if (eig.info() != Eigen::Success) {
    u.identifiable.assign(static_cast<std::size_t>(k), false);
    return u;
  }
  const Eigen::VectorXd lambda = eig.eigenvalues();
  const Eigen::MatrixXd V = eig.eigenvectors();
  const double lmax = lambda.cwiseAbs().maxCoeff();
  // Pseudo-inverse over the constrained directions; the null ones mark their parameters.
  Eigen::MatrixXd pinv = Eigen::MatrixXd::Zero(k, k);
  for (Eigen::Index m = 0; m < k; ++m) {
    if (!(lmax > 0.0) || lambda(m) <= null_eigenvalue_fraction * lmax) {
      for (Eigen::Index j = 0; j < k; ++j)
        if (std::abs(V(j, m)) > null_component) u.identifiable[static_cast<std::size_t>(j)] = false;
      continue;
    }
    pinv += V.col(m) * V.col(m).transpose() / lambda(m);
  }
  const Eigen::MatrixXd cov = sigma2 * pinv * B * pinv;
  for (Eigen::Index j = 0; j < k; ++j) {
    const auto sj = static_cast<std::size_t>(j);
    const double var = cov(j, j) * e(j) * e(j) * normal.scale()[sj] * normal.scale()[sj];
    if (u.identifiable[sj] && std::isfinite(var) && var >= 0.0)
      u.se[sj] = std::sqrt(var);
    else
      u.identifiable[sj] = false;
  }
  return u;
}

}  // namespace liquefy::fit::detail
