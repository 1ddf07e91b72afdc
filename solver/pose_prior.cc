#include "solver/pose_prior.h"

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "body/model_location.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/json_fields.h"

namespace d3p {
namespace {

constexpr const char* kFormat = "d3p-pose-prior";
constexpr int kVersion = 1;

}  // namespace

Eigen::MatrixXd PosePriorPart::ResidualMap() const {
  const auto n = static_cast<Eigen::Index>(dofs.size());
  return Eigen::MatrixXd::Identity(n, n) - basis * basis.transpose();
}

bool PosePrior::Check(const Skeleton& skeleton, std::string* why) const {
  std::vector<bool> used(kNumPoseDofs, false);
  for (const PosePriorPart& p : parts) {
    const auto n = static_cast<Eigen::Index>(p.dofs.size());
    if (n == 0 || p.mean.size() != n || p.basis.rows() != n || p.basis.cols() > n ||
        p.variances.size() != p.basis.cols()) {
      *why = "part " + p.name + ": sizes of dofs, mean, basis and variances disagree";
      return false;
    }
    for (int d : p.dofs) {
      if (d < kNumRootDofs || d >= kNumPoseDofs || used[d]) {
        *why = "part " + p.name + ": DOF " + std::to_string(d) +
               " is a root DOF, out of range or in two parts";
        return false;
      }
      used[d] = true;
    }
    if (!p.mean.allFinite() || !p.basis.allFinite()) {
      *why = "part " + p.name + ": numbers are not finite";
      return false;
    }
    const Eigen::MatrixXd gram = p.basis.transpose() * p.basis;
    if (!gram.isIdentity(1e-6)) {
      *why = "part " + p.name + ": basis columns are not orthonormal";
      return false;
    }
  }
  (void)skeleton;
  return true;
}

std::vector<std::pair<std::string, std::vector<int>>> DefaultPoseParts(const Skeleton& skeleton) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> joints = {
      {"spine", {"spine_lower", "spine_upper", "neck"}},
      {"shoulders", {"left_clavicle", "right_clavicle"}},
      {"left_arm", {"left_shoulder", "left_elbow", "left_forearm_twist", "left_wrist"}},
      {"right_arm", {"right_shoulder", "right_elbow", "right_forearm_twist", "right_wrist"}},
      {"left_leg", {"left_hip", "left_knee"}},
      {"right_leg", {"right_hip", "right_knee"}},
      {"feet", {"left_ankle", "right_ankle"}},
  };
  std::vector<std::pair<std::string, std::vector<int>>> parts;
  for (const auto& [name, names] : joints) {
    std::vector<int> dofs;
    for (const std::string& joint_name : names) {
      const int j = skeleton.FindJoint(joint_name);
      D3P_CHECK(j >= 0) << "pose prior part " << name << ": no joint " << joint_name;
      const JointSpec& joint = skeleton.joint(j);
      for (size_t k = 0; k < joint.dofs.size(); ++k) dofs.push_back(joint.first_dof + int(k));
    }
    parts.emplace_back(name, dofs);
  }
  return parts;
}

bool PosePriorLearnOptions::Check(std::string* why) const {
  if (!(explained_variance > 0 && explained_variance <= 1)) {
    *why = "explained_variance must lie in (0, 1], got " + FormatDouble(explained_variance);
    return false;
  }
  return true;
}

PosePrior LearnPosePrior(const Skeleton& skeleton, const std::vector<PoseVector>& poses,
                         const PosePriorLearnOptions& options, std::string provenance) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << "pose prior options: " << why;
  std::vector<PoseVector> data = poses;
  if (options.mirror) {
    for (const PoseVector& p : poses) data.push_back(skeleton.MirrorPose(p));
  }
  D3P_REQUIRE(data.size() >= 10) << "pose prior: too few poses to learn from (" << data.size()
                                 << ")";
  PosePrior prior;
  prior.provenance = std::move(provenance);
  for (const auto& [name, dofs] : DefaultPoseParts(skeleton)) {
    PosePriorPart part;
    part.name = name;
    part.dofs = dofs;
    const auto n = static_cast<Eigen::Index>(dofs.size());
    Eigen::MatrixXd x(static_cast<Eigen::Index>(data.size()), n);
    for (size_t s = 0; s < data.size(); ++s) {
      for (Eigen::Index i = 0; i < n; ++i) x(Eigen::Index(s), i) = data[s][dofs[i]];
    }
    part.mean = x.colwise().mean().transpose();
    const Eigen::MatrixXd centred = x.rowwise() - part.mean.transpose();
    const Eigen::MatrixXd covariance = centred.transpose() * centred / double(x.rows() - 1);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance);
    // Eigen sorts ascending; take modes from the largest.
    const Eigen::VectorXd values = eigen.eigenvalues().cwiseMax(0).reverse();
    const Eigen::MatrixXd vectors = eigen.eigenvectors().rowwise().reverse();
    const double total = values.sum();
    Eigen::Index modes = 0;
    double held = 0;
    while (modes < n && (total <= 0 || held / total < options.explained_variance)) {
      held += values[modes++];
    }
    part.basis = vectors.leftCols(modes);
    part.variances = values.head(modes);
    part.explained_variance = total > 0 ? held / total : 1;
    prior.parts.push_back(std::move(part));
  }
  return prior;
}

