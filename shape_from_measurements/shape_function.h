#pragma once

// f(α, β): the 44 measurements of a shape, evaluated for the shape fit. Poses
// only the skeleton and the vertices the measurer reads (not the whole mesh),
// and allocates nothing per call. Not thread-safe: one per thread.

#include <vector>

#include "body/body_evaluator.h"
#include "shape_from_measurements/measurements.h"

namespace d3p {

class ShapeMeasurementFunction {
 public:
  // Uses (does not own) `model` and `measurer`, which must outlive it.
  ShapeMeasurementFunction(const BodyModel& model, const BodyMeasurer& measurer);
  // `shape`'s pose is ignored (measured at rest).
  MeasurementVector operator()(const BodyParameters& shape);
  int evaluations() const { return evaluations_; }

  // The two halves of a call, for timing the measuring alone: poses the
  // skeleton and the measurer's required vertices (the rest of vertices()
  // stays stale), then measures them (false where a section may leave its
  // band; operator() then measures the whole body).
  void PoseRequired(const BodyParameters& shape);
  bool MeasurePosed(MeasurementVector* m) const {
    return measurer_.MeasureFromRequired(vertices_, joints_, beta_, m);
  }

 private:
  const BodyMeasurer& measurer_;
  BodyEvaluator evaluator_;
  std::vector<Eigen::Vector3d> vertices_, joints_;  // only the required vertices are kept current
  ShapeOffsetVector beta_ = ShapeOffsetVector::Zero();  // of the posed shape
  int evaluations_ = 0;
};

}  // namespace d3p
