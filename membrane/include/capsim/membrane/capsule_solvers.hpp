#pragma once
// Several capsules in one membrane (PROTOCOL.md §6): one solver per capsule, each over its own reference
// mesh with local indices, and each computing its rows of the setup's arrays: capsule c's nodes are the
// consecutive rows [node_offset, node_offset + node_count) of positions and forces (3 values a row), its
// elements the rows [triangle_offset, triangle_offset + triangle_count) of the per-element arrays. A run of
// one capsule is the same solver over all the rows, so it computes what the solver alone computes.

#include "capsim/core/error.hpp"

#include <cstddef>
#include <span>
#include <utility>
#include <vector>

namespace capsim::membrane {

/// Where one capsule's nodes and elements lie in the arrays of the whole membrane.
struct CapsuleRows {
    std::size_t node_offset = 0, node_count = 0;
    std::size_t triangle_offset = 0, triangle_count = 0;

    /// The capsule's part of a node array (3 values per node, node-major).
    template <class T>
    std::span<T> nodes(std::span<T> values) const {
        return values.subspan(3 * node_offset, 3 * node_count);
    }
    /// The capsule's part of an array of one value per element.
    template <class T>
    std::span<T> elements(std::span<T> values) const {
        return values.subspan(triangle_offset, triangle_count);
    }
};

template <class Solver>
class CapsuleSolvers {
public:
    /// Adds the next capsule; its rows follow those of the capsules added before.
    void add(Solver solver, const CapsuleRows& rows) {
        CAPSIM_VERIFY(rows.node_offset == node_count_ && solver.node_count() == rows.node_count,
                      "capsule " << capsules_.size() << " starts at node " << rows.node_offset << " with "
                                 << rows.node_count << " nodes, its solver has " << solver.node_count()
                                 << " and the capsules before it " << node_count_);
        node_count_ += rows.node_count;
        capsules_.push_back({std::move(solver), rows});
    }

    std::size_t capsule_count() const { return capsules_.size(); }
    /// The nodes of all capsules.
    std::size_t node_count() const { return node_count_; }

    /// Writes F = -dW/dX of every capsule into its rows of `forces` (3N) for `positions` (3N), each capsule's
    /// W into `energies` (K), and returns their sum in capsule order: one capsule's W alone, bit for bit.
    /// The capsules are computed one after the other. That is enough for now: the finite elements thread
    /// each capsule's elements themselves (fem.hpp: OpenMP from 2048 elements, and a capsule of the paper's
    /// mesh has 8192), so the threads are busy already; threading over capsules would nest inside that, and
    /// each solver's refusal (an inverted element) would have to be caught inside the parallel region.
    double compute_forces(std::span<const double> positions, std::span<double> forces,
                          std::span<double> energies) const {
        CAPSIM_VERIFY(energies.size() == capsules_.size(),
                      energies.size() << " energies for " << capsules_.size() << " capsules");
        double total = 0.0;
        for (std::size_t c = 0; c < capsules_.size(); ++c) {
            const Capsule& capsule = capsules_[c];
            energies[c] =
                capsule.solver.compute_forces(capsule.rows.nodes(positions), capsule.rows.nodes(forces));
            total = c == 0 ? energies[c] : total + energies[c];
        }
        return total;
    }

    /// Calls f(solver, rows) for each capsule in capsule order.
    template <class F>
    void for_each(F&& f) const {
        for (const Capsule& capsule : capsules_) {
            f(capsule.solver, capsule.rows);
        }
    }

private:
    struct Capsule {
        Solver solver;
        CapsuleRows rows;
    };
    std::vector<Capsule> capsules_;
    std::size_t node_count_ = 0;
};

} // namespace capsim::membrane
