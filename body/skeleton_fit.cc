#include "body/skeleton_fit.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <sstream>

#include "core/error.h"

namespace d3p {

bool SkeletonFitOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (max_iterations < 1) return fail("max_iterations must be at least 1");
  if (!(function_tolerance >= 0)) return fail("function_tolerance must not be negative");
  if (!(initial_damping > 0)) return fail("initial_damping must be positive");
  if (!(prior_weight >= 0)) return fail("prior_weight must not be negative");
  return true;
}

std::string SkeletonFitSummary::BriefReport() const {
  std::ostringstream s;
  s << TerminationName(termination) << " after " << iterations << " iterations: cost "
    << initial_cost << " -> " << final_cost << ", RMS joint error " << rms_error_m * 1000 << " mm";
  if (!message.empty()) s << " (" << message << ")";
  return s.str();
}

namespace {

double Cost(const SkeletonKinematics& k, const std::vector<Eigen::Vector3d>& targets,
            const std::vector<double>& weights, const PoseVector& pose, const PoseVector& start,
            double prior_weight, double* squared_error, double* weight_sum) {
  double error = 0, total = 0;
  for (size_t j = 0; j < targets.size(); ++j) {
    if (weights[j] <= 0) continue;
    error += weights[j] * (k.JointPosition(static_cast<int>(j)) - targets[j]).squaredNorm();
    total += weights[j];
  }
  if (squared_error) *squared_error = error;
  if (weight_sum) *weight_sum = total;
  return error + prior_weight * (pose - start).tail<kNumPoseDofs - kNumRootDofs>().squaredNorm();
}

}  // namespace

SkeletonFitSummary FitPoseToJointPositions(SkeletonKinematics* kinematics,
                                           const std::vector<Eigen::Vector3d>& targets,
                                           const std::vector<double>& weights,
                                           const BoneScaleVector& bone_scales, PoseVector* pose,
                                           const SkeletonFitOptions& options) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << why;
  const Skeleton& skeleton = kinematics->skeleton();
  D3P_REQUIRE(static_cast<int>(targets.size()) == skeleton.num_joints() &&
              static_cast<int>(weights.size()) == skeleton.num_joints())
      << "need one target and weight per joint (" << skeleton.num_joints() << ")";
  auto project = [&](const PoseVector& p) {
    return options.respect_limits ? skeleton.Clamp(p) : p;
  };
  const PoseVector start = project(*pose);
  PoseVector current = start;
  kinematics->Evaluate(current, bone_scales);
  SkeletonFitSummary summary;
  double squared_error = 0, weight_sum = 0;
  double cost = Cost(*kinematics, targets, weights, current, start, options.prior_weight,
                     &squared_error, &weight_sum);
  summary.initial_cost = cost;
  double lambda = options.initial_damping;
  Eigen::Matrix<double, 3, kNumPoseDofs> jacobian;
  using Matrix45 = Eigen::Matrix<double, kNumPoseDofs, kNumPoseDofs>;
  for (summary.iterations = 0; summary.iterations < options.max_iterations; ++summary.iterations) {
    // Normal equations of the weighted residuals and the prior.
    Matrix45 jtj = Matrix45::Zero();
    PoseVector jtr = PoseVector::Zero();
    for (int j = 0; j < skeleton.num_joints(); ++j) {
      if (weights[j] <= 0) continue;
      kinematics->JointJacobians(j, &jacobian, nullptr);
      const Eigen::Vector3d r = kinematics->JointPosition(j) - targets[j];
      jtj.noalias() += weights[j] * jacobian.transpose() * jacobian;
      jtr.noalias() += weights[j] * jacobian.transpose() * r;
    }
    for (int k = kNumRootDofs; k < kNumPoseDofs; ++k) {
      jtj(k, k) += options.prior_weight;
      jtr[k] += options.prior_weight * (current[k] - start[k]);
    }
    if (options.fix_root) {
      // Decouple the root's rows and columns and ask for no change.
      jtj.topRows<kNumRootDofs>().setZero();
      jtj.leftCols<kNumRootDofs>().setZero();
      jtj.topLeftCorner<kNumRootDofs, kNumRootDofs>().setIdentity();
      jtr.head<kNumRootDofs>().setZero();
    }
    bool improved = false;
    for (int attempt = 0; attempt < 20 && !improved; ++attempt) {
      Matrix45 damped = jtj;
      damped.diagonal() += lambda * (jtj.diagonal().array() + 1e-12).matrix();
      const PoseVector step = damped.ldlt().solve(-jtr);
      const PoseVector candidate = project(current + step);
      kinematics->Evaluate(candidate, bone_scales);
      const double candidate_cost = Cost(*kinematics, targets, weights, candidate, start,
                                         options.prior_weight, &squared_error, &weight_sum);
      if (candidate_cost < cost) {
        const double decrease = cost - candidate_cost;
        current = candidate;
        improved = true;
        lambda = std::max(lambda / 3, 1e-12);
        const bool small = decrease <= options.function_tolerance * std::max(cost, 1e-30);
        cost = candidate_cost;
        if (small) {
          summary.termination = Termination::kConvergence;
          summary.message = "relative decrease below function_tolerance";
          break;
        }
      } else {
        lambda *= 4;
      }
    }
    if (!improved) {
      summary.termination =
          Termination::kConvergence;  // no step reduces the cost: a (constrained) minimum
      summary.message = "no further decrease";
      break;
    }
    if (summary.termination == Termination::kConvergence) break;
  }
  kinematics->Evaluate(current, bone_scales);
  cost = Cost(*kinematics, targets, weights, current, start, options.prior_weight, &squared_error,
              &weight_sum);
  summary.final_cost = cost;
  summary.rms_error_m = weight_sum > 0 ? std::sqrt(squared_error / weight_sum) : 0;
  if (!std::isfinite(cost)) {
    summary.termination = Termination::kFailure;
    summary.message = "the cost is not finite";
  } else if (summary.termination != Termination::kConvergence) {
    summary.termination = Termination::kNoConvergence;
    summary.message = "iteration limit reached";
  }
  *pose = current;
  return summary;
}

}  // namespace d3p
