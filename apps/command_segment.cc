#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "apps/cli.h"
#include "apps/commands.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/folder_lock.h"
#include "core/image_files.h"
#include "core/logging.h"
#include "core/progress.h"
#include "core/session.h"
#include "segmentation/green_screen.h"
#include "segmentation/segmentation_report.h"

namespace d3p::cli {
namespace fs = std::filesystem;

namespace {

// The frames of an images folder: PNG files whose stem is a frame number, in order.
std::vector<std::pair<int64_t, fs::path>> FrameImages(const fs::path& dir) {
  std::vector<std::pair<int64_t, fs::path>> out;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string stem = entry.path().stem().string();
    if (entry.path().extension() != ".png" || stem.empty() ||
        !std::all_of(stem.begin(), stem.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    out.emplace_back(std::stoll(stem), entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

cv::Mat ReadImageOrThrow(const fs::path& path) {
  const cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (image.empty()) ThrowInputError(path.string(), "image", "cannot be read as an image", "");
  return image;
}

}  // namespace

int RunSegment(int argc, char** argv) {
  Command command("segment",
                  "Segment the actor from the green screen in every camera image of a session");
  std::string session_dir, plate_dir;
  bool write_alpha = false, no_despill = false;
  int sheet_frames = 6;
  GreenScreenOptions options;
  SegmentationFlagOptions flags;
  CLI::App& app = command.app();
  app.add_option("--session", session_dir,
                 "Session folder: images/<camera>/<frame>.png in; masks/, reports/ out")
      ->required();
  app.add_option("--plate", plate_dir,
                 "Folder of empty-studio frames, <camera>/*.png, for the key colour (default: "
                 "each camera's first image's border)");
  app.add_flag("--alpha", write_alpha, "Also write the soft alpha: alphas/<camera>/<frame>.png");
  app.add_flag("--no-despill", no_despill, "Keep the green cast in the sheet's pictures");
  app.add_option("--key-sigmas", options.key_sigmas,
                 "Alpha is 0 within this many spreads of the key colour")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--foreground-distance", options.foreground_distance,
                 "Chroma distance from the key beyond which a pixel is foreground")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--max-hole-share", options.max_hole_share,
                 "Holes in the mask smaller than this share of the image are filled")
      ->capture_default_str();
  app.add_option("--max-area-change", flags.max_area_change,
                 "Flag a frame whose mask area changes by more than this share")
      ->capture_default_str();
  app.add_option("--sheet-frames", sheet_frames, "Frames per camera on the contact sheet")
      ->capture_default_str()
      ->check(CLI::Range(1, 20));
  return command.Run(argc, argv, [&] {
    options.despill = !no_despill;
    std::string why;
    if (!options.Check(&why) || !flags.Check(&why)) throw CLI::ValidationError(why);
    Session session = Session::Open(session_dir);
    // Every camera's images, checked before anything is written.
    std::vector<std::vector<std::pair<int64_t, fs::path>>> images;
    for (const std::string& camera : session.cameras()) {
      const fs::path dir = session.ImagesDir(camera);
      if (!fs::is_directory(dir))
        ThrowInputError(dir.string(), "images", "no images folder for camera " + camera, "");
      images.push_back(FrameImages(dir));
      if (images.back().empty())
        ThrowInputError(dir.string(), "images", "holds no <frame>.png", "");
    }
    const FolderLock lock(session_dir, "d3p segment");
    int64_t total = 0;
    for (const auto& i : images) total += static_cast<int64_t>(i.size());
    ProgressReporter progress(command.Progress(), "segment", total);
    nlohmann::json report = {{"options", command.EffectiveConfig()},
                             {"cameras", nlohmann::json::array()}};
    std::vector<std::vector<SheetCell>> sheet;
    const auto start = std::chrono::steady_clock::now();
    int flagged_total = 0;
    for (size_t c = 0; c < images.size(); ++c) {
      const std::string& camera = session.cameras()[c];
      KeyColour key;
      cv::Mat first;  // the first image, when its border gave the key
      if (!plate_dir.empty()) {
        const fs::path dir = fs::path(plate_dir) / camera;
        std::vector<cv::Mat> plates;
        if (fs::is_directory(dir)) {
          for (const auto& entry : fs::directory_iterator(dir)) {
            if (entry.path().extension() == ".png")
              plates.push_back(ReadImageOrThrow(entry.path()));
          }
        }
        if (plates.empty())
          ThrowInputError(dir.string(), "plate", "no empty-studio .png for camera " + camera, "");
        key = LearnKeyFromPlates(plates);
      } else {
        first = ReadImageOrThrow(images[c].front().second);
        key = LearnKeyFromBorder(first, options);
      }
      D3P_LOG(kInfo) << camera << ": " << key.Describe();
      nlohmann::json frames = nlohmann::json::array();
      cv::Mat previous;
      int flagged = 0;
      const size_t n = images[c].size(), shown = std::min<size_t>(n, size_t(sheet_frames));
      std::vector<SheetCell>& row = sheet.emplace_back();
      for (size_t i = 0; i < n; ++i) {
        const auto& [frame, path] = images[c][i];
        const cv::Mat image = i == 0 && !first.empty() ? first : ReadImageOrThrow(path);
        const Matte matte = PullMatte(image, key, options);
        WritePng(session.MaskPath(camera, frame), matte.mask);
        if (write_alpha)
          WritePng(session.AlphasDir(camera) / (FrameStem(frame) + ".png"), matte.alpha);
        FrameSegmentation s;
        s.camera = camera;
        s.frame = frame;
        s.components = matte.components;
        s.holes_filled = matte.holes_filled;
        CompareWithPrevious(matte.mask, previous, flags, &s);
        previous = matte.mask;
        flagged += !s.flag.empty();
        frames.push_back({{"frame", frame},
                          {"area", s.area},
                          {"components", s.components},
                          {"holes_filled", s.holes_filled},
                          {"area_change", s.area_change},
                          {"iou_previous", s.iou_previous},
                          {"flag", s.flag}});
        if (!s.flag.empty()) {
          D3P_LOG(kWarning) << camera << " frame " << frame << ": " << s.flag;
        }
        // Evenly spread frames for the sheet.
        if (shown > 0 && (i * shown) / n != ((i + 1) * shown) / n)
          row.push_back(
              {camera + " " + FrameStem(frame) + (s.flag.empty() ? "" : " (" + s.flag + ")"),
               options.despill ? matte.despilled : image, matte.alpha});
        progress.Advance();
      }
      flagged_total += flagged;
      report["cameras"].push_back({{"camera", camera},
                                   {"key",
                                    {{"cb", key.chroma.x() + 128},
                                     {"cr", key.chroma.y() + 128},
                                     {"luma", key.luma},
                                     {"spread", key.spread}}},
                                   {"frames", frames},
                                   {"flagged", flagged}});
      std::cout << camera << ": " << n << " frames, " << flagged << " flagged\n";
    }
    progress.Finish();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const fs::path json = session.ReportsDir() / "segmentation.json",
                   png = session.ReportsDir() / "segmentation_sheet.png";
    fs::create_directories(session.ReportsDir());
    WriteFileAtomic(json, report.dump(1) + "\n");
    WritePng(png, ContactSheet(sheet));
    session.RecordCommand({command.name(), std::vector<std::string>(argv + 1, argv + argc),
                           command.EffectiveConfig(), "", ""});
    char rate[96];
    std::snprintf(rate, sizeof(rate),
                  " camera-frames in %.1f s (%.1f per second, reading and writing included), ",
                  seconds, total / std::max(seconds, 1e-9));
    std::cout << total << rate << flagged_total << " flagged; wrote masks/"
              << (write_alpha ? ", alphas/" : "") << ", " << json.string() << " and "
              << png.string() << "\n";
  });
}

}  // namespace d3p::cli
