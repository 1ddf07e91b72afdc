// d3p shape …: the 44 tape measurements of a body shape.

#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <thread>

#include "apps/cli.h"
#include "apps/commands.h"
#include "body/body_files.h"
#include "body/model_location.h"
#include "core/ansur.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/image_files.h"
#include "core/logging.h"
#include "core/progress.h"
#include "iuv_render/body_preview.h"
#include "shape_from_measurements/batch_fit.h"
#include "shape_from_measurements/measurements.h"
#include "shape_from_measurements/shape_fit.h"
#include "shape_from_measurements/tape_sheet.h"

namespace d3p::cli {

// The shared split's two files, men first (--ansur-dir, else the configured data folder).
std::array<std::filesystem::path, 2> AnsurFiles(const std::string& dir) {
  return AnsurSharedFiles(dir.empty() ? ConfiguredDataDir() / "ansur2"
                                      : std::filesystem::path(dir));
}

// `limit` subjects evenly spaced through the file (0: all): subject
// ⌊i·N/limit⌋, or with `midpoints` ⌊(i + ½)·N/limit⌋ — never the same ones
// while N/limit ≥ 2, so `shape evaluate` tests on subjects a subsampled
// `learn-prior` did not learn from.
std::vector<std::pair<std::string, TapeSheet>> Subsample(
    std::vector<std::pair<std::string, TapeSheet>> all, int limit, bool midpoints = false) {
  if (limit <= 0 || limit >= static_cast<int>(all.size())) return all;
  std::vector<std::pair<std::string, TapeSheet>> out;
  const double step = static_cast<double>(all.size()) / limit;
  for (int i = 0; i < limit; ++i)
    out.push_back(std::move(all[static_cast<size_t>((i + (midpoints ? 0.5 : 0.0)) * step)]));
  return out;
}

// The fit's options, shared by fit, learn-prior and evaluate; `method` is parsed after CLI11 has
// run.
void AddShapeFitOptions(CLI::App& app, ShapeFitOptions* options, std::string* method) {
  app.add_option("--method", *method, "Global search: pso, crs2, esch, isres, mlsl")
      ->capture_default_str();
  app.add_option(
         "--seed", options->seed,
         "Seed of the global search (subject i of a batch: seed + i; written to the report)")
      ->capture_default_str();
  app.add_option("--w1", options->measurement_weight, "Weight per mm of absolute residual")
      ->capture_default_str();
  app.add_option("--w2", options->prior_weight, "Weight of the prior energy")
      ->capture_default_str();
  app.add_option("--swarm", options->pso.swarm_size, "PSO particles")->capture_default_str();
  app.add_option("--iterations", options->pso.max_iterations, "PSO iteration limit")
      ->capture_default_str();
  app.add_option("--local-evaluations", options->local_evaluations, "BOBYQA evaluation limit")
      ->capture_default_str();
  app.add_flag(
      "--sex-neutral", [options](std::int64_t) { options->use_sheet_sex = false; },
      "Fit the sex like any other direction even where the sheet gives it "
      "(docs/measurements.md, \"The sex\")");
  app.add_option("--bound", options->bound,
                 "Search box: |alpha_k/sigma_k|, |beta_k/sigma_k| at most this")
      ->capture_default_str()
      ->check(CLI::Range(0.5, kExtremeShapeBoxSigmas));
}

int RunShapeFit(int argc, char** argv) {
  Command command("shape fit",
                  "Fit the body shape (alpha, beta) to tape measurements: global search, then "
                  "Levenberg-Marquardt and NLopt BOBYQA");
  std::string sheet_path, ansur_path, subject, output, model_path, prior_path, method = "pso";
  ShapeFitOptions options;
  bool pictures = true;
  CLI::App& app = command.app();
  app.add_option("sheet", sheet_path,
                 "Tape sheet (.json or .csv with units; docs/measurements.md)");
  app.add_option("--ansur", ansur_path, "An ANSUR II CSV file instead of a sheet (with --subject)");
  app.add_option("--subject", subject, "The subjectid of the --ansur row to fit");
  app.add_option("-o,--output", output, "Shape JSON to write (with the fit report)")->required();
  AddModelOption(app, &model_path);
  app.add_option(
      "--prior", prior_path,
      "Shape prior (default: $D3P_SHAPE_PRIOR, else share/d3p/shape_prior.json beside the binary)");
  AddShapeFitOptions(app, &options, &method);
  app.add_flag("!--no-pictures", pictures, "Do not render <output>.png (front and side views)");
  return command.Run(argc, argv, [&] {
    options.method = ParseShapeFitMethod(method);
    if (sheet_path.empty() == ansur_path.empty())
      ThrowInputError("shape fit", "", "give a tape sheet or --ansur FILE --subject ID");
    if (!ansur_path.empty() && subject.empty())
      ThrowInputError("--subject", "", "--ansur needs --subject");
    const TapeSheet sheet =
        sheet_path.empty() ? ReadAnsurSubject(ansur_path, subject) : ReadTapeSheet(sheet_path);
    const std::vector<std::string> missing = sheet.MissingNames();
    if (!missing.empty()) {
      std::string list;
      for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
      std::cout << missing.size() << " of 44 measurements not given (skipped): " << list << "\n";
    }
    const BodyModel model = LoadBodyModel(model_path);
    const ShapePrior prior = LoadShapePrior(prior_path);
    const BodyMeasurer measurer(model);
    const ShapeFitSummary r = FitShape(model, measurer, sheet, prior, options);
    nlohmann::json table = nlohmann::json::array();
    std::cout << std::left << std::setw(32) << "measurement" << std::right << std::setw(10)
              << "target" << std::setw(10) << "fitted" << std::setw(12) << "residual"
              << "   (mm)\n"
              << std::fixed << std::setprecision(1);
    for (int i = 0; i < kNumMeasurements; ++i) {
      const auto& target = sheet.mm[i];
      std::cout << std::left << std::setw(32) << Measurements()[i].name << std::right
                << std::setw(10)
                << (target ? std::to_string(static_cast<int>(std::lround(*target)))
                           : std::string("-"))
                << std::setw(10) << r.fitted[i];
      if (target) std::cout << std::setw(12) << r.fitted[i] - *target;
      std::cout << "\n";
      table.push_back(
          {{"measurement", Measurements()[i].name},
           {"fitted_mm", r.fitted[i]},
           {"target_mm", target ? nlohmann::json(*target) : nlohmann::json()},
           {"residual_mm", target ? nlohmann::json(r.fitted[i] - *target) : nlohmann::json()}});
    }
    std::cout << r.BriefReport() << "\n";
    nlohmann::json sex = nlohmann::json::object();
    if (const int k = model.SexDirection(); k >= 0) {
      const ShapeParameter& p = model.beta[k];
      const double value = r.shape.beta[k];
      const bool held = options.use_sheet_sex && sheet.sex.has_value();
      // 0 a woman, 1 a man: where the fitted value lies between the two.
      const double maleness = (value - p.female) / (p.male - p.female);
      sex = {{"sheet", sheet.sex ? nlohmann::json(SexName(*sheet.sex)) : nlohmann::json()},
             {"held", held},
             {"beta", value},
             {"female_to_male", maleness}};
      std::cout << "sex: "
                << (held ? std::string("held at the sheet's (") + SexName(*sheet.sex) + ")"
                         : "fitted")
                << ", " << std::setprecision(2) << maleness << " of the way from female to male\n";
    }
    if (!r.IsSolutionUsable())
      throw Error(sheet.source + ": the shape fit failed (" + r.message + "); nothing written");
    const nlohmann::json report = {
        {"source", sheet.source},
        {"method", r.method},
        {"seed", r.seed},
        {"w1", options.measurement_weight},
        {"w2", options.prior_weight},
        {"prior", prior.provenance},
        {"energy", r.energy},
        {"prior_energy", r.prior_energy},
        {"mean_abs_residual_mm", r.mean_abs_residual_mm},
        {"max_abs_residual_mm", r.max_abs_residual_mm},
        {"evaluations", {{"global", r.global_evaluations}, {"local", r.local_evaluations}}},
        {"seconds", r.seconds},
        {"termination", TerminationName(r.termination)},
        {"stop", r.message},
        {"sex", sex},
        {"measurements", table}};
    WriteShapeFile(output, r.shape, report);
    std::cout << "wrote " << output << "\n";
    if (pictures) {
      auto context = OffscreenContext::Create(64, 64);
      BodyParameters shape = r.shape;
      const std::vector<PreviewFrame> frames = {{shape, 0, 0, "front", {}},
                                                {shape, 90, 0, "side", {}}};
      const cv::Mat sheet_image = RenderBodyContactSheet(context.get(), model, frames);
      const std::filesystem::path picture = std::filesystem::path(output).replace_extension(".png");
      WritePng(picture, sheet_image);
      std::cout << "wrote " << picture << "\n";
    }
    command.WriteEffectiveConfigBeside(output);
  });
}

int RunShapeLearnPrior(int argc, char** argv) {
  Command command("shape learn-prior",
                  "Fit every subject of the shared ANSUR II split, then a Gaussian mixture over "
                  "their shapes (EM)");
  std::string ansur_dir, output = "data/shape_prior.json", model_path;
  int components = 6, threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency())),
      limit = 0;
  ShapeFitOptions options;
  CLI::App& app = command.app();
  app.add_option("--ansur-dir", ansur_dir,
                 "Folder of the ANSUR II split (default: $D3P_DATA_DIR/ansur2)");
  app.add_option("-o,--output", output, "Prior file to write")->capture_default_str();
  AddModelOption(app, &model_path);
  app.add_option("--components", components, "Mixture components")
      ->capture_default_str()
      ->check(CLI::Range(1, 32));
  std::string method = "pso";
  AddShapeFitOptions(app, &options, &method);
  app.add_option("--threads", threads, "Fitting threads")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--max-subjects", limit,
                 "Per file, at most this many subjects, evenly spaced (0: all)")
      ->capture_default_str();
  return command.Run(argc, argv, [&] {
    options.method = ParseShapeFitMethod(method);
    const BodyModel model = LoadBodyModel(model_path);
    const BodyMeasurer measurer(model);
    std::vector<std::pair<std::string, TapeSheet>> subjects;
    for (const auto& file : AnsurFiles(ansur_dir)) {
      for (auto& s : Subsample(ReadAnsurSubjects(file), limit)) subjects.push_back(std::move(s));
    }
    ProgressReporter progress(command.Progress(), "fitting", static_cast<int64_t>(subjects.size()));
    // The fits that teach the prior use none but a weak standard normal.
    const std::vector<SubjectFit> fits = FitSubjects(
        model, measurer, subjects, ShapePrior::StandardNormal(kNumBoneScales + kNumShapeOffsets),
        options, threads, [&] { progress.Advance(); });
    progress.Finish();
    std::vector<Eigen::VectorXd> samples;
    double residual = 0;
    for (const auto& f : fits) {
      samples.push_back(StandardisedFromShape(model, f.fit.shape));
      residual += f.fit.mean_abs_residual_mm / fits.size();
    }
    ShapePrior prior = ShapePrior::Fit(samples, components, options.seed);
    std::ostringstream how;
    how << "d3p shape learn-prior --components " << components << " --seed " << options.seed
        << (limit ? " --max-subjects " + std::to_string(limit) : std::string()) << ": "
        << fits.size()
        << " ANSUR II subjects (shared split, both sexes) fitted with a standard normal prior "
           "(mean |residual| "
        << std::fixed << std::setprecision(2) << residual << " mm), then EM";
    prior.provenance = how.str();
    prior.Write(output);
    std::cout << how.str() << "\nwrote " << output << " (" << components
              << " components, mean log-likelihood " << prior.log_likelihood() << ")\n";
  });
}

