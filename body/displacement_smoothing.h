#pragma once

// Smooth displacement fields over a mesh's surface: the field closest to a
// given one that bends least (docs/body_model.md, "Surface quality").
// x = argmin |x − d|² + λ |L x|², L the edge-length-weighted graph Laplacian
// (≈ −∇²/4 on a fine mesh), λ = 16 (ℓ/2π)⁴: a wave of length ℓ along the
// skin is halved, shorter detail taken out, longer changes kept (a wave
// twice as long keeps 94%). A field smooth over ℓ cannot crease the skin it
// moves where the skin itself is smooth.

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <array>
#include <vector>

namespace d3p {

class DisplacementSmoother {
 public:
  // `vertices` give the edge lengths; `length` (ℓ) in their units.
  DisplacementSmoother(const std::vector<Eigen::Vector3d>& vertices,
                       const std::vector<std::array<int, 3>>& triangles, double length);

  // Each column of `fields` (3 rows per vertex, x y z) smoothed in place.
  void Smooth(Eigen::MatrixXd* fields) const;
  std::vector<Eigen::Vector3d> Smooth(const std::vector<Eigen::Vector3d>& field) const;

 private:
  int n_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver_;
};

}  // namespace d3p
