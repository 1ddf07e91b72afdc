#include <iostream>

#include "apps/cli.h"
#include "apps/commands.h"
#include "core/camera_formats.h"

namespace d3p::cli {
namespace {

std::vector<std::string> FormatNames() {
  std::vector<std::string> names;
  for (CameraFileFormat f : kAllCameraFileFormats) names.emplace_back(CameraFileFormatName(f));
  return names;
}

// The named format, else the one the path suggests.
CameraFileFormat FormatFor(const std::string& name, const std::string& path) {
  return name.empty() ? GuessCameraFileFormat(path) : *ParseCameraFileFormat(name);
}

constexpr const char* kFormatHelp =
    "d3p | mrcal | colmap | opencv-yaml | opencv-xml | pose2sim (default: from the extension)";

}  // namespace

int RunCamerasConvert(int argc, char** argv) {
  Command command("cameras convert", "Convert a camera calibration between formats");
  std::string input, output;
  std::string from, to;
  CLI::App& app = command.app();
  app.add_option("input", input, "Calibration to read (file, or COLMAP/mrcal folder)")->required();
  app.add_option("output", output,
                 "Calibration to write (file, or folder for COLMAP and several mrcal cameras)")
      ->required();
  app.add_option("--from", from, std::string("Input format: ") + kFormatHelp)
      ->check(CLI::IsMember(FormatNames()));
  app.add_option("--to", to, std::string("Output format: ") + kFormatHelp)
      ->check(CLI::IsMember(FormatNames()));
  return command.Run(argc, argv, [&] {
    const auto in_format = FormatFor(from, input);
    const auto out_format = FormatFor(to, output);
    const auto cameras = ConvertCameraFile(input, output, in_format, out_format);
    command.WriteEffectiveConfigBeside(output);
    std::cout << "converted " << cameras.size() << (cameras.size() == 1 ? " camera" : " cameras")
              << " from " << input << " (" << CameraFileFormatName(in_format) << ") to " << output
              << " (" << CameraFileFormatName(out_format) << ")\n";
  });
}

int RunCamerasShow(int argc, char** argv) {
  Command command("cameras show", "Print a readable summary of a camera calibration");
  std::string input;
  std::string from;
  CLI::App& app = command.app();
  app.add_option("input", input, "Calibration to read")->required();
  app.add_option("--from", from, std::string("Input format: ") + kFormatHelp)
      ->check(CLI::IsMember(FormatNames()));
  return command.Run(argc, argv, [&] {
    const auto format = FormatFor(from, input);
    std::cout << input << " (" << CameraFileFormatName(format)
              << "): " << DescribeCameras(ReadCameras(input, format));
  });
}

}  // namespace d3p::cli
