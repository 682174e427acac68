#include "capsim/membrane/participant.hpp"

#include "capsim/core/build_info.hpp"
#include "capsim/core/error.hpp"
#include "capsim/membrane/law.hpp"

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

TriangleMesh setup_mesh(const protocol::Message& setup) {
    (void)protocol::setup_start_step(setup); // refused here, before ready, if it is not a step
    const auto& nodes = setup.array("reference_nodes");
    const auto& triangles = setup.array("triangles");
    CAPSIM_VERIFY(nodes.cols() == 3 && triangles.cols() == 3,
                  "reference_nodes must be N x 3 and triangles T x 3, got "
                      << nodes.rows() << " x " << nodes.cols() << " and " << triangles.rows() << " x "
                      << triangles.cols());
    TriangleMesh mesh;
    mesh.nodes.assign(nodes.f64().begin(), nodes.f64().end());
    mesh.triangles.assign(triangles.i32().begin(), triangles.i32().end());
    verify_closed_surface(mesh);
    return mesh;
}

std::unique_ptr<MembraneLaw> setup_law(const protocol::Message& setup) {
    const LawParameters parameters{setup.number("modulus_E"),
                                   setup.has("area_ratio_C") ? setup.number("area_ratio_C") : 0.0};
    return make_law(setup.text("law"), parameters);
}

protocol::Message membrane_ready(const protocol::Message& setup, const TriangleMesh& mesh) {
    protocol::Message ready(protocol::MessageType::ready, setup.step(), setup.time());
    ready.set("node_count", static_cast<std::int64_t>(mesh.node_count()))
        .set("topology_hash", topology_hash_text(mesh));
    return ready;
}

protocol::Message MembraneParticipant::setup(const protocol::Message& setup) {
    const TriangleMesh mesh = setup_mesh(setup);
    if (const auto threads = setup.has("threads") ? setup.integer_in("threads", 0, 1024) : 0; threads > 0) {
        omp_set_num_threads(static_cast<int>(threads));
    }
    membrane_ = std::make_unique<FiniteElementMembrane>(mesh, setup_law(setup));
    forces_.assign(mesh.nodes.size(), 0.0);
    tension1_.assign(mesh.triangle_count(), 0.0);
    tension2_.assign(mesh.triangle_count(), 0.0);
    tensions_.assign(2 * mesh.triangle_count(), 0.0);
    return membrane_ready(setup, mesh);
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
