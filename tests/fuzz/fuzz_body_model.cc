#include "body/body_model.h"
#include "body/body_model_file.h"
#include "tests/fuzz/fuzz_common.h"

// The checksum stops most data mutations early; header mutations (sizes,
// offsets, shapes, names) reach the section reader and the model's checks.
D3P_FUZZ_READER({ (void)d3p::ParseBodyModel(text, "fuzz.d3pbody"); })
