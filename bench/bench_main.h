#pragma once

// The main() of every d3p benchmark program: records the seed, the problem
// size and the "pairs" (d3p routine : baseline measured in the same run) that
// bench/run turns into ratios.

#include <benchmark/benchmark.h>

#include <string>

#include "core/memory_tuning.h"

namespace d3p::bench {

inline int RunBenchmarks(int argc, char** argv, unsigned seed, const std::string& size,
                         const std::string& pairs) {
  RetainFreedMemory();  // as the d3p binary does
  benchmark::AddCustomContext("seed", std::to_string(seed));
  benchmark::AddCustomContext("size", size);
  benchmark::AddCustomContext("pairs", pairs);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace d3p::bench
