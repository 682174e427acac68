#pragma once
// The split of a block's rows (j, k) among OpenMP threads, shared by the first touch of the memory
// (Block's constructor) and collide_stream, so that each thread works on the memory it touched first.

#include <cstdint>
#include <utility>

namespace capsim::fluid::detail {

/// Rows [begin, end) of thread t among `threads`: contiguous ranges, the first rows % threads one longer.
inline std::pair<std::int64_t, std::int64_t> row_range(std::int64_t rows, int threads, int t) {
    const std::int64_t base = rows / threads;
    const std::int64_t extra = rows % threads;
    const std::int64_t begin = t * base + (t < extra ? t : extra);
    return {begin, begin + base + (t < extra ? 1 : 0)};
}

} // namespace capsim::fluid::detail