int RunShapeEvaluate(int argc, char** argv) {
  Command command("shape evaluate",
                  "Fit ANSUR II subjects of each sex and write the accuracy tables (markdown)");
  std::string ansur_dir, output = "docs/shape_accuracy.md", model_path, prior_path;
  int per_sex = 500, threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  ShapeFitOptions options;
  CLI::App& app = command.app();
  app.add_option("--ansur-dir", ansur_dir,
                 "Folder of the ANSUR II split (default: $D3P_DATA_DIR/ansur2)");
  app.add_option("-o,--output", output, "Markdown file to write")->capture_default_str();
  AddModelOption(app, &model_path);
  app.add_option("--prior", prior_path, "Shape prior (default: the installed one)");
  app.add_option("--per-sex", per_sex,
                 "Subjects of each sex, evenly spaced through the file (between learn-prior's)")
      ->capture_default_str();
  std::string method = "pso";
  AddShapeFitOptions(app, &options, &method);
  app.add_option("--threads", threads, "Fitting threads")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  return command.Run(argc, argv, [&] {
    options.method = ParseShapeFitMethod(method);
    const BodyModel model = LoadBodyModel(model_path);
    const BodyMeasurer measurer(model);
    const ShapePrior prior = LoadShapePrior(prior_path);
    const auto files = AnsurFiles(ansur_dir);
    const auto men = Subsample(ReadAnsurSubjects(files[0]), per_sex, true),
               women = Subsample(ReadAnsurSubjects(files[1]), per_sex, true);
    ProgressReporter progress(command.Progress(), "fitting",
                              static_cast<int64_t>(men.size() + women.size()));
    const auto tick = [&] { progress.Advance(); };
    const std::vector<SubjectFit> fit_men =
        FitSubjects(model, measurer, men, prior, options, threads, tick);
    const std::vector<SubjectFit> fit_women =
        FitSubjects(model, measurer, women, prior, options, threads, tick);
    progress.Finish();
    std::ostringstream how;
    how << "Made by `d3p shape evaluate --per-sex " << per_sex << " --seed " << options.seed
        << "` with the prior: " << prior.provenance << ". Method "
        << ShapeFitMethodName(options.method)
        << " + LM + BOBYQA, w1 = " << options.measurement_weight
        << ", w2 = " << options.prior_weight
        << "; all 44 measurements of each subject given; absolute residuals in mm.";
    const std::string report = "# Shape from measurements: accuracy on ANSUR II\n\n" +
                               AccuracyReport(fit_men, fit_women, how.str());
    WriteFileAtomic(output, report);
    std::cout << report << "wrote " << output << "\n";
  });
}