void WritePosePrior(const std::filesystem::path& path, const PosePrior& prior,
                    const Skeleton& skeleton) {
  nlohmann::json parts = nlohmann::json::array();
  for (const PosePriorPart& p : prior.parts) {
    nlohmann::json dofs = nlohmann::json::array(), basis = nlohmann::json::array();
    for (size_t i = 0; i < p.dofs.size(); ++i) {
      dofs.push_back(skeleton.DofName(p.dofs[i]));
      std::vector<double> row(static_cast<size_t>(p.basis.cols()));
      for (Eigen::Index m = 0; m < p.basis.cols(); ++m)
        row[size_t(m)] = p.basis(Eigen::Index(i), m);
      basis.push_back(row);
    }
    parts.push_back({{"name", p.name},
                     {"dofs", dofs},
                     {"mean", std::vector<double>(p.mean.data(), p.mean.data() + p.mean.size())},
                     {"basis", basis},
                     {"variances", std::vector<double>(p.variances.data(),
                                                       p.variances.data() + p.variances.size())},
                     {"explained_variance", p.explained_variance}});
  }
  const nlohmann::json doc = {{"format", kFormat},
                              {"version", kVersion},
                              {"provenance", prior.provenance},
                              {"parts", parts}};
  WriteFileAtomic(path, doc.dump(1) + "\n");
}

PosePrior ReadPosePrior(const std::filesystem::path& path, const Skeleton& skeleton) {
  const std::string source = path.string();
  const nlohmann::json doc = ParseJsonText(ReadTextFile(path), source);
  const JsonField root(source);
  D3P_REQUIRE(doc.is_object()) << source << ": a pose prior is a JSON object";
  if (ReadString(RequireMember(doc, "format", root), root["format"]) != kFormat) {
    root["format"].Fail(std::string("expected \"") + kFormat + "\"", &doc["format"]);
  }
  if (ReadInteger(RequireMember(doc, "version", root), root["version"]) != kVersion) {
    root["version"].Fail("unsupported version (this d3p reads " + std::to_string(kVersion) + ")",
                         &doc["version"]);
  }
  PosePrior prior;
  if (const nlohmann::json* p = FindMember(doc, "provenance", root)) {
    prior.provenance = ReadString(*p, root["provenance"]);
  }
  const JsonField parts_field = root["parts"];
  const nlohmann::json& parts = RequireArray(RequireMember(doc, "parts", root), parts_field);
  for (size_t k = 0; k < parts.size(); ++k) {
    const JsonField f = parts_field[k];
    const nlohmann::json& j = RequireObject(parts[k], f);
    PosePriorPart part;
    part.name = ReadString(RequireMember(j, "name", f), f["name"]);
    const nlohmann::json& dofs = RequireArray(RequireMember(j, "dofs", f), f["dofs"]);
    for (size_t i = 0; i < dofs.size(); ++i) {
      const std::string name = ReadString(dofs[i], f["dofs"][i]);
      const int d = skeleton.FindDof(name);
      if (d < kNumRootDofs) f["dofs"][i].Fail("not a joint angle of the skeleton", &dofs[i]);
      part.dofs.push_back(d);
    }
    const size_t n = part.dofs.size();
    const std::vector<double> mean = ReadDoubleArray(RequireMember(j, "mean", f), f["mean"], n);
    part.mean = Eigen::Map<const Eigen::VectorXd>(mean.data(), Eigen::Index(n));
    const nlohmann::json& basis = RequireArray(RequireMember(j, "basis", f), f["basis"]);
    if (basis.size() != n) f["basis"].Fail("needs one row per DOF (" + std::to_string(n) + ")");
    const std::vector<double> variances =
        ReadDoubleArray(RequireMember(j, "variances", f), f["variances"]);
    const size_t modes = variances.size();
    part.variances = Eigen::Map<const Eigen::VectorXd>(variances.data(), Eigen::Index(modes));
    part.basis.resize(Eigen::Index(n), Eigen::Index(modes));
    for (size_t i = 0; i < n; ++i) {
      const std::vector<double> row = ReadDoubleArray(basis[i], f["basis"][i], modes);
      for (size_t m = 0; m < modes; ++m) part.basis(Eigen::Index(i), Eigen::Index(m)) = row[m];
    }
    if (const nlohmann::json* e = FindMember(j, "explained_variance", f)) {
      part.explained_variance = ReadFiniteDouble(*e, f["explained_variance"]);
    }
    prior.parts.push_back(std::move(part));
  }
  std::string why;
  D3P_REQUIRE(prior.Check(skeleton, &why)) << source << ": " << why;
  return prior;
}

std::filesystem::path DefaultPosePriorPath() { return InstalledSharePath("pose_prior.json"); }

}  // namespace d3p
