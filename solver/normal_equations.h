#pragma once

// The Gauss-Newton normal equations JᵀJ and Jᵀr built from residual blocks.
//
// A body point's Jacobian is nonzero only in the DOFs of its joints'
// ancestors (a forearm pixel: about 20 of 45 columns; a thigh's: about 12), so
// blocks are grouped by their pattern of nonzero columns and each group is
// multiplied on its own columns only, in batches (one symmetric rank-k update
// per batch), then added into the full matrix. The result equals the dense
// products to rounding.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "solver/pose_energy.h"

namespace d3p {

class NormalEquations final : public ResidualSink {
 public:
  // Clears the sums for `n` unknowns (n ≤ kMaxUnknowns); keeps the buffers.
  void Reset(int n);
  void Add(EnergyTerm term, double cost, const Residual& residual, const Rows& jacobian) override;
  // JᵀJ (both triangles) and Jᵀr of every block added since Reset().
  const Eigen::MatrixXd& Hessian();
  const Eigen::VectorXd& gradient();

 private:
  // Bit c of word c / 64: column c is nonzero.
  using Pattern = std::array<std::uint64_t, (kMaxUnknowns + 63) / 64>;
  struct PatternHash {
    size_t operator()(const Pattern& p) const {
      std::uint64_t h = 0;
      for (std::uint64_t w : p) h = (h ^ w) * 0x9E3779B97F4A7C15ull;
      return size_t(h ^ (h >> 29));
    }
  };
  static constexpr Eigen::Index kBatch = 128;
  struct Group {
    std::vector<int> columns;
    Eigen::Matrix<double, kBatch, Eigen::Dynamic, Eigen::RowMajor> rows;
    Eigen::Matrix<double, kBatch, 1> residuals;
    Eigen::Index used = 0;
    Eigen::MatrixXd product;   // scratch: rowsᵀ rows on the group's columns
    Eigen::VectorXd gradient;  // scratch: rowsᵀ residuals
  };
  void Flush(Group& group);
  void FlushAll();

  int n_ = 0;
  Eigen::MatrixXd h_;  // lower triangle until Hessian() completes it
  Eigen::VectorXd g_;
  bool complete_ = false;
  std::unordered_map<Pattern, size_t, PatternHash> group_of_;
  std::vector<Group> groups_;
};

}  // namespace d3p
