#include "body/displacement_smoothing.h"

#include <Eigen/SparseCore>
#include <cmath>
#include <map>
#include <numbers>

#include "core/error.h"

namespace d3p {

DisplacementSmoother::DisplacementSmoother(const std::vector<Eigen::Vector3d>& v,
                                           const std::vector<std::array<int, 3>>& triangles,
                                           double length)
    : n_(static_cast<int>(v.size())) {
  D3P_REQUIRE(length > 0) << "smoothing length " << length;
  std::vector<std::map<int, double>> rows(n_);
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      const double w = 1 / std::max((v[a] - v[b]).squaredNorm(), 1e-12);
      rows[a][b] = w;
      rows[b][a] = w;
    }
  }
  std::vector<Eigen::Triplet<double>> entries;
  for (int i = 0; i < n_; ++i) {
    const double valence = static_cast<double>(rows[i].size());
    double diagonal = 0;
    for (const auto& [j, w] : rows[i]) {
      entries.emplace_back(i, j, -w / valence);
      diagonal += w / valence;
    }
    entries.emplace_back(i, i, diagonal);
  }
  Eigen::SparseMatrix<double> laplacian(n_, n_);
  laplacian.setFromTriplets(entries.begin(), entries.end());
  Eigen::SparseMatrix<double> identity(n_, n_);
  identity.setIdentity();
  const double lambda = 16 * std::pow(length / (2 * std::numbers::pi), 4);
  const Eigen::SparseMatrix<double> system =
      identity + lambda * Eigen::SparseMatrix<double>(laplacian.transpose() * laplacian);
  solver_.compute(system);
  D3P_CHECK(solver_.info() == Eigen::Success) << "smoothing system did not factor";
}

void DisplacementSmoother::Smooth(Eigen::MatrixXd* fields) const {
  D3P_REQUIRE(fields->rows() == 3 * n_) << fields->rows() << " rows for " << n_ << " vertices";
  Eigen::MatrixXd by_axis(n_, 3 * fields->cols());
  for (Eigen::Index c = 0; c < fields->cols(); ++c) {
    for (int a = 0; a < 3; ++a) {
      by_axis.col(3 * c + a) = Eigen::Map<const Eigen::VectorXd, 0, Eigen::InnerStride<3>>(
          fields->col(c).data() + a, n_);
    }
  }
  const Eigen::MatrixXd smoothed = solver_.solve(by_axis);
  for (Eigen::Index c = 0; c < fields->cols(); ++c) {
    for (int a = 0; a < 3; ++a) {
      Eigen::Map<Eigen::VectorXd, 0, Eigen::InnerStride<3>>(fields->col(c).data() + a, n_) =
          smoothed.col(3 * c + a);
    }
  }
}

std::vector<Eigen::Vector3d> DisplacementSmoother::Smooth(
    const std::vector<Eigen::Vector3d>& field) const {
  Eigen::MatrixXd m(3 * n_, 1);
  for (int i = 0; i < n_; ++i) m.block<3, 1>(3 * i, 0) = field[i];
  Smooth(&m);
  std::vector<Eigen::Vector3d> out(n_);
  for (int i = 0; i < n_; ++i) out[i] = m.block<3, 1>(3 * i, 0);
  return out;
}

}  // namespace d3p
