#include "core/keypoints.h"
#include "tests/fuzz/fuzz_common.h"

D3P_FUZZ_READER({
  const auto frame = d3p::ParseOpenPoseJson(text, "fuzz.json");
  for (const auto& person : frame.people) d3p::ToD3pKeypoints(person, frame.layout);
})
