// d3p shape …: the 44 tape measurements of a body shape.

#include <iomanip>
#include <iostream>

#include "apps/cli.h"
#include "apps/commands.h"
#include "body/anthropometry.h"
#include "body/body_files.h"
#include "body/default_model.h"
#include "shape_from_measurements/measurements.h"

namespace d3p::cli {

int RunShapeMeasure(int argc, char** argv) {
  Command command("shape measure", "Print the 44 tape measurements (mm, ANSUR II names) of a body shape");
  std::string shape_path, model_path;
  bool compare = false;
  command.app().add_option("shape", shape_path, "Shape JSON {\"alpha\": [8], \"beta\": [26]} (default: the mean shape)");
  command.app().add_option("--model", model_path, "Body model (default: the built-in default model)");
  command.app().add_flag("--ansur", compare, "Also print the ANSUR II means of the shared data (both sexes pooled)");
  return command.Run(argc, argv, [&] {
    const BodyModel model = LoadBodyModel(model_path);
    BodyParameters shape;
    if (!shape_path.empty()) ReadShapeFile(shape_path, &shape);
    const BodyMeasurer measurer(model);
    BodyEvaluator evaluator(model);
    const MeasurementVector m = MeasureShape(measurer, &evaluator, shape);
    std::map<std::string, double> means;
    if (compare) {
      std::vector<std::string> names;
      for (const auto& info : Measurements()) names.push_back(info.name);
      const auto dir = ConfiguredDataDir() / "ansur2";
      means = AnsurPooledMeans({dir / "ANSUR_II_MALE_Public.shared.csv", dir / "ANSUR_II_FEMALE_Public.shared.csv"}, names);
    }
    static const char* kTypes[] = {"height", "girth", "length", "breadth"};
    std::cout << std::left << std::setw(32) << "measurement" << std::setw(9) << "type" << std::right << std::setw(10) << "mm";
    if (compare) std::cout << std::setw(12) << "ANSUR mean" << std::setw(10) << "diff";
    std::cout << "\n" << std::fixed << std::setprecision(1);
    for (int i = 0; i < kNumMeasurements; ++i) {
      const MeasurementInfo& info = Measurements()[i];
      std::cout << std::left << std::setw(32) << info.name << std::setw(9) << kTypes[static_cast<int>(info.type)] << std::right
                << std::setw(10) << m[i];
      if (compare) std::cout << std::setw(12) << means.at(info.name) << std::setw(10) << m[i] - means.at(info.name);
      std::cout << "\n";
    }
  });
}

}  // namespace d3p::cli
