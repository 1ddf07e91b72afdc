// d3p: one binary, one command table. "d3p <command> [options]" or
// "d3p <group> <command> [options]"; each entry's Run function owns its options.

#include <cstring>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "apps/cli.h"
#include "apps/commands.h"
#include "core/memory_tuning.h"
#include "core/version.h"

namespace {

struct CommandEntry {
  const char* name;  // "version" or "cameras convert"
  const char* summary;
  int (*run)(int argc, char** argv);
};

constexpr CommandEntry kCommands[] = {
    {"version", "Print the version of d3p and its libraries", d3p::cli::RunVersion},
    {"cameras convert", "Convert a calibration between d3p, mrcal, COLMAP, OpenCV and Pose2Sim",
     d3p::cli::RunCamerasConvert},
    {"cameras show", "Print a readable summary of a calibration", d3p::cli::RunCamerasShow},
    {"session init", "Create a session folder and its manifest", d3p::cli::RunSessionInit},
    {"session info", "Print a session's manifest and command history", d3p::cli::RunSessionInfo},
    {"session validate", "Check a session folder's manifest, layout and files",
     d3p::cli::RunSessionValidate},
    {"body skeleton", "Print the 45-DOF skeleton with its limits", d3p::cli::RunBodySkeleton},
    {"body preview", "Render the body in mocap or showcase poses to a PNG",
     d3p::cli::RunBodyPreview},
    {"body build-default", "Build the default body model from the shared data",
     d3p::cli::RunBodyBuildDefault},
    {"body info", "Describe a body model: mesh checks, charts, shape space, landmarks",
     d3p::cli::RunBodyInfo},
    {"body export", "Write a body as OBJ, PLY or glTF binary", d3p::cli::RunBodyExport},
    {"body retarget", "Retarget a BVH clip to the 45 DOF, as poses.jsonl",
     d3p::cli::RunBodyRetarget},
    {"shape fit",
     "Fit the body shape to tape measurements (a sheet or an ANSUR II row): PSO or NLopt, then "
     "BOBYQA",
     d3p::cli::RunShapeFit},
    {"shape learn-prior",
     "Learn the shape prior: fit every ANSUR II subject, then a Gaussian mixture (EM)",
     d3p::cli::RunShapeLearnPrior},
    {"shape evaluate", "Fit ANSUR II subjects of each sex and write the accuracy tables",
     d3p::cli::RunShapeEvaluate},
    {"shape pictures",
     "Draw each measurement's tape path or caliper points on the body (docs/images/measure_*.png)",
     d3p::cli::RunShapePictures},
    {"shape measure", "Print the 44 tape measurements of a body shape (mm, ANSUR II names)",
     d3p::cli::RunShapeMeasure},
    {"studio simulate",
     "Write a synthetic studio recording (cameras, noisy 2D joints, true 3D joints)",
     d3p::cli::RunStudioSimulate},
    {"segment",
     "Segment the actor from the green screen in every camera image of a session (masks, report)",
     d3p::cli::RunSegment},
    {"triangulate",
     "Cross-validate (18 px rule) and triangulate 2D joints into 3D joints, TRC and CSV",
     d3p::cli::RunTriangulate},
    {"pose learn-prior", "Learn the part-wise PCA pose prior from CMU motion-capture clips",
     d3p::cli::RunPoseLearnPrior},
    {"pose solve",
     "Solve the body per frame from 2D joints and masks of calibrated views (Gauss-Newton)",
     d3p::cli::RunPoseSolve},
    {"render", "Render labels (IUV, mask, POF, heatmaps, depth, RGB) for cameras and poses",
     d3p::cli::RunRender},
};

void PrintUsage(std::ostream& out) {
  out << "d3p " << d3p::kVersion
      << " - the Deep3DPose studio toolkit\n\n"
         "Usage: d3p <command> [options]      d3p <command> --help for its options\n\n"
         "Commands:\n";
  for (const CommandEntry& c : kCommands) {
    out << "  " << c.name << std::string(20 - std::strlen(c.name), ' ') << c.summary << "\n";
  }
  out << "\nEvery command takes --config FILE.json|yaml, --verbose and --quiet.\n"
         "Exit codes: 0 done, 1 the run failed, 2 bad usage, 3 an internal error (a bug).\n";
}

bool IsGroup(std::string_view word) {
  for (const CommandEntry& c : kCommands) {
    const std::string_view name = c.name;
    if (name.size() > word.size() && name.substr(0, word.size()) == word &&
        name[word.size()] == ' ') {
      return true;
    }
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  d3p::RetainFreedMemory();
  if (argc < 2) {
    PrintUsage(std::cerr);
    return d3p::cli::kExitUsage;
  }
  const std::string first = argv[1];
  if (first == "-h" || first == "--help" || first == "help") {
    PrintUsage(std::cout);
    return d3p::cli::kExitOk;
  }
  if (first == "--version") return d3p::cli::RunVersion(argc - 1, argv + 1);
  std::string name = first;
  int consumed = 1;
  if (IsGroup(first)) {
    if (argc < 3 || argv[2][0] == '-') {
      std::cerr << "d3p " << first << ": which one? ";
      for (const CommandEntry& c : kCommands) {
        if (std::string_view(c.name).rfind(first + " ", 0) == 0)
          std::cerr << "'d3p " << c.name << "' ";
      }
      std::cerr << "\n";
      const bool help =
          argc >= 3 && (std::string(argv[2]) == "--help" || std::string(argv[2]) == "-h");
      return help ? d3p::cli::kExitOk : d3p::cli::kExitUsage;
    }
    name = first + " " + argv[2];
    consumed = 2;
  }
  for (const CommandEntry& c : kCommands) {
    if (name == c.name) return c.run(argc - consumed, argv + consumed);
  }
  std::cerr << "d3p: unknown command '" << name
            << "'. Run 'd3p --help' for the list of commands.\n";
  return d3p::cli::kExitUsage;
}
