// d3p render: labels of the body for every camera and frame.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <thread>

#include "apps/cli.h"
#include "apps/commands.h"
#include "body/body_files.h"
#include "body/model_location.h"
#include "core/camera_formats.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/image_files.h"
#include "core/logging.h"
#include "core/memory_tuning.h"
#include "core/output_folder.h"
#include "core/version.h"
#include "iuv_render/label_set.h"
#include "iuv_render/label_writer.h"

namespace d3p::cli {
namespace {

// Before anything is rendered: the label sets in memory at once must fit.
void RefuseLabelsBeyondMemory(const std::vector<Camera>& cameras, const LabelSetOptions& options,
                              int sets_in_flight, int writers, const std::string& size) {
  const LabelMemory memory = EstimateLabelMemory(cameras, options);
  const std::uint64_t needed = memory.per_set * static_cast<std::uint64_t>(sets_in_flight) +
                               memory.shared,
                      available = AvailableMemoryBytes();
  if (needed <= available) return;
  constexpr double kMiB = 1 << 20;
  char text[320];
  std::snprintf(text, sizeof(text),
                "the labels need about %.0f MiB (%d label sets of %.0f MiB in memory at once "
                "with --writers %d, and %.0f MiB for the lenses), more than the %.0f MiB free: "
                "lower --size, or --writers",
                needed / kMiB, sets_in_flight, memory.per_set / kMiB, writers, memory.shared / kMiB,
                available / kMiB);
  ThrowInputError("--size", "", text, size);
}

// Everything every label set of the run depends on (each set adds its camera, pose and light):
// the options that can change its bytes, in one canonical form, and the digests of the inputs.
nlohmann::json RenderRunParts(const Command& command, const LabelSetOptions& options,
                              const std::vector<Camera>& cameras,
                              const std::filesystem::path& model_file,
                              const std::string& shape_file, const std::string& texture,
                              const std::string& background) {
  nlohmann::json keyed =
      command.OptionsForKey({"cameras", "poses", "model", "shape", "out", "texture", "background",
                             "writers", "preview", "verify", "allow-extreme"});
  const unsigned kinds = options.kinds;
  keyed["labels"] = LabelKindsList(kinds);  // "all" and any order of the same kinds are one
  const bool rgb = kinds & kLabelRgb;
  if (!(kinds & kLabelHeatmaps)) keyed.erase("sigma");
  if (!(kinds & (kLabelPof | kLabelPofLimbs))) keyed.erase("pof-region");
  if (!(kinds & kLabelIuv)) keyed.erase("iuv-order");
  if (!rgb) {
    for (const char* shading : {"chart-colors", "light-jitter"}) keyed.erase(shading);
  }
  if (!rgb || keyed.value("light-jitter", 0.0) == 0) keyed.erase("seed");
  const bool distorted = std::any_of(cameras.begin(), cameras.end(), [](const Camera& c) {
    return c.model != DistortionModel::kNone;
  });
  if (!distorted) keyed.erase("oversample");
  auto digest_of = [](const std::string& path) {
    return path.empty() ? nlohmann::json() : nlohmann::json(HashFile(path).xxh3);
  };
  return {{"d3p_version", kVersion},
          {"command", "render"},
          {"options", keyed},
          {"inputs",
           {{"model", HashFile(model_file).xxh3},
            {"shape", digest_of(shape_file)},
            {"texture", rgb ? digest_of(texture) : nlohmann::json()},
            {"background", rgb ? digest_of(background) : nlohmann::json()}}}};
}

}  // namespace

int RunRender(int argc, char** argv) {
  Command command(
      "render",
      "Render labels (IUV, mask, POF, heatmaps, depth, RGB, face ids) for every camera and pose");
  std::string cameras_path, poses_path, model_path, out, size,
      labels = "all", pof_region = "charts", iuv_order = "rgb";
  std::string background;
  bool preview = false, chart_colors = false;
  LabelSetOptions options;
  CLI::App& app = command.app();
  app.add_option("--cameras", cameras_path, "Calibration (any format d3p reads)")->required();
  app.add_option(
         "--poses", poses_path,
         "poses.jsonl: one θ (45 numbers) per line, optionally {\"frame\": id, \"pose\": [...]}")
      ->required();
  AddModelOption(app, &model_path);
  ShapeOption shape;
  shape.Add(app, "--shape", ShapeJsonForm());
  app.add_option("--out", out, "Output folder: one subfolder per camera")->required();
  app.add_option("--size", size, "Image size WxH (intrinsics scaled from the calibration's size)");
  app.add_option("--labels", labels,
                 "Comma-separated: iuv, mask, pof, poflimbs, heatmaps, depth, rgb, faceid, all")
      ->capture_default_str();
  app.add_option("--sigma", options.heatmap_sigma_px, "Heatmap Gaussian sigma in pixels")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 99.0));
  app.add_option("--pof-region", pof_region, "POF pixels: charts or radius (docs/labels.md)")
      ->capture_default_str()
      ->check(CLI::IsMember({"charts", "radius"}));
  app.add_option(
         "--iuv-order", iuv_order,
         "IUV PNG channels: rgb (R=I, G=U, B=V) or detectron (legacy _IUV.png: B=I, G=U, R=V)")
      ->capture_default_str()
      ->check(CLI::IsMember({"rgb", "detectron"}));
  app.add_option("--oversample", options.render.oversample,
                 "Distorted cameras: pinhole pixels per output pixel")
      ->capture_default_str()
      ->check(CLI::Range(1, 8));
  app.add_flag("--chart-colors", chart_colors, "RGB: colour by chart instead of skin");
  app.add_option("--background", background,
                 "RGB: composite over this image (background replacement)");
  std::string texture;
  double light_jitter_deg = 0;
  unsigned seed = 1;
  app.add_option("--texture", texture,
                 "RGB: texture in the DensePose atlas layout (6 x 4 tiles, e.g. 1200x800)");
  app.add_option(
         "--light-jitter", light_jitter_deg,
         "RGB: random light direction per label set, up to this many degrees off the camera axis")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 89.0));
  app.add_option("--seed", seed,
                 "Seed of the light jitter (recorded in the effective configuration)")
      ->capture_default_str();
  app.add_flag("--preview", preview, "Also write <out>/preview_<camera>.png for the first frame");
  std::string backend = "cpu";
  app.add_option(
         "--backend", backend,
         "Rasteriser: cpu (fast) or osmesa (OpenGL via llvmpipe); the same labels (docs/labels.md)")
      ->capture_default_str()
      ->check(CLI::IsMember({"cpu", "osmesa"}));
  int writers = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  app.add_option(
         "--writers", writers,
         "Threads encoding and writing files while the next labels render (0: write in line)")
      ->capture_default_str()
      ->check(CLI::Range(0, 64));
  std::string verify;
  AddCompletionCheckOption(app, &verify);
  return command.Run(argc, argv, [&] {
    options.kinds = ParseLabelKinds(labels);
    options.pof.region = pof_region == "radius" ? PofRegion::kRadius : PofRegion::kCharts;
    options.iuv_order =
        iuv_order == "detectron" ? IuvChannelOrder::kDetectron : IuvChannelOrder::kRgb;
    options.shading.chart_colors = chart_colors;
    options.render.backend = backend == "osmesa" ? LabelBackend::kOsMesa : LabelBackend::kCpu;
    // The preview shows POF, heatmaps and RGB: computed for its frame, written only when asked for.
    LabelSetOptions preview_options = options;
    preview_options.kinds |= kLabelPof | kLabelHeatmaps | kLabelRgb;
    std::string why;
    if (!options.Check(&why)) throw Error("render: " + why);
    std::vector<Camera> cameras = ReadCameras(cameras_path);
    CheckCameraNames(cameras, cameras_path, CameraNameUse::kFolder);
    if (!size.empty()) {
      int w = 0, h = 0, end = 0;
      if (size.find_first_not_of("0123456789x") != std::string::npos ||
          std::sscanf(size.c_str(), "%dx%d%n", &w, &h, &end) != 2 ||
          end != static_cast<int>(size.size()) || w < 16 || h < 16 || w > 8192 || h > 8192) {
        ThrowInputError("--size", size, "expected WxH, whole numbers of pixels, 16..8192 each");
      }
      for (Camera& c : cameras) {
        const double sx = static_cast<double>(w) / c.width, sy = static_cast<double>(h) / c.height;
        c.fx *= sx;
        c.fy *= sy;
        c.cx = (c.cx + 0.5) * sx - 0.5;  // pixel centres at integers
        c.cy = (c.cy + 0.5) * sy - 0.5;
        c.width = w;
        c.height = h;
      }
    }
    if (!texture.empty()) {
      options.shading.atlas = cv::imread(texture, cv::IMREAD_COLOR);
      if (options.shading.atlas.empty())
        ThrowInputError(texture, "", "not an image OpenCV can read");
      if (!options.Check(&why)) ThrowInputError(texture, "", why);
    }
    cv::Mat background_image;
    if (!background.empty()) {
      background_image = cv::imread(background, cv::IMREAD_COLOR);
      if (background_image.empty()) ThrowInputError(background, "", "not an image OpenCV can read");
    }
    const std::filesystem::path model_file =
        model_path.empty() ? DefaultBodyModelPath() : std::filesystem::path(model_path);
    const BodyModel model = model_path.empty() ? LoadDefaultBodyModel() : LoadBodyModel(model_file);
    const BodyParameters parameters = shape.Read(model);
    const std::vector<PoseFrame> frames = ReadPosesJsonl(poses_path);
    const Skeleton& skeleton = Skeleton::Default();

    RefuseLabelsBeyondMemory(cameras, preview ? preview_options : options,
                             AsyncLabelWriter::SetsInFlight(writers), writers,
                             size.empty() ? "the calibration's" : size);
    OutputFolder folder(out, {*kCompletionCheckNames.Parse(verify), "d3p render"});
    const std::vector<std::string> differences = folder.BeginRun(
        RenderRunParts(command, options, cameras, model_file, shape.path, texture, background));
    if (!differences.empty()) {
      std::string list;
      for (const std::string& d : differences) list += "\n  " + d;
      D3P_LOG(kInfo) << out << ": the last run here had other options or inputs; its label sets "
                     << "are made again:" << list;
    }
    command.WriteEffectiveConfigBeside(
        out, {{"d3p_run_key", folder.run_key()}, {"d3p_state", "incomplete"}});

    // The OpenGL context only where OSMesa renders (the preview's shading is computed from the
    // labels).
    auto context = options.render.backend == LabelBackend::kOsMesa
                       ? OffscreenContext::Create(64, 64)
                       : nullptr;
    LabelRenderer renderer(context.get());
    // After the folder: destroyed first, its last writes still record into the folder.
    AsyncLabelWriter writer(writers);
    BodyEvaluator evaluator(model);
    ProgressReporter progress(command.Progress(), "render",
                              static_cast<int64_t>(frames.size() * cameras.size()));
    int written = 0, skipped = 0, clamped = 0;
    std::string first_clamped;  // where, which DOF, by how much
    std::map<UnitState, int> redone;
    for (size_t f = 0; f < frames.size(); ++f) {
      BodyParameters p = parameters;
      p.pose = skeleton.Clamp(frames[f].pose);
      if (p.pose != frames[f].pose && clamped++ == 0) {
        int dof = 0;
        while (p.pose[dof] == frames[f].pose[dof]) ++dof;
        char text[160];
        std::snprintf(text, sizeof(text), "frame %s: %s = %.3g rad, limits [%.3g, %.3g]",
                      frames[f].frame.c_str(), skeleton.DofName(dof).c_str(), frames[f].pose[dof],
                      skeleton.lower()[dof], skeleton.upper()[dof]);
        first_clamped = text;
      }
      bool evaluated = false;
      for (size_t c = 0; c < cameras.size(); ++c) {
        const Camera& camera = cameras[c];
        const std::filesystem::path dir = std::filesystem::path(out) / camera.name;
        const bool want_preview = preview && f == 0;
        LabelSetOptions frame_options = want_preview ? preview_options : options;
        if (light_jitter_deg > 0) {
          // Uniform over the cap of directions within the angle of the camera axis (toward the
          // camera), drawn from the seed, the frame's id and the camera's name: the same however
          // the run is resumed, the frames subset or the cameras ordered.
          const std::uint64_t frame_hash = Hash64(frames[f].frame),
                              camera_hash = Hash64(camera.name);
          std::seed_seq set_seed{
              seed, static_cast<unsigned>(frame_hash), static_cast<unsigned>(frame_hash >> 32),
              static_cast<unsigned>(camera_hash), static_cast<unsigned>(camera_hash >> 32)};
          std::mt19937 rng(set_seed);
          std::uniform_real_distribution<double> unit(0, 1);
          const double cos_max = std::cos(light_jitter_deg * 3.14159265358979 / 180);
          const double z = cos_max + (1 - cos_max) * unit(rng),
                       phi = 2 * 3.14159265358979 * unit(rng);
          const double r = std::sqrt(1 - z * z);
          frame_options.shading.light_cam =
              Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), -z);
        }
        const std::string unit = camera.name + "/" + frames[f].frame;
        const Eigen::Vector3d& light = frame_options.shading.light_cam;
        const std::string key = folder.UnitKey(
            {{"camera", SerializeCamerasJson({camera})},
             {"frame", frames[f].frame},
             {"alpha", std::vector<double>(p.alpha.data(), p.alpha.data() + p.alpha.size())},
             {"beta", std::vector<double>(p.beta.data(), p.beta.data() + p.beta.size())},
             {"pose", std::vector<double>(p.pose.data(), p.pose.data() + p.pose.size())},
             {"light", {light.x(), light.y(), light.z()}}});
        const UnitCheck state = folder.Check(unit, key);
        if (state.complete() && !want_preview) {
          ++skipped;
          progress.Advance();
          continue;
        }
        if (!evaluated) {
          evaluator.Evaluate(p);
          evaluated = true;
        }
        std::unique_ptr<LabelSet> set = writer.FreeSet();
        ComputeLabelSet(&renderer, camera, model, evaluator, frame_options, set.get());
        if (!background_image.empty() && !set->rgb.empty())
          set->rgb = CompositeOverBackground(set->rgb, set->images.mask, background_image);
        if (want_preview) {
          WritePng(std::filesystem::path(out) / ("preview_" + camera.name + ".png"),
                   LabelPreview(*set));
        }
        if (state.complete()) {  // rendered for the preview only
          ++skipped;
          progress.Advance();
          continue;
        }
        if (state.state != UnitState::kNew) {
          folder.BeginRemaking(unit);
          ++redone[state.state];
          if (!state.detail.empty()) {
            D3P_LOG(kInfo) << unit << ": made again, " << state.detail;
          }
        }
        // Files of the asked-for kinds only (the preview's extra kinds are not written).
        LabelSetOptions write_options = options;
        write_options.shading = frame_options.shading;
        LabelWriteJob job{dir, frames[f].frame, frames[f].frame, camera, p, write_options, {}};
        job.on_written = [&folder, unit, key,
                          prefix = camera.name + "/"](const std::vector<UnitFile>& files) {
          std::vector<UnitFile> in_folder = files;
          for (UnitFile& file : in_folder) file.path = prefix + file.path;
          folder.Record(unit, key, in_folder);
        };
        writer.Write(std::move(set), std::move(job));
        ++written;
        progress.Advance();
      }
    }
    writer.Finish();
    progress.Finish();
    const int removed = folder.FinishRun();
    command.WriteEffectiveConfigBeside(
        out, {{"d3p_run_key", folder.run_key()}, {"d3p_state", "complete"}});
    if (clamped) {
      D3P_LOG(kWarning) << clamped
                        << " poses had joint angles outside the limits; they were clamped (first: "
                        << first_clamped << ")";
    }
    std::cout << "rendered " << written << " label sets (" << frames.size() << " frames x "
              << cameras.size() << " cameras), " << skipped << " already complete, into " << out
              << "\n";
    for (const auto& [why, count] : redone)
      std::cout << "  " << count << " made again: " << kUnitStateNames.Name(why) << "\n";
    if (removed > 0) {
      std::cout << "  " << removed
                << " label sets of a run with other options or inputs were removed\n";
    }
  });
}

}  // namespace d3p::cli
