#include "core/camera_formats.h"
#include "tests/fuzz/fuzz_common.h"

D3P_FUZZ_READER(d3p::ParseCamerasJson(text, "fuzz.json"))
