#include "capsim/fluid/participant.hpp"

#include "capsim/core/error.hpp"
#include "capsim/io/vtk.hpp"

#include <chrono>
#include <string>

namespace capsim::fluid {

namespace {

/// Component-major (x of every cell, then y, then z) to node-major (x y z of each cell), as VTK wants.
std::vector<double> interleave(std::span<const double> soa, std::size_t cells) {
    std::vector<double> out(3 * cells);
    for (std::size_t c = 0; c < cells; ++c) {
        for (std::size_t k = 0; k < 3; ++k) {
            out[3 * c + k] = soa[k * cells + c];
        }
    }
    return out;
}

} // namespace

void write_block_vti(const ShearFlowSolver& solver, const std::string& path) {
    const auto& config = solver.config();
    const auto cells = static_cast<std::size_t>(config.nx) * config.ny * config.nz;
    const std::vector<double> density = solver.density();
    const std::vector<double> velocity = interleave(solver.velocity(), cells);
    const std::vector<double> force = interleave(solver.force(), cells);
    io::ImageGeometry geometry;
    geometry.dims = {config.nx, config.ny, config.nz};
    geometry.origin = {0.5, 0.5, 0.5};
    geometry.spacing = 1.0;
    const io::FieldView fields[] = {{"density", 1, density}, {"velocity", 3, velocity}, {"force", 3, force}};
    io::write_image_vti(path, geometry, fields);
}

protocol::ParticipantIdentity FluidParticipant::identity() const {
    protocol::ParticipantIdentity id;
    id.role = "fluid";
    id.solver = "capsim-fluid";
    id.version = "0.1.0";
    id.capabilities = {"output"};
    id.conventions.kernel = "cosine4";
    return id;
}

protocol::Message FluidParticipant::setup(const protocol::Message& setup) {
    ShearFlowConfig config;
    config.nx = static_cast<int>(setup.integer("nx"));
    config.ny = static_cast<int>(setup.integer("ny"));
    config.nz = static_cast<int>(setup.integer("nz"));
    config.tau = setup.number("tau");
    config.shear_rate = setup.number("shear_rate");
    config.threads = setup.has("threads") ? static_cast<int>(setup.integer("threads")) : 0;
    solver_ = std::make_unique<ShearFlowSolver>(config);
    node_count_ = static_cast<std::size_t>(setup.integer("node_count"));
    velocities_.assign(3 * node_count_, 0.0);
    protocol::Message ready(protocol::MessageType::ready, setup.step(), setup.time());
    ready.set("node_count", static_cast<std::int64_t>(node_count_))
        .set("topology_hash", setup.text("topology_hash"));
    return ready;
}

void FluidParticipant::step(const protocol::Message& request, protocol::Message& reply, protocol::Endpoint&) {
    CAPSIM_VERIFY(solver_ != nullptr, "step before setup");
    const auto start = std::chrono::steady_clock::now();
    const auto positions = request.f64("positions", node_count_, 3);
    const auto forces = request.f64("forces", node_count_, 3);
    solver_->advance(positions, forces, velocities_);
    const FluidHealth health = solver_->health();
    reply.add_f64("velocities", velocities_, 3)
        .set("max_mach", health.max_mach)
        .set("mass_drift", health.relative_mass_drift)
        .set("compute_seconds",
             std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

void FluidParticipant::control(const protocol::Message& request, protocol::Message& ack,
                               protocol::Endpoint& endpoint) {
    if (request.type() != protocol::MessageType::output) {
        Participant::control(request, ack, endpoint); // refuses: no checkpoints yet
    }
    CAPSIM_VERIFY(solver_ != nullptr, "output before setup");
    const std::string& path = request.text("path");
    endpoint.keep_alive(request.step());
    write_block_vti(*solver_, path);
    endpoint.keep_alive(request.step());
    ack.set("files", path);
}

} // namespace capsim::fluid
