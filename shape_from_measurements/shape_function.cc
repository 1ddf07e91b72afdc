#include "shape_from_measurements/shape_function.h"

#include "body/skeleton.h"

namespace d3p {

ShapeMeasurementFunction::ShapeMeasurementFunction(const BodyModel& model,
                                                   const BodyMeasurer& measurer)
    : measurer_(measurer),
      evaluator_(model),
      vertices_(model.mesh.rest_vertices),
      joints_(Skeleton::Default().num_joints()) {}

void ShapeMeasurementFunction::PoseRequired(const BodyParameters& shape) {
  BodyParameters rest = shape;
  rest.pose.setZero();
  evaluator_.EvaluateKeypoints(rest);
  for (int i : measurer_.required_vertices()) vertices_[i] = evaluator_.Vertex(i);
  for (int j = 0; j < static_cast<int>(joints_.size()); ++j) joints_[j] = evaluator_.Joint(j);
  beta_ = shape.beta;
}

MeasurementVector ShapeMeasurementFunction::operator()(const BodyParameters& shape) {
  PoseRequired(shape);
  ++evaluations_;
  MeasurementVector m;
  if (MeasurePosed(&m)) return m;
  // A section leaves its band (a shape far outside the population): the whole body.
  return MeasureShape(measurer_, &evaluator_, shape);
}

}  // namespace d3p
