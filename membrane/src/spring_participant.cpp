#include "capsim/membrane/spring_participant.hpp"

#include "capsim/core/error.hpp"
#include "capsim/membrane/law.hpp"
#include "capsim/membrane/participant.hpp"

namespace capsim::membrane {

protocol::ParticipantIdentity SpringMembraneParticipant::identity() const {
    return membrane_identity("capsim-membrane-spring");
}

protocol::Message SpringMembraneParticipant::setup(const protocol::Message& message) {
    const protocol::MembraneSetup setup = read_membrane_setup(message, "capsim-membrane-spring");
    SetupMeshes meshes = setup_meshes(setup);
    // Bending, the global constraints and x0 are the setup's scalars, the same for every capsule; each
    // capsule's network has its own global area and volume, as each capsule keeps its own.
    SpringNetworkParameters common;
    common.x0 = setup.spring_x0.value_or(common.x0);
    common.bending_modulus = setup.bending_modulus.value_or(0.0);
    common.global_area_modulus = setup.global_area_modulus.value_or(0.0);
    common.volume_modulus = setup.volume_modulus.value_or(0.0);
    membrane_ = build_solvers<SpringNetworkMembrane>(meshes, [&](const SetupCapsule& capsule) {
        // The continuum law the network stands for gives its small-strain moduli (spring_network.hpp).
        SpringNetworkParameters p = common;
        p.shear_modulus = capsule.law->shear_modulus();
        p.area_modulus = capsule.law->area_modulus();
        return SpringNetworkMembrane(capsule.mesh, p);
    });
    forces_.assign(meshes.whole.nodes.size(), 0.0);
    energies_.assign(membrane_->capsule_count(), 0.0);
    return membrane_ready(message, meshes.whole);
}

void SpringMembraneParticipant::step(const protocol::Message& request, protocol::Message& reply,
                                     protocol::StepContext&) {
    answer_step(membrane_.get(), forces_, energies_, request, reply,
                [](const protocol::MembraneStepRequest&) { return std::span<const double>{}; });
}

} // namespace capsim::membrane
