#pragma once
// The membrane role played by the spring network (spring_network.hpp), the executable capsim-membrane-spring:
// the same setup as the finite-element membrane (PROTOCOL.md §6; the law's G_s and K_s become the network's
// mu0 and K), plus the optional attributes bending_modulus (kappa), global_area_modulus (k_a),
// volume_modulus (k_v) and spring_x0 (l0 / l_m), all in lattice units, the same for every capsule: one
// network per capsule, whose global area and volume constraints then hold each capsule's own (PROTOCOL.md
// §6). Answers each step with the forces and the energy. Stateless, like the finite-element membrane.

#include "capsim/membrane/capsule_solvers.hpp"
#include "capsim/membrane/spring_network.hpp"
#include "capsim/protocol/session.hpp"

#include <memory>
#include <vector>

namespace capsim::membrane {

class SpringMembraneParticipant final : public protocol::Participant {
public:
    protocol::ParticipantIdentity identity() const override;
    protocol::Message setup(const protocol::Message& setup) override;
    /// forces (N x 3) and energy (with energies, K x 1, for several capsules).
    void step(const protocol::Message& request, protocol::Message& reply,
              protocol::StepContext& context) override;

private:
    std::unique_ptr<CapsuleSolvers<SpringNetworkMembrane>> membrane_;
    std::vector<double> forces_, energies_;
};

} // namespace capsim::membrane
