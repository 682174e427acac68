#pragma once
// A STREAM-like copy bandwidth, the memory roofline the lattice Boltzmann benchmarks set their MLUPS
// against, measured in the same run as the figures it divides.

#include "bench_util.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <omp.h>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace capsim::bench {

// STREAM "copy" b[i] = a[i], counted as 16 bytes per element like STREAM does. `streaming`: non-temporal
// stores (no read-for-ownership of b), the store kind the lattice Boltzmann step uses for large blocks.
__attribute__((optimize("no-tree-loop-distribute-patterns"))) // keep it a loop, not a memcpy call
inline double
copy_bandwidth(int threads, bool streaming) {
    const std::int64_t n = std::int64_t{1} << 25; // 256 MiB per array: far beyond any cache
    auto* a = static_cast<double*>(std::aligned_alloc(64, n * sizeof(double)));
    auto* b = static_cast<double*>(std::aligned_alloc(64, n * sizeof(double)));
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::int64_t i = 0; i < n; ++i) {
        a[i] = 1.0;
        b[i] = 0.0;
    }
    double best = 1e30;
    for (int rep = 0; rep < 6; ++rep) {
        const double t0 = now();
        if (streaming) {
#pragma omp parallel num_threads(threads)
            {
                const std::int64_t per = n / omp_get_num_threads() / 8 * 8;
                const std::int64_t lo = per * omp_get_thread_num();
                const std::int64_t hi = omp_get_thread_num() == omp_get_num_threads() - 1 ? n : lo + per;
                for (std::int64_t i = lo; i < hi; i += 8) {
#if defined(__AVX512F__)
                    _mm512_stream_pd(b + i, _mm512_load_pd(a + i));
#elif defined(__AVX__)
                    _mm256_stream_pd(b + i, _mm256_load_pd(a + i));
                    _mm256_stream_pd(b + i + 4, _mm256_load_pd(a + i + 4));
#else
                    for (int h = 0; h < 8; ++h) {
                        b[i + h] = a[i + h];
                    }
#endif
                }
#if defined(__SSE2__)
                _mm_sfence();
#endif
            }
        } else {
#pragma omp parallel for schedule(static) num_threads(threads)
            for (std::int64_t i = 0; i < n; ++i) {
                b[i] = a[i];
            }
        }
        best = std::min(best, now() - t0);
    }
    const volatile double sink = b[n / 2];
    (void)sink;
    std::free(a);
    std::free(b);
    return 16.0 * static_cast<double>(n) / best / 1e9;
}

} // namespace capsim::bench
