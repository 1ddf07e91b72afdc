#include "simulation/synthetic_body.h"

#include <cmath>
#include <numbers>
#include <random>

namespace d3p::simulation {

SkinnedMesh CapsuleBody(const Skeleton& skeleton, const SkeletonRest& rest, int points_per_bone,
                        unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  SkinnedMesh mesh;
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    const int parent = skeleton.joint(j).parent;
    if (parent < 0) continue;
    const Eigen::Vector3d a = rest.joint_positions[parent], b = rest.joint_positions[j];
    if ((b - a).norm() < 1e-6) continue;
    const Eigen::Vector3d axis = (b - a).normalized();
    const Eigen::Vector3d side = axis.unitOrthogonal(), other = axis.cross(side);
    for (int s = 0; s < points_per_bone; ++s) {
      const double t = u(rng), phi = 2 * std::numbers::pi * u(rng), radius = 0.04;
      mesh.rest_vertices.push_back(a + t * (b - a) +
                                   radius * (std::cos(phi) * side + std::sin(phi) * other));
      // Segment parent→j belongs to `parent`; near j it blends toward j, near
      // the parent toward the grandparent.
      std::array<int, kMaxInfluences> joints = {parent, -1, -1, -1};
      std::array<double, kMaxInfluences> weights = {1, 0, 0, 0};
      if (t > 0.7) {
        joints[1] = j;
        weights[1] = (t - 0.7) / 0.6;
      }
      const int grandparent = skeleton.joint(parent).parent;
      if (t < 0.3 && grandparent >= 0) {
        joints[2] = grandparent;
        weights[2] = (0.3 - t) / 0.6;
      }
      weights[0] = 1 - weights[1] - weights[2];
      mesh.influence_joints.push_back(joints);
      mesh.influence_weights.push_back(weights);
    }
  }
  const int n = mesh.num_vertices();
  Eigen::MatrixXd basis = Eigen::MatrixXd::Zero(3 * n, kNumShapeOffsets);
  std::normal_distribution<double> g(0, 0.01);
  for (int b = 0; b < kNumShapeOffsets; ++b) {
    for (int i = 0; i < n; ++i) {
      if (i % kNumShapeOffsets == b || u(rng) < 0.1) {
        for (int c = 0; c < 3; ++c) basis(3 * i + c, b) = g(rng);
      }
    }
  }
  mesh.shape_basis = ShapeBasis::FromDense(basis);
  return mesh;
}

}  // namespace d3p::simulation
