#pragma once

// Every fuzzer: the reader must either return or throw d3p::Error; any other
// exception, crash, hang or sanitizer finding is a bug.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/error.h"

#define D3P_FUZZ_READER(body)                                               \
  extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) { \
    const std::string_view text(reinterpret_cast<const char*>(data), size); \
    try {                                                                   \
      body;                                                                 \
    } catch (const d3p::Error&) {                                           \
    }                                                                       \
    return 0;                                                               \
  }
