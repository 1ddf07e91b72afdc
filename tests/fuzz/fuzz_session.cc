#include "core/session.h"
#include "tests/fuzz/fuzz_common.h"

D3P_FUZZ_READER(d3p::Session::FromManifestText("fuzz", text))