int RunShapePictures(int argc, char** argv) {
  Command command(
      "shape pictures",
      "Draw each measurement's tape path or caliper points on a body: <dir>/measure_<name>.png");
  std::string model_path, out = "docs/images";
  ShapeOption shape_option;
  shape_option.Add(command.app(), "shape", "Shape JSON (default: the mean shape)");
  AddModelOption(command.app(), &model_path);
  command.app().add_option("-o,--output", out, "Folder")->capture_default_str();
  return command.Run(argc, argv, [&] {
    const BodyModel model = LoadBodyModel(model_path);
    const BodyParameters shape = shape_option.Read(model);
    const BodyMeasurer measurer(model);
    BodyEvaluator evaluator(model);
    std::array<MeasurementGeometry, kNumMeasurements> geometry;
    const MeasurementVector m = MeasureShape(measurer, &evaluator, shape, &geometry);
    auto context = OffscreenContext::Create(64, 64);
    BodyPreviewOptions options;
    options.tile_width = 220;
    options.tile_height = 340;
    options.focal_px = 320;
    for (int i = 0; i < kNumMeasurements; ++i) {
      const MeasurementGeometry& g = geometry[i];
      auto draw = [&](cv::Mat& tile, const Camera& camera) {
        std::vector<cv::Point> points;
        for (const auto& p : g.points) {
          const Eigen::Vector2d px = ProjectWorldPoint(camera, p);
          points.emplace_back(static_cast<int>(std::lround(px.x() * 16)),
                              static_cast<int>(std::lround(px.y() * 16)));
        }
        const cv::Scalar red(30, 30, 220);
        cv::polylines(tile, points, g.kind == MeasurementGeometry::kLoop, red, 2, cv::LINE_AA, 4);
        if (g.kind == MeasurementGeometry::kCaliper) {
          for (const auto& p : points) cv::circle(tile, p, 4 * 16, red, 2, cv::LINE_AA, 4);
        }
      };
      std::ostringstream label;
      label << std::fixed << std::setprecision(0) << m[i] << " mm";
      std::vector<PreviewFrame> frames = {{shape, 0, 0, Measurements()[i].name, draw},
                                          {shape, 90, 0, label.str(), draw}};
      const cv::Mat sheet = RenderBodyContactSheet(context.get(), model, frames, options);
      WritePng(
          std::filesystem::path(out) / ("measure_" + std::string(Measurements()[i].name) + ".png"),
          sheet);
    }
    std::cout << "wrote " << kNumMeasurements << " pictures to " << out << "\n";
  });
}

