#include "capsim/core/process.hpp"

#include <malloc.h>
#if defined(__linux__)
#include <csignal>
#include <sys/prctl.h>
#endif

namespace capsim {

void keep_freed_memory() {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
}

void stop_when_parent_dies() {
#if defined(__linux__)
    prctl(PR_SET_PDEATHSIG, SIGTERM);
#endif
}

} // namespace capsim
