#include "core/memory_tuning.h"

#include <malloc.h>

namespace d3p {

void RetainFreedMemory() {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);  // blocks below 256 MiB come from the heap
  mallopt(M_TRIM_THRESHOLD, 512 << 20);  // and the heap's top is not returned below 512 MiB
}

}  // namespace d3p
