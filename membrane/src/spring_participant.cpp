#include "capsim/membrane/spring_participant.hpp"

#include "capsim/core/error.hpp"
#include "capsim/membrane/law.hpp"
#include "capsim/membrane/participant.hpp"

namespace capsim::membrane {

protocol::ParticipantIdentity SpringMembraneParticipant::identity() const {
    return membrane_identity("capsim-membrane-spring");
}

protocol::Message SpringMembraneParticipant::setup(const protocol::Message& setup) {
    const TriangleMesh mesh = setup_mesh(setup);
    // The continuum law the network stands for gives its small-strain moduli (spring_network.hpp).
    const auto law = setup_law(setup);
    SpringNetworkParameters p;
    p.shear_modulus = law->shear_modulus();
    p.area_modulus = law->area_modulus();
    const auto optional = [&](const char* key, double fallback) {
        return setup.has(key) ? setup.number(key) : fallback;
    };
    p.x0 = optional("spring_x0", p.x0);
    p.bending_modulus = optional("bending_modulus", 0.0);
    p.global_area_modulus = optional("global_area_modulus", 0.0);
    p.volume_modulus = optional("volume_modulus", 0.0);
    membrane_ = std::make_unique<SpringNetworkMembrane>(mesh, p);
    forces_.assign(mesh.nodes.size(), 0.0);
    return membrane_ready(setup, mesh);
}

void SpringMembraneParticipant::step(const protocol::Message& request, protocol::Message& reply,
                                     protocol::StepContext&) {
    answer_step(membrane_.get(), forces_, request, reply,
                [](const protocol::MembraneStepRequest&) { return std::span<const double>{}; });
}

} // namespace capsim::membrane
