#pragma once

// The part-wise PCA pose prior of the paper: the 39 joint angles split into
// parts (spine and neck, shoulders, each arm, each leg, feet); each part k
// has a mean μ_k and an orthonormal basis P_k of its main modes, and a pose
// pays for what its part angles hold outside that subspace:
//   E_prior = Σ_k ‖(I − P_k P_kᵀ)(θ_k − μ_k)‖².
// Learnt from poses (CMU clips retargeted to the 45 DOF, mirrored so that
// left and right agree); the number of modes per part is the smallest that
// explains a chosen share of its variance. Stored as JSON (docs/formats.md).

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "body/skeleton.h"

namespace d3p {

struct PosePriorPart {
  std::string name;               // "spine", "shoulders", "left_arm", ...
  std::vector<int> dofs;          // indices into θ (joint angles only)
  Eigen::VectorXd mean;           // radians, one per DOF
  Eigen::MatrixXd basis;          // dofs × modes, orthonormal columns
  Eigen::VectorXd variances;      // rad², per mode (for reports)
  double explained_variance = 0;  // share of the part's variance the modes hold
  // The constant residual map R = I − P Pᵀ: residual = R (θ_k − μ_k).
  Eigen::MatrixXd ResidualMap() const;
};

struct PosePrior {
  std::vector<PosePriorPart> parts;
  std::string provenance;  // clips, frames, options, seed-free (PCA is deterministic)

  // Parts cover distinct joint angles of `skeleton`, sizes agree, bases are orthonormal.
  bool Check(const Skeleton& skeleton, std::string* why) const;
};

// The parts of the default skeleton by joint name.
std::vector<std::pair<std::string, std::vector<int>>> DefaultPoseParts(const Skeleton& skeleton);

struct PosePriorLearnOptions {
  double explained_variance = 0.9;  // per part: the fewest modes reaching this share
  bool mirror = true;               // add every pose's mirror image (left/right symmetry)

  bool Check(std::string* why) const;
};

PosePrior LearnPosePrior(const Skeleton& skeleton, const std::vector<PoseVector>& poses,
                         const PosePriorLearnOptions& options, std::string provenance);

// JSON: {"format": "d3p-pose-prior", "version": 1, "provenance", "parts": [{"name", "dofs" (names),
// "mean", "basis" (rows per DOF), "variances", "explained_variance"}]}. Errors name the file and
// field.
void WritePosePrior(const std::filesystem::path& path, const PosePrior& prior,
                    const Skeleton& skeleton);
PosePrior ReadPosePrior(const std::filesystem::path& path, const Skeleton& skeleton);
// The committed prior (data/pose_prior.json) beside the binary, share/d3p/pose_prior.json.
std::filesystem::path DefaultPosePriorPath();

}  // namespace d3p
