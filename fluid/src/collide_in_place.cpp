// The AA-pattern stream-collide step (lattice_boltzmann.hpp, collide_stream_in_place): one population set
// updated in place, with the collision of collide_stream (collision.hpp).
//
// Each thread takes the contiguous range of rows (j, k) that first touched the memory (row_partition.hpp)
// and works through each row in chunks: the 19 populations of the chunk's nodes are copied into an L1
// buffer (from the node itself in an even step, from its neighbours' slots in an odd one), collided, and
// copied back to where the next step reads them. Lines come back to memory as they leave the cache:
// every line written was read by the same chunk just before, so normal stores need no read for ownership.

#include "collision.hpp"
#include "row_partition.hpp"

#include "capsim/core/error.hpp"
#include "capsim/fluid/lattice.hpp"
#include "capsim/fluid/lattice_boltzmann.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <omp.h>
#include <vector>

namespace capsim::fluid {

namespace {

using d3q19::e;
using d3q19::opposite;
using d3q19::Q;
using detail::chunk;
using detail::collide;
using detail::RowStats;
using detail::source_index;
using detail::ThreadTotals;

// As in collide_stream: each stream is prefetched 4 KiB ahead (here for writing too, since every line the
// step reads it writes back).
constexpr int prefetch_bytes = 4096;

struct InPlace {
    int nx, ny, nz;
    int prow;
    std::int64_t stride;
    std::int64_t cells;
    double* a;
    const double* force;
    double* velocity;
    double omega;
    double force_factor;
    std::array<bool, 6> wall_face;
    std::array<std::array<double, Q>, 6> wall_term; // as collide_stream's
};

struct alignas(64) InPlaceBuffers {
    double in[Q][chunk];
    double out[Q][chunk];
    double velocity[3][chunk];
};

/// Array q's row (j, k).
inline double* row_of(const InPlace& st, int q, int j, int k) {
    return st.a + q * st.stride + (j + static_cast<std::int64_t>(st.ny) * k) * st.prow;
}

inline void prefetch_for_write(const double* p, int width) {
    const std::uintptr_t ahead = reinterpret_cast<std::uintptr_t>(p) + prefetch_bytes;
    const std::uintptr_t end = ahead + sizeof(double) * static_cast<std::uintptr_t>(width);
    for (std::uintptr_t at = ahead; at < end; at += 64) {
        __builtin_prefetch(reinterpret_cast<const void*>(at), 1, 0);
    }
}

/// Where the odd step finds f_q(x) for the nodes x of row (j, k), and where it leaves f*_q(x): the
/// neighbour row along y and z in direction `sign` e_q (sign -1: the source, +1: the destination), or the
/// face whose wall bounces the population back (wall >= 0).
struct Neighbour {
    int j, k;
    int wall = -1;
};

/// The neighbour row of (j, k) at sign e_q, with collide_stream's choice of the wall face at a corner (y
/// first, then z). For the destination of q this is the source of opposite(q).
inline Neighbour neighbour(const InPlace& st, int j, int k, int q, int sign) {
    Neighbour n;
    n.j = source_index(j + sign * e[q][1], st.ny, st.wall_face, 2, n.wall);
    n.k = source_index(k + sign * e[q][2], st.nz, st.wall_face, 4, n.wall);
    return n;
}

/// The x index of node x shifted by d = +-1 or 0: wrapped at a periodic face, -1 at a wall (bounced).
inline int shifted_x(const InPlace& st, int x, int d, int& wall) {
    const int s = x + d;
    if (s >= 0 && s < st.nx) {
        return s;
    }
    const int face = s < 0 ? 0 : 1;
    if (st.wall_face[face]) {
        wall = face;
        return -1;
    }
    return s < 0 ? s + st.nx : s - st.nx;
}

/// f_q(x) for the chunk [i0, i1) of row (j, k) into b.
template <bool odd>
void gather(const InPlace& st, int j, int k, int i0, int i1, int q, double* b) {
    const int width = i1 - i0;
    if constexpr (!odd) { // the node's own value
        const double* s = row_of(st, q, j, k) + i0;
        std::memcpy(b, s, sizeof(double) * static_cast<std::size_t>(width));
        prefetch_for_write(s, width);
        return;
    }
    const double* here = row_of(st, q, j, k); // array q at the node: f*_opp(q)(x), bounced back
    const Neighbour from = neighbour(st, j, k, q, -1);
    if (from.wall >= 0) {
        const double add = st.wall_term[from.wall][q];
        for (int i = 0; i < width; ++i) {
            b[i] = here[i0 + i] + add;
        }
        prefetch_for_write(here + i0, width);
        return;
    }
    const double* s = row_of(st, opposite[q], from.j, from.k);
    const int ex = e[q][0];
    // The nodes whose source x - ex lies in the row, copied at once; at most one end node differs.
    const int lo = std::max(i0, ex);
    const int hi = std::min(i1, st.nx + ex);
    std::memcpy(b + (lo - i0), s + lo - ex, sizeof(double) * static_cast<std::size_t>(hi - lo));
    for (const int x : {i0, i1 - 1}) {
        if (x >= lo && x < hi) {
            continue;
        }
        int wall = -1;
        const int sx = shifted_x(st, x, -ex, wall);
        b[x - i0] = wall >= 0 ? here[x] + st.wall_term[wall][q] : s[sx];
    }
    prefetch_for_write(s + i0, width);
}

/// f*_q(x) of the chunk from b to where the next step reads it.
template <bool odd>
void scatter(const InPlace& st, int j, int k, int i0, int i1, int q, const double* b) {
    const int width = i1 - i0;
    const int back = opposite[q];
    if constexpr (!odd) { // into array opposite(q) at the node
        std::memcpy(row_of(st, back, j, k) + i0, b, sizeof(double) * static_cast<std::size_t>(width));
        return;
    }
    double* here = row_of(st, back, j, k); // a population leaving through a wall comes back here
    const Neighbour to = neighbour(st, j, k, q, +1);
    if (to.wall >= 0) {
        const double add = st.wall_term[to.wall][back];
        for (int i = 0; i < width; ++i) {
            here[i0 + i] = b[i] + add;
        }
        return;
    }
    double* d = row_of(st, q, to.j, to.k);
    const int ex = e[q][0];
    const int lo = std::max(i0, -ex);
    const int hi = std::min(i1, st.nx - ex);
    std::memcpy(d + lo + ex, b + (lo - i0), sizeof(double) * static_cast<std::size_t>(hi - lo));
    for (const int x : {i0, i1 - 1}) {
        if (x >= lo && x < hi) {
            continue;
        }
        int wall = -1;
        const int dx = shifted_x(st, x, ex, wall);
        if (wall >= 0) {
            here[x] = b[x - i0] + st.wall_term[wall][back];
        } else {
            d[dx] = b[x - i0];
        }
    }
}

template <bool odd, bool with_force, bool with_velocity>
StepSummary run(const InPlace& st, int threads) {
    const std::int64_t rows = static_cast<std::int64_t>(st.ny) * st.nz;
    std::vector<ThreadTotals> parts(static_cast<std::size_t>(std::max(threads, omp_get_max_threads())));
#pragma omp parallel num_threads(threads)
    {
        InPlaceBuffers buffers{};
        ThreadTotals totals;
        const auto [r_begin, r_end] = detail::row_range(rows, omp_get_num_threads(), omp_get_thread_num());
        for (std::int64_t r = r_begin; r < r_end; ++r) {
            const int j = static_cast<int>(r % st.ny);
            const int k = static_cast<int>(r / st.ny);
            for (int i0 = 0; i0 < st.nx; i0 += chunk) {
                const int i1 = std::min(i0 + chunk, st.nx);
                for (int q = 0; q < Q; ++q) {
                    gather<odd>(st, j, k, i0, i1, q, buffers.in[q]);
                }
                const std::int64_t field = r * st.nx + i0;
                totals.add(collide<with_force, with_velocity>(
                    &buffers.in[0][0], &buffers.out[0][0], &buffers.velocity[0][0],
                    with_force ? st.force + field : nullptr,
                    with_force ? st.force + st.cells + field : nullptr,
                    with_force ? st.force + 2 * st.cells + field : nullptr, i1 - i0, st.omega,
                    st.force_factor));
                for (int q = 0; q < Q; ++q) {
                    scatter<odd>(st, j, k, i0, i1, q, buffers.out[q]);
                }
                if constexpr (with_velocity) {
                    for (int c = 0; c < 3; ++c) {
                        std::memcpy(st.velocity + c * st.cells + field, buffers.velocity[c],
                                    sizeof(double) * static_cast<std::size_t>(i1 - i0));
                    }
                }
            }
            totals.end_row(r);
        }
        parts[static_cast<std::size_t>(omp_get_thread_num())] = totals;
    }
    return detail::merge_totals(parts);
}

template <bool odd>
StepSummary run_step(const InPlace& st, int threads) {
    if (st.force != nullptr) {
        return st.velocity != nullptr ? run<odd, true, true>(st, threads)
                                      : run<odd, true, false>(st, threads);
    }
    return st.velocity != nullptr ? run<odd, false, true>(st, threads) : run<odd, false, false>(st, threads);
}

} // namespace

StepSummary collide_stream_in_place(const BlockGeometry& geometry, const BlockFaces& faces, double tau,
                                    const InPlaceArrays& arrays, InPlaceStep step,
                                    const KernelOptions& options) {
    CAPSIM_VERIFY(tau > 0.5, "relaxation time tau = " << tau << " must be greater than 1/2");
    CAPSIM_VERIFY(arrays.populations != nullptr, "collide_stream_in_place needs a population set");
    CAPSIM_VERIFY(arrays.population_row >= geometry.extent[0],
                  "population row " << arrays.population_row
                                    << " must be at least nx = " << geometry.extent[0]);
    const std::int64_t padded_rows =
        static_cast<std::int64_t>(arrays.population_row) * geometry.extent[1] * geometry.extent[2];
    CAPSIM_VERIFY(arrays.population_stride >= padded_rows,
                  "population stride " << arrays.population_stride << " must be at least " << padded_rows);
    InPlace st{};
    st.nx = geometry.extent[0];
    st.ny = geometry.extent[1];
    st.nz = geometry.extent[2];
    st.prow = arrays.population_row;
    st.stride = arrays.population_stride;
    st.cells = geometry.cells();
    st.a = arrays.populations;
    st.force = arrays.force;
    st.velocity = arrays.velocity;
    st.omega = 1.0 / tau;
    st.force_factor = 1.0 - 0.5 / tau;
    for (int face = 0; face < 6; ++face) {
        CAPSIM_VERIFY(
            faces[face].kind != FaceKind::interface,
            "face " << face_name(static_cast<FaceSide>(face))
                    << " is an interface; the in-place kernel takes periodic and moving-wall faces");
        st.wall_face[face] = faces[face].kind == FaceKind::moving_wall;
        for (int q = 0; q < Q; ++q) {
            st.wall_term[face][q] =
                st.wall_face[face] ? d3q19::moving_wall_term(q, faces[face].wall_velocity) : 0.0;
        }
    }
    const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
    return step == InPlaceStep::odd ? run_step<true>(st, threads) : run_step<false>(st, threads);
}

} // namespace capsim::fluid
