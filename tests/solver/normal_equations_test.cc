#include "solver/normal_equations.h"

#include <gtest/gtest.h>

#include <random>

namespace d3p {
namespace {

// Random residual blocks whose Jacobians are nonzero on a few random column
// patterns (as a body point's are on its joints' ancestors), against the
// dense products.
void CheckAgainstDense(int n, int blocks, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> rows_of(1, 3);
  std::vector<std::vector<bool>> patterns(6, std::vector<bool>(size_t(n)));
  for (auto& p : patterns) {
    for (int c = 0; c < n; ++c) p[size_t(c)] = u(rng) > 0.2;
  }
  std::uniform_int_distribution<size_t> pick(0, patterns.size() - 1);
  NormalEquations normal;
  for (int pass = 0; pass < 2; ++pass) {  // the second pass reuses the groups
    normal.Reset(n);
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    for (int b = 0; b < blocks; ++b) {
      const int rows = rows_of(rng);
      ResidualSink::Residual r(rows);
      ResidualSink::Rows j = ResidualSink::Rows::Zero(rows, n);
      const std::vector<bool>& p = patterns[pick(rng)];
      for (int i = 0; i < rows; ++i) {
        r[i] = u(rng);
        for (int c = 0; c < n; ++c) j(i, c) = p[size_t(c)] ? u(rng) : 0.0;
      }
      if (b % 50 == 0) j.setZero();  // no unknown moves it: adds nothing
      normal.Add(EnergyTerm::kMask, 0, r, j);
      h += j.transpose() * j;
      g += j.transpose() * r;
    }
    const double scale = h.cwiseAbs().maxCoeff();
    EXPECT_LT((normal.Hessian() - h).cwiseAbs().maxCoeff(), 1e-12 * scale) << "pass " << pass;
    EXPECT_LT((normal.gradient() - g).cwiseAbs().maxCoeff(), 1e-12 * scale) << "pass " << pass;
    EXPECT_EQ(normal.Hessian(), normal.Hessian().transpose());
  }
}

TEST(NormalEquationsTest, EqualTheDenseProductsForPoseUnknowns) {
  CheckAgainstDense(kNumPoseDofs, 2000, 1);  // groups flush mid-way (more rows than a batch)
}

TEST(NormalEquationsTest, EqualTheDenseProductsWithShapeUnknowns) {
  CheckAgainstDense(kMaxUnknowns, 700, 2);  // patterns past the first 64 columns
}

TEST(NormalEquationsTest, ResetForAnotherSizeStartsAfresh) {
  NormalEquations normal;
  normal.Reset(kMaxUnknowns);
  ResidualSink::Residual r(1);
  r[0] = 2;
  ResidualSink::Rows j = ResidualSink::Rows::Zero(1, kMaxUnknowns);
  j(0, 70) = 3;
  normal.Add(EnergyTerm::kShapePrior, 0, r, j);
  EXPECT_DOUBLE_EQ(normal.Hessian()(70, 70), 9);
  normal.Reset(kNumPoseDofs);
  ResidualSink::Rows k = ResidualSink::Rows::Zero(1, kNumPoseDofs);
  k(0, 4) = 1;
  normal.Add(EnergyTerm::kTemporal, 0, r, k);
  EXPECT_EQ(normal.Hessian().rows(), kNumPoseDofs);
  EXPECT_DOUBLE_EQ(normal.Hessian()(4, 4), 1);
  EXPECT_DOUBLE_EQ(normal.gradient()[4], 2);
  EXPECT_DOUBLE_EQ(normal.Hessian().sum(), 1);
}

}  // namespace
}  // namespace d3p
