#pragma once

// One Run<Command> per d3p command: parse options, call the library, print.
// argv[0] is the command's own name (main strips "d3p" and groups).

namespace d3p::cli {

int RunVersion(int argc, char** argv);
int RunCamerasConvert(int argc, char** argv);
int RunCamerasShow(int argc, char** argv);
int RunSessionInit(int argc, char** argv);
int RunSessionInfo(int argc, char** argv);
int RunSessionValidate(int argc, char** argv);
int RunBodySkeleton(int argc, char** argv);
int RunBodyPreview(int argc, char** argv);
int RunBodyBuildDefault(int argc, char** argv);
int RunBodyInfo(int argc, char** argv);
int RunShapeMeasure(int argc, char** argv);
int RunShapeFit(int argc, char** argv);
int RunShapePictures(int argc, char** argv);
int RunShapeLearnPrior(int argc, char** argv);
int RunShapeEvaluate(int argc, char** argv);
int RunBodyExport(int argc, char** argv);
int RunRender(int argc, char** argv);
int RunBodyRetarget(int argc, char** argv);
int RunTriangulate(int argc, char** argv);
int RunSegment(int argc, char** argv);
int RunStudioSimulate(int argc, char** argv);
int RunPoseLearnPrior(int argc, char** argv);
int RunPoseSolve(int argc, char** argv);

}  // namespace d3p::cli
