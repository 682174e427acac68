#include "capsim/core/process.hpp"

#include <malloc.h>
#if defined(__linux__)
#include <csignal>
#include <fstream>
#include <string>
#include <sys/prctl.h>
#endif

namespace capsim {

std::optional<double> available_memory_bytes() {
    std::ifstream meminfo("/proc/meminfo");
    for (std::string key; meminfo >> key;) {
        double value = 0.0;
        std::string unit;
        meminfo >> value >> unit;
        if (key == "MemAvailable:") {
            return value * (unit == "kB" ? 1024.0 : 1.0);
        }
    }
    return std::nullopt;
}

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
