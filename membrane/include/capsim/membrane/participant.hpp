#pragma once
// The membrane's side of the capsim protocol (protocol/PROTOCOL.md §6): builds the finite-element membrane
// from the setup message alone and answers each step with the nodal forces F = -dW/dX at the positions.

#include "capsim/membrane/fem.hpp"
#include "capsim/protocol/session.hpp"

#include <memory>
#include <vector>

namespace capsim::membrane {

/// What every membrane solver reads from its setup (PROTOCOL.md §6): the reference mesh (reference_nodes,
/// triangles; checked to be a closed, outward-oriented surface), and the law with its modulus and C.
TriangleMesh setup_mesh(const protocol::Message& setup);
std::unique_ptr<MembraneLaw> setup_law(const protocol::Message& setup);
/// The ready of a membrane built from `setup`: the node count and the topology hash of the mesh it read.
protocol::Message membrane_ready(const protocol::Message& setup, const TriangleMesh& mesh);

class MembraneParticipant final : public protocol::Participant {
public:
    protocol::ParticipantIdentity identity() const override;
    /// Reads reference_nodes and triangles (validated as a closed surface), law, modulus_E and
    /// area_ratio_C; the ready message echoes the node count and the topology hash computed from the
    /// triangles received.
    protocol::Message setup(const protocol::Message& setup) override;
    /// forces (N x 3) and energy; with tensions=1 also the principal tensions per element (T x 2).
    void step(const protocol::Message& request, protocol::Message& reply,
              protocol::Endpoint& endpoint) override;

private:
    std::unique_ptr<FiniteElementMembrane> membrane_;
    std::vector<double> forces_;
    std::vector<double> tension1_, tension2_, tensions_;
};

} // namespace capsim::membrane
