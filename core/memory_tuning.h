#pragma once

namespace d3p {

// Frame-sized buffers (label images, PNG and .npy bytes) come and go every
// frame; by default glibc maps and unmaps each one, and on a virtual machine
// the page faults of fresh pages cost more than the work (d3p render of 120
// compact 512² label sets: 4.87 s before this, 2.35 s after). Called once at start-up by the d3p
// binary and the benchmarks: freed memory is kept for reuse instead.
void RetainFreedMemory();

}  // namespace d3p
