#pragma once
// Process-wide settings that capsim's executables apply once at start (never the libraries by themselves).

#include <optional>

namespace capsim {

/// The memory the system can still give to a new process, in bytes (MemAvailable of /proc/meminfo), or
/// nothing where that is not known.
std::optional<double> available_memory_bytes();

/// Keeps freed heap memory in the process instead of returning it to the system at once. Every coupling
/// step allocates and frees message buffers of N x 3 doubles (100 KB for the paper's 4098 nodes); with
/// glibc's defaults such buffers are mapped and unmapped each time, and the page faults of touching them
/// afresh cost about 2 ms per round trip on the 2-core development machines (bench_protocol: 2.1 ms
/// instead of 0.26 ms for N = 4098). Raises the mmap threshold to 32 MiB and the trim threshold to 256 MiB.
void keep_freed_memory();

/// Asks the kernel to send this process SIGTERM when its parent (the launcher) dies, however it dies (kill -9
/// included): the stop handler then flushes and stops it, so that no process outlives a dead launcher and
/// holds its endpoint against the next run. Linux only; elsewhere a no-op.
void stop_when_parent_dies();

} // namespace capsim
