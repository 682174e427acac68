#include "capsim/membrane/spring_participant.hpp"

#include "capsim/core/build_info.hpp"
#include "capsim/core/error.hpp"
#include "capsim/membrane/law.hpp"
#include "capsim/membrane/participant.hpp"

#include <chrono>

namespace capsim::membrane {

protocol::ParticipantIdentity SpringMembraneParticipant::identity() const {
    protocol::ParticipantIdentity id;
    id.role = "membrane";
    id.solver = "capsim-membrane-spring";
    id.version = std::string(build_version()) + " (" + std::string(build_commit()) + ")";
    id.conventions.kernel = "none";
    id.capabilities = {std::string(protocol::capability_stateless)}; // forces from positions alone
    return id;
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
                                     protocol::Endpoint&) {
    CAPSIM_VERIFY(membrane_ != nullptr, "step before setup");
    const auto start = std::chrono::steady_clock::now();
    const auto positions = request.f64("positions", membrane_->node_count(), 3);
    const double energy = membrane_->compute_forces(positions, forces_);
    reply.add_f64("forces", forces_, 3).set("energy", energy);
    reply.set("compute_seconds",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

} // namespace capsim::membrane
