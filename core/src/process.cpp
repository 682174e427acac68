#include "capsim/core/process.hpp"

#include <malloc.h>

namespace capsim {

void keep_freed_memory() {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
}

} // namespace capsim
