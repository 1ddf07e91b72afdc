#include <CLI/Version.hpp>
#include <Eigen/Core>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/core/version.hpp>

#include "apps/cli.h"
#include "apps/commands.h"
#include "core/version.h"

namespace d3p::cli {

int RunVersion(int argc, char** argv) {
  Command command("version", "Print the version of d3p and of the libraries it was built with");
  return command.Run(argc, argv, [] {
    std::cout << "d3p " << kVersion << "\n"
              << "  OpenCV " << CV_VERSION << ", Eigen " << EIGEN_WORLD_VERSION << "."
              << EIGEN_MAJOR_VERSION << "." << EIGEN_MINOR_VERSION << ", nlohmann-json "
              << NLOHMANN_JSON_VERSION_MAJOR << "." << NLOHMANN_JSON_VERSION_MINOR << "."
              << NLOHMANN_JSON_VERSION_PATCH << ", CLI11 " << CLI11_VERSION << "\n";
  });
}

}  // namespace d3p::cli
