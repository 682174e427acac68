#pragma once
// The membrane's side of the capsim protocol (protocol/PROTOCOL.md §6): builds the finite-element membrane
// from the setup message alone and answers each step with the nodal forces F = -dW/dX at the positions.

#include "capsim/core/error.hpp"
#include "capsim/membrane/fem.hpp"
#include "capsim/protocol/session.hpp"
#include "capsim/protocol/setup_messages.hpp"
#include "capsim/protocol/step_messages.hpp"

#include <chrono>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace capsim::membrane {

/// The setup of a membrane (PROTOCOL.md §6), read and checked (setup_messages.hpp); the attributes it does
/// not know are said on stderr, prefixed with `solver`.
protocol::MembraneSetup read_membrane_setup(const protocol::Message& message, std::string_view solver);
/// What every membrane solver builds from its setup: the reference mesh (checked to be a closed,
/// outward-oriented surface of node_count nodes), and the law with its modulus and C.
TriangleMesh setup_mesh(const protocol::MembraneSetup& setup);
std::unique_ptr<MembraneLaw> setup_law(const protocol::MembraneSetup& setup);
/// The ready of a membrane built from `setup`: the node count and the topology hash of the mesh it read.
protocol::Message membrane_ready(const protocol::Message& setup, const TriangleMesh& mesh);
/// The identity of capsim's membranes: role "membrane", the `solver`'s name, this build, no kernel, and
/// stateless (forces from positions alone, the reference shape comes with the setup: a restart needs no
/// state).
protocol::ParticipantIdentity membrane_identity(std::string solver);

/// The step every membrane answers (PROTOCOL.md §6): the forces F = -dW/dX (N x 3) and the energy W at the
/// request's positions, computed by membrane.compute_forces(positions, forces), and the time it took in
/// compute_seconds. `extra(request)` returns what one solver adds to its reply inside the timed part: the
/// finite elements' tensions where the request asks for them (T x 2), or nothing.
template <class Membrane, class Extra>
void answer_step(const Membrane* membrane, std::vector<double>& forces, const protocol::Message& request,
                 protocol::Message& reply, Extra&& extra) {
    CAPSIM_VERIFY(membrane != nullptr, "step before setup");
    const auto start = std::chrono::steady_clock::now();
    const auto asked = protocol::MembraneStepRequest::read(request, membrane->node_count());
    protocol::MembraneStepReply answer;
    answer.energy = membrane->compute_forces(asked.positions, forces);
    answer.forces = forces;
    answer.tensions = extra(asked);
    answer.compute_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    answer.write(reply);
}

class MembraneParticipant final : public protocol::Participant {
public:
    protocol::ParticipantIdentity identity() const override;
    /// Reads reference_nodes and triangles (validated as a closed surface), law, modulus_E and
    /// area_ratio_C; the ready message echoes the node count and the topology hash computed from the
    /// triangles received.
    protocol::Message setup(const protocol::Message& setup) override;
    /// forces (N x 3) and energy; with tensions=1 also the principal tensions per element (T x 2).
    void step(const protocol::Message& request, protocol::Message& reply,
              protocol::StepContext& context) override;

private:
    std::unique_ptr<FiniteElementMembrane> membrane_;
    std::vector<double> forces_;
    std::vector<double> tension1_, tension2_, tensions_;
};

} // namespace capsim::membrane