int RunShapeMeasure(int argc, char** argv) {
  Command command("shape measure",
                  "Print the 44 tape measurements (mm, ANSUR II names) of a body shape");
  std::string model_path;
  bool compare = false;
  ShapeOption shape_option;
  shape_option.Add(command.app(), "shape", ShapeJsonForm() + " (default: the mean shape)");
  AddModelOption(command.app(), &model_path);
  command.app().add_flag("--ansur", compare,
                         "Also print the ANSUR II means of the shared data (both sexes pooled)");
  bool markdown = false;
  command.app().add_flag(
      "--markdown", markdown,
      "Print a Markdown table with each measurement's definition (docs/measurements.md)");
  return command.Run(argc, argv, [&] {
    const BodyModel model = LoadBodyModel(model_path);
    const BodyParameters shape = shape_option.Read(model);
    const BodyMeasurer measurer(model);
    BodyEvaluator evaluator(model);
    const MeasurementVector m = MeasureShape(measurer, &evaluator, shape);
    const TapeSheet means = compare ? AnsurMeanSheet(ConfiguredDataDir() / "ansur2") : TapeSheet{};
    static const char* kTypes[] = {"height", "girth", "length", "breadth"};
    if (markdown) {
      std::cout << "| measurement | type | definition on the model | this body (mm) |"
                << (compare ? " ANSUR II mean (mm) | difference |" : "") << "\n|---|---|---|---:|"
                << (compare ? "---:|---:|" : "") << "\n"
                << std::fixed << std::setprecision(1);
      for (int i = 0; i < kNumMeasurements; ++i) {
        const MeasurementInfo& info = Measurements()[i];
        std::cout << "| " << info.name << " | " << kTypes[static_cast<int>(info.type)] << " | "
                  << info.definition << " | " << m[i] << " |";
        if (compare)
          std::cout << " " << *means.mm[i] << " | " << std::showpos << m[i] - *means.mm[i]
                    << std::noshowpos << " |";
        std::cout << "\n";
      }
      return;
    }
    std::cout << std::left << std::setw(32) << "measurement" << std::setw(9) << "type" << std::right
              << std::setw(10) << "mm";
    if (compare) std::cout << std::setw(12) << "ANSUR mean" << std::setw(10) << "diff";
    std::cout << "\n" << std::fixed << std::setprecision(1);
    for (int i = 0; i < kNumMeasurements; ++i) {
      const MeasurementInfo& info = Measurements()[i];
      std::cout << std::left << std::setw(32) << info.name << std::setw(9)
                << kTypes[static_cast<int>(info.type)] << std::right << std::setw(10) << m[i];
      if (compare)
        std::cout << std::setw(12) << *means.mm[i] << std::setw(10) << m[i] - *means.mm[i];
      std::cout << "\n";
    }
  });
}

}  // namespace d3p::cli
