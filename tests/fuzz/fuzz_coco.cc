#include "core/keypoints.h"
#include "tests/fuzz/fuzz_common.h"

D3P_FUZZ_READER({
  for (const auto& image : d3p::ParseCocoKeypointsJson(text, "fuzz.json")) {
    for (const auto& person : image.people)
      d3p::ToD3pKeypoints(person, d3p::KeypointLayout::kCoco17);
  }
})
