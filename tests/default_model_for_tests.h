#pragma once

// The default body model for tests: the one the build made beside the binary
// (share/d3p/default_body.d3pbody), else null (the build makes it only with
// the shared data; tests then skip with a message). Loaded once per test binary.

#include "body/body_model.h"

namespace d3p::test {

const BodyModel* DefaultBodyModelForTests();

}  // namespace d3p::test
