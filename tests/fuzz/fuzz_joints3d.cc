#include "groundtruth/joints3d_io.h"
#include "tests/fuzz/fuzz_common.h"

// joints3d.jsonl of a 4-camera studio: every line, field and camera name checked.
D3P_FUZZ_READER({
  const auto frames = d3p::ParseJoints3dJsonl(text, "fuzz.jsonl", {"cam0", "cam1", "cam2", "cam3"});
  (void)d3p::SerializeJoints3dJsonl(frames, {"cam0", "cam1", "cam2", "cam3"});
})
