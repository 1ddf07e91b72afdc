#pragma once

// The picture of a triangulated sequence people look at (reports/triangulation.png).

#include <filesystem>
#include <vector>

#include "groundtruth/joints3d.h"

namespace d3p {

// Reprojection error (mean and max over joints of the views used, px) over
// time, above a strip per joint coloured by status.
void WriteTriangulationPlot(const std::filesystem::path& path,
                            const std::vector<FrameJoints>& frames, double threshold_px);

}  // namespace d3p
