// d3p shape …: the 44 tape measurements of a body shape.

#include <iomanip>
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "core/logging.h"

#include "apps/cli.h"
#include "apps/commands.h"
#include "body/anthropometry.h"
#include "body/body_files.h"
#include "body/default_model.h"
#include "core/error.h"
#include "core/file_io.h"
#include "iuv_render/body_preview.h"
#include "shape_from_measurements/measurements.h"
#include "shape_from_measurements/shape_fit.h"

#include <opencv2/imgcodecs.hpp>

namespace d3p::cli {

std::filesystem::path DefaultShapePriorPath() {
  if (const char* env = std::getenv("D3P_SHAPE_PRIOR")) return env;
  return std::filesystem::path(D3P_SOURCE_DIR_FOR_DATA) / "data" / "shape_prior.json";
}

ShapePrior LoadShapePrior(const std::string& path) {
  const std::filesystem::path p = path.empty() ? DefaultShapePriorPath() : std::filesystem::path(path);
  if (!path.empty() || std::filesystem::exists(p)) return ShapePrior::Read(p);
  D3P_LOG(kWarning) << "no shape prior at " << p << "; using a standard normal (run d3p shape learn-prior)";
  return ShapePrior::StandardNormal(kNumBoneScales + kNumShapeOffsets);
}

int RunShapeFit(int argc, char** argv) {
  Command command("shape fit", "Fit the body shape (alpha, beta) to tape measurements: global search, then NLopt BOBYQA");
  std::string sheet_path, ansur_path, subject, output, model_path, prior_path, method = "pso";
  ShapeFitOptions options;
  bool pictures = true;
  CLI::App& app = command.app();
  app.add_option("sheet", sheet_path, "Tape sheet (.json or .csv with units; docs/measurements.md)");
  app.add_option("--ansur", ansur_path, "An ANSUR II CSV file instead of a sheet (with --subject)");
  app.add_option("--subject", subject, "The subjectid of the --ansur row to fit");
  app.add_option("-o,--output", output, "Shape JSON to write (with the fit report)")->required();
  app.add_option("--model", model_path, "Body model (default: the built-in default model)");
  app.add_option("--prior", prior_path, "Shape prior (default: data/shape_prior.json, or $D3P_SHAPE_PRIOR)");
  app.add_option("--method", method, "Global search: pso, crs2, esch, isres, mlsl")->capture_default_str();
  app.add_option("--seed", options.seed, "Seed of the global search (written to the report)")->capture_default_str();
  app.add_option("--w1", options.measurement_weight, "Weight per mm of absolute residual")->capture_default_str();
  app.add_option("--w2", options.prior_weight, "Weight of the prior energy")->capture_default_str();
  app.add_option("--swarm", options.pso.swarm_size, "PSO particles")->capture_default_str();
  app.add_option("--iterations", options.pso.max_iterations, "PSO iteration limit")->capture_default_str();
  app.add_option("--local-evaluations", options.local_evaluations, "BOBYQA evaluation limit")->capture_default_str();
  app.add_flag("!--no-pictures", pictures, "Do not render <output>.png (front and side views)");
  return command.Run(argc, argv, [&] {
    options.method = ParseShapeFitMethod(method);
    if (sheet_path.empty() == ansur_path.empty()) ThrowInputError("shape fit", "", "give a tape sheet or --ansur FILE --subject ID");
    if (!ansur_path.empty() && subject.empty()) ThrowInputError("--subject", "", "--ansur needs --subject");
    const TapeSheet sheet = sheet_path.empty() ? ReadAnsurSubject(ansur_path, subject) : ReadTapeSheet(sheet_path);
    const std::vector<std::string> missing = sheet.MissingNames();
    if (!missing.empty()) {
      std::string list;
      for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
      std::cout << missing.size() << " of 44 measurements not given (skipped): " << list << "\n";
    }
    const BodyModel model = LoadBodyModel(model_path);
    const ShapePrior prior = LoadShapePrior(prior_path);
    const BodyMeasurer measurer(model);
    const ShapeFitReport r = FitShape(model, measurer, sheet, prior, options);
    nlohmann::json table = nlohmann::json::array();
    std::cout << std::left << std::setw(32) << "measurement" << std::right << std::setw(10) << "target" << std::setw(10) << "fitted"
              << std::setw(12) << "residual" << "   (mm)\n" << std::fixed << std::setprecision(1);
    for (int i = 0; i < kNumMeasurements; ++i) {
      const auto& target = sheet.mm[i];
      std::cout << std::left << std::setw(32) << Measurements()[i].name << std::right << std::setw(10)
                << (target ? std::to_string(static_cast<int>(std::lround(*target))) : std::string("-")) << std::setw(10) << r.fitted[i];
      if (target) std::cout << std::setw(12) << r.fitted[i] - *target;
      std::cout << "\n";
      table.push_back({{"measurement", Measurements()[i].name}, {"fitted_mm", r.fitted[i]},
                       {"target_mm", target ? nlohmann::json(*target) : nlohmann::json()},
                       {"residual_mm", target ? nlohmann::json(r.fitted[i] - *target) : nlohmann::json()}});
    }
    std::cout << std::setprecision(2) << "mean |residual| " << r.mean_abs_residual_mm << " mm, largest " << r.max_abs_residual_mm
              << " mm; E = " << r.energy << " (prior " << r.prior_energy << "); " << r.global_evaluations << " + " << r.local_evaluations
              << " evaluations in " << r.seconds << " s (" << r.stop_reason << ")\n";
    const nlohmann::json report = {{"source", sheet.source}, {"method", r.method}, {"seed", r.seed},
                                   {"w1", options.measurement_weight}, {"w2", options.prior_weight}, {"prior", prior.provenance},
                                   {"energy", r.energy}, {"prior_energy", r.prior_energy},
                                   {"mean_abs_residual_mm", r.mean_abs_residual_mm}, {"max_abs_residual_mm", r.max_abs_residual_mm},
                                   {"evaluations", {{"global", r.global_evaluations}, {"local", r.local_evaluations}}},
                                   {"seconds", r.seconds}, {"stop", r.stop_reason}, {"measurements", table}};
    WriteShapeFile(output, r.shape, report);
    std::cout << "wrote " << output << "\n";
    if (pictures) {
      auto context = OffscreenContext::Create(64, 64);
      BodyParameters shape = r.shape;
      const std::vector<PreviewFrame> frames = {{shape, 0, 0, "front"}, {shape, 90, 0, "side"}};
      const cv::Mat sheet_image = RenderBodyContactSheet(context.get(), model, frames);
      std::vector<unsigned char> png;
      cv::imencode(".png", sheet_image, png);
      const std::filesystem::path picture = std::filesystem::path(output).replace_extension(".png");
      WriteFileAtomic(picture, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
      std::cout << "wrote " << picture << "\n";
    }
    command.WriteEffectiveConfigBeside(output);
  });
}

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
