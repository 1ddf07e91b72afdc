#include "shape_from_measurements/measurement_catalogue.h"

namespace d3p {

const std::array<MeasurementInfo, kNumMeasurements>& Measurements() {
  return kMeasurementCatalogue;
}

int FindMeasurement(std::string_view name) {
  for (int i = 0; i < kNumMeasurements; ++i) {
    if (name == kMeasurementCatalogue[i].name) return i;
  }
  return -1;
}

std::string MeasurementNameList() {
  std::string s;
  for (const auto& m : kMeasurementCatalogue) s += (s.empty() ? "" : ", ") + std::string(m.name);
  return s;
}

}  // namespace d3p
