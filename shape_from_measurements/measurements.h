#pragma once

// The 44 tape and caliper measurements (measurement_catalogue.h) on a body model in
// its rest A-pose, named after the ANSUR II columns, in millimetres. Each
// is defined in docs/measurements.md: heights are vertical distances of a
// landmark from the floor (the lowest sole vertex); girths are convex
// perimeters of the body's section by a measuring plane (a tape bridges
// concavities); lengths are distances between landmarks or polylines over the
// skin; breadths and depths are caliper extents of a section.
//
// A BodyMeasurer fixes everything that depends only on the mesh's topology
// once (landmark vertices, the mesh cells near each measuring plane, skin
// paths as vertex chains), so measuring a shape reads only a few thousand
// vertices (required_vertices()).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "body/body_evaluator.h"
#include "body/body_model.h"
#include "shape_from_measurements/measurement_catalogue.h"

namespace d3p {

class BodyMeasurer {
 public:
  // Precomputes on `model`'s rest mesh (keeping what it needs: the model may go).
  // A plane first cuts only the cells within about 1.5 cm of it at rest
  // (times `band_scale`; 1.2–6.5 cm by plane, the widest after a 2 cm band
  // inside them), and all the cells of its charts when the band's rim
  // changes side, so the values do not depend on the bands (tests hold
  // this over shapes from the fit's ±4σ box).
  explicit BodyMeasurer(const BodyModel& model, double band_scale = 1.0);

  // All 44 of a rest-pose body: `vertices` and `joints` (skeleton joint
  // positions) as BodyEvaluator gives them for θ = 0 and the shape's β (the
  // model's measurement offsets may depend on it); only
  // required_vertices() of `vertices` are read.
  MeasurementVector Measure(const std::vector<Eigen::Vector3d>& vertices,
                            const std::vector<Eigen::Vector3d>& joints,
                            const ShapeOffsetVector& beta) const;
  // The same, with each measurement's geometry.
  MeasurementVector Measure(const std::vector<Eigen::Vector3d>& vertices,
                            const std::vector<Eigen::Vector3d>& joints,
                            const ShapeOffsetVector& beta,
                            std::array<MeasurementGeometry, kNumMeasurements>* geometry) const;

  // The same from vertices of which only required_vertices() are current
  // (as the fit poses them): false, and `m` unset, when a section may leave
  // its band (a shape far outside the population); Measure() then needs
  // all the vertices.
  bool MeasureFromRequired(const std::vector<Eigen::Vector3d>& vertices,
                           const std::vector<Eigen::Vector3d>& joints,
                           const ShapeOffsetVector& beta, MeasurementVector* m) const;

  const std::vector<int>& required_vertices() const;

  static constexpr int kPlanes = 14;  // measuring planes: 13 girths and the hip calipers

 private:
  struct Impl;  // the precomputed topology, shared by copies (measurements.cc)
  std::shared_ptr<const Impl> impl_;
};

// Poses `evaluator` (of the measurer's model) at rest with `shape`'s α and β
// (its pose is ignored) and measures it.
MeasurementVector MeasureShape(
    const BodyMeasurer& measurer, BodyEvaluator* evaluator, const BodyParameters& shape,
    std::array<MeasurementGeometry, kNumMeasurements>* geometry = nullptr);

}  // namespace d3p
