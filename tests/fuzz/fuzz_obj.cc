#include "body/makehuman.h"
#include "tests/fuzz/fuzz_common.h"

D3P_FUZZ_READER({
  d3p::ParseObj(text, "fuzz.obj");
  d3p::ParseMakeHumanTarget(text, "fuzz.target", 100);
})
