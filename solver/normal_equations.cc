#include "solver/normal_equations.h"

#include "core/error.h"

namespace d3p {

void NormalEquations::Reset(int n) {
  D3P_CHECK(n > 0 && n <= kMaxUnknowns) << "normal equations for " << n << " unknowns";
  if (n != n_) {
    group_of_.clear();
    groups_.clear();
    n_ = n;
  }
  h_.setZero(n, n);
  g_.setZero(n);
  for (Group& group : groups_) group.used = 0;
  complete_ = false;
}

void NormalEquations::Add(EnergyTerm, double, const Residual& residual, const Rows& jacobian) {
  D3P_CHECK(jacobian.cols() == n_ && jacobian.rows() == residual.size())
      << "residual block of " << residual.size() << " rows and a " << jacobian.rows() << "x"
      << jacobian.cols() << " Jacobian for " << n_ << " unknowns";
  Pattern pattern{};
  const Eigen::Index rows = residual.size();
  for (int c = 0; c < n_; ++c) {
    if (!jacobian.col(c).isZero(0)) pattern[size_t(c / 64)] |= std::uint64_t(1) << (c % 64);
  }
  bool any = false;
  for (std::uint64_t w : pattern) any = any || w != 0;
  if (!any) return;  // a block that no unknown moves adds nothing
  auto [it, inserted] = group_of_.try_emplace(pattern, groups_.size());
  if (inserted) {
    Group& group = groups_.emplace_back();
    for (int c = 0; c < n_; ++c) {
      if ((pattern[size_t(c / 64)] >> (c % 64)) & 1) group.columns.push_back(c);
    }
    group.rows.resize(kBatch, Eigen::Index(group.columns.size()));
  }
  Group& group = groups_[it->second];
  if (group.used + rows > kBatch) Flush(group);
  const size_t m = group.columns.size();
  for (Eigen::Index r = 0; r < rows; ++r) {
    const double* from = jacobian.data() + r * jacobian.cols();
    double* to = group.rows.data() + (group.used + r) * Eigen::Index(m);
    for (size_t k = 0; k < m; ++k) to[k] = from[group.columns[k]];
    group.residuals[group.used + r] = residual[r];
  }
  group.used += rows;
  complete_ = false;
}

void NormalEquations::Flush(Group& group) {
  if (group.used == 0) return;
  const auto rows = group.rows.topRows(group.used);
  const auto m = Eigen::Index(group.columns.size());
  group.product.resize(m, m);
  group.product.triangularView<Eigen::Lower>() = rows.transpose() * rows;
  group.gradient.noalias() = rows.transpose() * group.residuals.head(group.used);
  for (Eigen::Index a = 0; a < m; ++a) {
    const int ca = group.columns[size_t(a)];
    g_[ca] += group.gradient[a];
    // Columns ascend, so (a ≥ b) lands in h_'s lower triangle.
    for (Eigen::Index b = 0; b <= a; ++b) h_(ca, group.columns[size_t(b)]) += group.product(a, b);
  }
  group.used = 0;
}

void NormalEquations::FlushAll() {
  if (complete_) return;
  for (Group& group : groups_) Flush(group);
  h_.triangularView<Eigen::StrictlyUpper>() = h_.transpose();
  complete_ = true;
}

const Eigen::MatrixXd& NormalEquations::Hessian() {
  FlushAll();
  return h_;
}

const Eigen::VectorXd& NormalEquations::gradient() {
  FlushAll();
  return g_;
}

}  // namespace d3p
