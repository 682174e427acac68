#include "capsim/membrane/participant.hpp"

#include "capsim/core/build_info.hpp"
#include "capsim/core/error.hpp"
#include "capsim/membrane/law.hpp"

#include <iostream>
#include <omp.h>

namespace capsim::membrane {

protocol::ParticipantIdentity membrane_identity(std::string solver) {
    protocol::ParticipantIdentity id;
    id.role = "membrane";
    id.solver = std::move(solver);
    id.version = std::string(build_version()) + " (" + std::string(build_commit()) + ")";
    id.conventions.kernel = "none";
    id.capabilities = {std::string(protocol::capability_stateless)};
    return id;
}

protocol::ParticipantIdentity MembraneParticipant::identity() const {
    return membrane_identity("capsim-membrane");
}

protocol::MembraneSetup read_membrane_setup(const protocol::Message& message, std::string_view solver) {
    protocol::MembraneSetup setup = protocol::MembraneSetup::read(message);
    for (const std::string& key : setup.unknown_keys) {
        std::cerr << solver << ": "
                  << protocol::describe_unknown_attribute("membrane", protocol::MessageType::setup, key,
                                                          protocol::MembraneSetup::keys())
                  << '\n';
    }
    return setup;
}

TriangleMesh setup_mesh(const protocol::MembraneSetup& setup) {
    TriangleMesh mesh;
    mesh.nodes.assign(setup.reference_nodes.begin(), setup.reference_nodes.end());
    mesh.triangles.assign(setup.triangles.begin(), setup.triangles.end());
    verify_closed_surface(mesh);
    CAPSIM_VERIFY(static_cast<std::int64_t>(mesh.node_count()) == setup.node_count,
                  "the setup's node_count is " << setup.node_count << ", its reference_nodes hold "
                                               << mesh.node_count() << " nodes");
    return mesh;
}

std::unique_ptr<MembraneLaw> setup_law(const protocol::MembraneSetup& setup) {
    return make_law(setup.law, LawParameters{setup.modulus_E, setup.area_ratio_C});
}

protocol::Message membrane_ready(const protocol::Message& setup, const TriangleMesh& mesh) {
    protocol::ParticipantReady ready;
    ready.node_count = static_cast<std::int64_t>(mesh.node_count());
    ready.topology_hash = topology_hash_text(mesh);
    return ready.write(setup);
}

protocol::Message MembraneParticipant::setup(const protocol::Message& message) {
    const protocol::MembraneSetup setup = read_membrane_setup(message, "capsim-membrane");
    const TriangleMesh mesh = setup_mesh(setup);
    if (setup.threads > 0) {
        omp_set_num_threads(static_cast<int>(setup.threads));
    }
    membrane_ = std::make_unique<FiniteElementMembrane>(mesh, setup_law(setup));
    forces_.assign(mesh.nodes.size(), 0.0);
    tension1_.assign(mesh.triangle_count(), 0.0);
    tension2_.assign(mesh.triangle_count(), 0.0);
    tensions_.assign(2 * mesh.triangle_count(), 0.0);
    return membrane_ready(message, mesh);
}

void MembraneParticipant::step(const protocol::Message& request, protocol::Message& reply,
                               protocol::StepContext&) {
    answer_step(membrane_.get(), forces_, request, reply,
                [&](const protocol::MembraneStepRequest& asked) -> std::span<const double> {
                    if (!asked.tensions) {
                        return {};
                    }
                    membrane_->element_tensions(asked.positions, tension1_, tension2_);
                    for (std::size_t e = 0; e < tension1_.size(); ++e) {
                        tensions_[2 * e] = tension1_[e];
                        tensions_[2 * e + 1] = tension2_[e];
                    }
                    return tensions_;
                });
}

} // namespace capsim::membrane
