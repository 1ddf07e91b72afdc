#pragma once

#include <cstdint>

namespace d3p {

// Keeps freed memory in the process for reuse: glibc's defaults would map
// and unmap each frame-sized buffer (label images, PNG and .npy bytes) that
// comes and goes every frame, and on a virtual machine the page faults of
// fresh pages cost more than the work (docs/labels.md, "Speed", has the
// effect on `d3p render`). Called once at start-up by the d3p binary and
// the benchmarks.
void RetainFreedMemory();

// Bytes this process may still allocate: the system's available memory
// (MemAvailable), or less where an address-space limit (ulimit -v) leaves less.
std::uint64_t AvailableMemoryBytes();

}  // namespace d3p
