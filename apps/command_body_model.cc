// d3p body build-default | info | export: the body model's own commands.

#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <sstream>

#include "apps/cli.h"
#include "apps/commands.h"
#include "body/body_files.h"
#include "body/body_model.h"
#include "body/body_model_file.h"
#include "body/mesh_export.h"
#include "body/mesh_topology.h"
#include "body/model_location.h"
#include "body/surface_quality.h"
#include "core/error.h"
#include "core/logging.h"
#include "model_build/default_model.h"

namespace d3p::cli {

int RunBodyBuildDefault(int argc, char** argv) {
  Command command("body build-default",
                  "Build the default body model from the shared data (MakeHuman, ANSUR II)");
  std::string data = ConfiguredDataDir().string(), output;
  command.app()
      .add_option("--data", data,
                  "Shared data folder with makehuman/ and ansur2/ (default: $D3P_DATA_DIR)")
      ->capture_default_str();
  command.app().add_option("-o,--output", output, "Model file to write (.d3pbody)")->required();
  bool uncentred = false;
  command.app().add_flag("--uncentred", uncentred,
                         "Keep the eight-measurement proportioning only: do not bake in the shape "
                         "fit to all 44 ANSUR II means");
  return command.Run(argc, argv, [&] {
    DefaultModelOptions options;
    options.data_dir = data;
    options.progress = command.Progress();
    if (uncentred) options.centre_rounds = 0;
    DefaultModelSummary summary;
    const BodyModel model = BuildDefaultBodyModel(options, &summary);
    WriteBodyModel(model, output);
    command.WriteEffectiveConfigBeside(output);
    std::cout << "wrote " << output << ": " << model.num_vertices() << " vertices, "
              << model.num_triangles() << " triangles\n";
    std::cout << summary.BriefReport();
    if (!uncentred) {
      const ShapeFitSummary& centre = summary.last_centre_fit;
      std::cout << "centred on the 44 ANSUR II means: " << std::fixed << std::setprecision(2)
                << centre.mean_abs_residual_mm << " mm mean, " << centre.max_abs_residual_mm
                << " mm largest residual in the last round, before its bake (" << centre.method
                << ", seed " << centre.seed << ")\n";
    }
  });
}

int RunBodyInfo(int argc, char** argv) {
  Command command("body info",
                  "Describe a body model: mesh checks, charts, DOF and shape tables, landmarks");
  std::string model_path;
  bool intersections = false, directions = false;
  AddModelOption(command.app(), &model_path);
  command.app().add_flag("--self-intersections", intersections,
                         "Also search the rest mesh for self-intersections");
  command.app().add_flag("--directions", directions,
                         "Also measure the skin with each direction alone at +-3 sigma (the sex "
                         "at its female and male values)");
  return command.Run(argc, argv, [&] {
    const BodyModel model = LoadBodyModel(model_path);
    std::cout << DescribeBodyModel(model, intersections);
    if (directions) {
      const auto surfaces = MeasureDirectionSurfaces(model, 3);
      std::string why;
      std::cout << "\nsurface with each direction alone:\n"
                << DirectionSurfaceTable(surfaces)
                << (ShapeDirectionsMeet(surfaces, SurfaceAims{}, &why)
                        ? "every direction meets the aims\n"
                        : "misses the aims: " + why + "\n");
    }
  });
}

int RunBodyExport(int argc, char** argv) {
  Command command("body export", "Write a body (shape, pose) as OBJ, PLY or glTF binary (.glb)");
  std::string model_path, pose_path, output;
  AddModelOption(command.app(), &model_path);
  ShapeOption shape;
  shape.Add(command.app(), "--shape", ShapeJsonForm() + " (default: mean shape)");
  command.app().add_option(
      "--pose", pose_path,
      "Pose JSON: {\"pose\": [45]} or a bare array of 45 (default: rest A-pose)");
  command.app().add_option("-o,--output", output, "Output file: .obj, .ply or .glb")->required();
  return command.Run(argc, argv, [&] {
    const BodyModel model = LoadBodyModel(model_path);
    BodyParameters parameters = shape.Read(model);
    if (!pose_path.empty()) parameters.pose = ReadPoseFile(pose_path);
    ExportBody(model, parameters, output);
    command.WriteEffectiveConfigBeside(output);
    std::cout << "wrote " << output << "\n";
  });
}

}  // namespace d3p::cli
