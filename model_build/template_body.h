#pragma once

// The template body before proportioning: MakeHuman's CC0 base mesh with a
// mix of its macro targets, in d3p's measurement A-pose, each quad split into
// four triangles round a new centre vertex (13,380 + 13,378 vertices), made
// exactly left/right symmetric.

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "body/body_model.h"
#include "body/displacement_smoothing.h"
#include "model_build/makehuman_import.h"

namespace d3p {

// hm08's body vertices (0..13379), kept first in the model: MakeHuman's ids.
inline constexpr int kTemplateBaseVertices = 13380;

// A MakeHuman target as offsets for every base-mesh vertex. Targets stored as
// a one-line relative path are symbolic links checked out as text (git with
// core.symlinks=false); they are followed.
std::vector<Eigen::Vector3d> ReadMakeHumanTarget(const std::filesystem::path& path,
                                                 int num_vertices);

// Amounts of MakeHuman's young average-weight/-muscle targets: weight 0 is
// average, 1 MakeHuman's max weight (beyond, its field extrapolated);
// muscle 0 average, 1 max.
struct MakeHumanAmounts {
  double weight = 0, muscle = 0;
};

// MakeHuman's macro targets mixed to a population: the young caucasian male
// and female targets by the male share, plus an amount of each sex's weight
// target (the feet keep their shape: the weight targets swell the toes into
// each other).
class MakeHumanMix {
 public:
  MakeHumanMix(const MakeHumanAssets& assets, const std::filesystem::path& makehuman_dir,
               double male_share);
  // Offsets of the base-mesh vertices with `amounts` of the weight and
  // muscle targets (bilinear between them), at the population's male share
  // or at `male_share` (0: the female targets alone, 1: the male).
  std::vector<Eigen::Vector3d> Offsets(const MakeHumanAmounts& amounts) const;
  std::vector<Eigen::Vector3d> Offsets(const MakeHumanAmounts& amounts, double male_share) const;
  double male_share() const { return male_share_; }

 private:
  double male_share_;
  // Per sex (0 female, 1 male): the sex target, max weight, max muscle, both.
  std::array<std::vector<Eigen::Vector3d>, 2> sex_, heavy_, muscle_, heavy_muscle_;
  std::vector<double> foot_;  // skinning weight of the ankles and toes, per base vertex
};

struct TemplateBody {
  BodyModel model;  // rest, mesh (weights), triangles; no UVs, charts, basis yet
  std::vector<std::array<int, 4>> quads;
};

// MakeHuman with `offsets`, rebased to the measurement A-pose, subdivided.
TemplateBody BuildTemplateBody(const MakeHumanAssets& assets,
                               const std::vector<Eigen::Vector3d>& offsets);

// MakeHuman's targets as smooth displacement fields: the offsets of the
// base mesh's body vertices are smoothed over kTargetSmoothing along its
// skin (in MakeHuman's own pose, before the A-pose) before the body is
// built; its helper geometry, which places the joints, keeps them as they
// are. The sex targets fold the skin where the buttocks meet and inside the
// thighs (dihedrals to 165°); smoothed, every torso and limb edge stays
// within 100° (docs/body_model.md, "Surface quality").
inline constexpr double kTargetSmoothing = 0.12;  // m

class SmoothTemplateBuilder {
 public:
  explicit SmoothTemplateBuilder(const MakeHumanAssets& assets);
  TemplateBody Build(std::vector<Eigen::Vector3d> offsets) const;

 private:
  const MakeHumanAssets& assets_;
  DisplacementSmoother smoother_;
};

// The left/right mirror image of every vertex of `body` (the base mesh is
// exactly symmetric, MakeHuman's targets only nearly so, so it comes from the
// base mesh); throws d3p::Error where the base mesh is not symmetric.
std::vector<int> TemplateVertexMirror(const MakeHumanAssets& assets, const TemplateBody& body);

// Makes positions, joints and skinning weights exactly mirror-symmetric
// (y → −y) by averaging each with its mirror image.
void Symmetrize(BodyModel* model, const std::vector<int>& vertex_mirror);

// MakeHuman's measurement rulers (vertex loops), by name.
// Diffuses the skinning weights where the trunk meets the arms: the
// vertices weighted to both a trunk and an arm joint, and `rings` rings
// round them, take `rounds` times the mean of their own weights and their
// ring's (then the four largest). MakeHuman's weights turn from chest to arm
// within millimetres in the armpit's crease, and a bone scaling (a longer
// trunk, narrower shoulders) moves the crease's two sides apart by as much:
// the skin folds. The rest body does not move.
void SmoothTrunkArmWeights(BodyModel* model, int rings, int rounds);

std::map<std::string, std::vector<int>> ReadMakeHumanRulers(const std::filesystem::path& path);

}  // namespace d3p
