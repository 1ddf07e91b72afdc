// Input: cameras.txt, a NUL byte, then images.txt.
#include "core/camera_formats.h"
#include "tests/fuzz/fuzz_common.h"

D3P_FUZZ_READER({
  const size_t split = text.find('\0');
  const std::string_view cameras = text.substr(0, split);
  const std::string_view images =
      split == std::string_view::npos ? std::string_view() : text.substr(split + 1);
  d3p::ParseColmapText(cameras, images, "fuzz");
})
