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
    const TriangleMesh mesh = setup_mesh(setup);
    // The continuum law the network stands for gives its small-strain moduli (spring_network.hpp).
    const auto law = setup_law(setup);
    SpringNetworkParameters p;
    p.shear_modulus = law->shear_modulus();
    p.area_modulus = law->area_modulus();
    p.x0 = setup.spring_x0.value_or(p.x0);
    p.bending_modulus = setup.bending_modulus.value_or(0.0);
    p.global_area_modulus = setup.global_area_modulus.value_or(0.0);
    p.volume_modulus = setup.volume_modulus.value_or(0.0);
    membrane_ = std::make_unique<SpringNetworkMembrane>(mesh, p);
    forces_.assign(mesh.nodes.size(), 0.0);
    return membrane_ready(message, mesh);
}

void SpringMembraneParticipant::step(const protocol::Message& request, protocol::Message& reply,
                                     protocol::StepContext&) {
    answer_step(membrane_.get(), forces_, request, reply,
                [](const protocol::MembraneStepRequest&) { return std::span<const double>{}; });
}

} // namespace capsim::membrane
