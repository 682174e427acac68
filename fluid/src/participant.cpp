#include "capsim/fluid/participant.hpp"

#include "capsim/core/build_info.hpp"
#include "capsim/core/error.hpp"
#include "capsim/io/state_file.hpp"
#include "capsim/io/vtk.hpp"
#include "capsim/protocol/control_messages.hpp"
#include "capsim/protocol/population_precisions.hpp"
#include "capsim/protocol/setup_messages.hpp"
#include "capsim/protocol/step_messages.hpp"

#include <chrono>
#include <cmath>
#include <iostream>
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

/// The setup's inner liquids (PROTOCOL.md §7) as the solver takes them: each capsule's node range and its
/// triangles indexing it from 0.
std::vector<InnerLiquid> inner_liquids_of(const protocol::FluidSetup& setup) {
    std::vector<InnerLiquid> liquids;
    const std::vector<protocol::CapsuleSetup> capsules = setup.capsules();
    for (std::size_t c = 0; c < capsules.size(); ++c) {
        const protocol::CapsuleSetup& capsule = capsules[c];
        InnerLiquid liquid{capsule.node_offset, capsule.node_count, {}, setup.viscosity_ratios[c]};
        const auto triangles = setup.triangles.subspan(static_cast<std::size_t>(3 * capsule.triangle_offset),
                                                       static_cast<std::size_t>(3 * capsule.triangle_count));
        for (const std::int32_t node : triangles) {
            liquid.triangles.push_back(static_cast<std::int32_t>(node - capsule.node_offset));
        }
        liquids.push_back(std::move(liquid));
    }
    return liquids;
}

} // namespace

std::string block_file(const std::string& path, std::size_t block) {
    if (block == 0) {
        return path;
    }
    const auto dot = path.rfind(".vti");
    const std::string stem = dot == std::string::npos ? path : path.substr(0, dot);
    return stem + "-fine.vti";
}

void write_fields_vti(const std::string& path, const BlockGeometry& g, std::span<const double> density,
                      std::span<const double> velocity, std::span<const double> force,
                      std::span<const double> relaxation_time) {
    const auto cells = static_cast<std::size_t>(g.cells());
    const std::vector<double> velocity_nodes = interleave(velocity, cells);
    const std::vector<double> force_nodes = interleave(force, cells);
    io::ImageGeometry geometry;
    geometry.dims = g.extent;
    geometry.origin = g.node_position(0, 0, 0);
    geometry.spacing = g.spacing;
    std::vector<io::FieldView> fields = {
        {"density", 1, density}, {"velocity", 3, velocity_nodes}, {"force", 3, force_nodes}};
    if (!relaxation_time.empty()) { // a viscosity contrast: where the inner liquids are, as the step had them
        fields.push_back({"relaxation_time", 1, relaxation_time});
    }
    io::write_image_vti(path, geometry, fields);
}

std::vector<std::string> write_block_vti(const ShearFlowSolver& solver, const std::string& path) {
    std::vector<std::string> files;
    const std::vector<const Block*> blocks = solver.blocks();
    for (std::size_t b = 0; b < blocks.size(); ++b) {
        const Block& block = *blocks[b];
        files.push_back(block_file(path, b));
        write_fields_vti(files.back(), block.geometry(), block.density(), block.velocity(), block.force(),
                         block.relaxation_times());
    }
    return files;
}

protocol::ParticipantIdentity FluidParticipant::identity() const {
    protocol::ParticipantIdentity id;
    id.role = "fluid";
    id.solver = "capsim-fluid";
    id.version = std::string(build_version()) + " (" + std::string(build_commit()) + ")";
    id.capabilities = {std::string(protocol::capability_output),
                       std::string(protocol::capability_checkpoint)};
    // Every kernel the fluid has, its default (the paper's) first; the setup's ib_kernel picks one.
    id.conventions.kernel = delta_kernel_name(ShearFlowConfig{}.kernel);
    for (const DeltaKernelNames& k : delta_kernels) {
        if (k.kernel != ShearFlowConfig{}.kernel) {
            id.conventions.kernel.append(",").append(k.name);
        }
    }
    return id;
}

protocol::Message FluidParticipant::setup(const protocol::Message& message) {
    const protocol::FluidSetup setup = protocol::FluidSetup::read(message);
    for (const std::string& key : setup.unknown_keys) {
        std::cerr << "capsim-fluid: "
                  << protocol::describe_unknown_attribute("fluid", protocol::MessageType::setup, key,
                                                          protocol::FluidSetup::keys())
                  << '\n';
    }
    ShearFlowConfig config;
    config.nx = static_cast<int>(setup.nx);
    config.ny = static_cast<int>(setup.ny);
    config.nz = static_cast<int>(setup.nz);
    config.tau = setup.tau;
    config.shear_rate = setup.shear_rate;
    if (setup.ib_kernel) {
        config.kernel = delta_kernel_from_name(*setup.ib_kernel);
    }
    // A setup that does not say leaves the storage to the fluid: capsim's stores single (the ready says so).
    config.precision =
        population_precision_from_name(setup.precision ? *setup.precision : protocol::capsim_fluid_precision);
    config.threads = static_cast<int>(setup.threads);
    config.inner_liquids = inner_liquids_of(setup);
    works_ahead_ = setup.work_ahead;
    if (setup.refinement_box) {
        RefinementBox r;
        for (int a = 0; a < 3; ++a) {
            for (int side = 0; side < 2; ++side) {
                const double v = (*setup.refinement_box)[static_cast<std::size_t>(3 * side + a)];
                CAPSIM_VERIFY(v == std::round(v) && std::abs(v) < 1e9,
                              "setup refinement_box has the bound " << v
                                                                    << "; bounds are whole fine spacings");
                (side == 0 ? r.lower : r.upper)[a] = static_cast<int>(v);
            }
        }
        config.refinement = r;
    }
    std::optional<RankGrid> grid;
    if (setup.rank_grid) {
        grid = RankGrid{{static_cast<int>((*setup.rank_grid)[0]), static_cast<int>((*setup.rank_grid)[1]),
                         static_cast<int>((*setup.rank_grid)[2])}};
        CAPSIM_VERIFY(grid->size() == ranks_, "the setup asks for the rank grid "
                                                  << describe(*grid) << " of " << grid->size()
                                                  << " ranks, but this fluid runs on " << ranks_
                                                  << (ranks_ == 1 ? " (start it with mpirun -np N)" : ""));
    }
    team_.reset(); // a team ends on every rank before the next begins
    solver_.reset();
    if (ranks_ > 1) {
        team_ = std::make_unique<ranks::RankTeam>(config, grid, MPI_COMM_WORLD);
    } else {
        solver_ = std::make_unique<ShearFlowSolver>(config);
    }
    setup_fingerprint_ = protocol::setup_fingerprint(message);
    node_count_ = static_cast<std::size_t>(setup.node_count);
    velocities_.assign(3 * node_count_, 0.0);
    protocol::ParticipantReady ready = ready_for(config);
    ready.node_count = setup.node_count;
    ready.topology_hash = setup.topology_hash;
    return ready.write(message);
}

protocol::ParticipantReady FluidParticipant::ready_for(const ShearFlowConfig& config) const {
    protocol::ParticipantReady ready;
    ready.ib_kernel = delta_kernel_name(config.kernel); // the kernel in use
    ready.precision = population_precision_name(config.precision);
    for (const InnerLiquid& liquid : config.inner_liquids) { // the contrast held, for the coupler to see
        ready.viscosity_ratios.push_back(liquid.viscosity_ratio);
    }
    // The blocks, coarsest first, one row each: origin of the box (3), node counts (3), spacing. Split over
    // ranks, the blocks are still those of one process to the coupler.
    std::vector<const BlockGeometry*> blocks;
    const std::vector<BlockGeometry> team_blocks = team_ ? team_->blocks() : std::vector<BlockGeometry>{};
    if (team_) {
        for (const BlockGeometry& g : team_blocks) {
            blocks.push_back(&g);
        }
        ready.ranks = ranks_;
        const auto& r = team_->grid().ranks;
        ready.rank_grid = std::array<std::int64_t, 3>{r[0], r[1], r[2]};
    } else {
        for (const Block* b : solver_->blocks()) {
            blocks.push_back(&b->geometry());
        }
    }
    for (const BlockGeometry* g : blocks) {
        ready.blocks.insert(ready.blocks.end(), g->origin.begin(), g->origin.end());
        ready.blocks.insert(ready.blocks.end(),
                            {static_cast<double>(g->extent[0]), static_cast<double>(g->extent[1]),
                             static_cast<double>(g->extent[2]), g->spacing});
    }
    return ready;
}

std::int64_t FluidParticipant::solver_step() const {
    return team_ ? team_->step() : solver_->step();
}

void FluidParticipant::step(const protocol::Message& request, protocol::Message& reply,
                            protocol::StepContext& context) {
    CAPSIM_VERIFY(solver_ != nullptr || team_ != nullptr, "step before setup");
    if (works_ahead_ && !prepares_while_waiting_ && solver_) {
        // While the coupler and the membrane work on the next step, do what of it needs no forces (the
        // coarse step and the interface pass of an even fine step): the same results, sooner.
        context.set_idle_task([this] { solver_->prepare_next_step(); });
        prepares_while_waiting_ = true;
    }
    const auto start = std::chrono::steady_clock::now();
    const auto asked = protocol::FluidStepRequest::read(request, node_count_);
    if (team_) {
        team_->advance(asked.positions, asked.forces, velocities_);
    } else {
        solver_->advance(asked.positions, asked.forces, velocities_);
    }
    const FluidHealth health = team_ ? team_->health() : solver_->health();
    const FluidStepTimes& times = team_ ? team_->last_step_times() : solver_->last_step_times();
    protocol::FluidStepReply answer;
    answer.velocities = velocities_;
    answer.max_mach = health.max_mach;
    answer.mass_drift = health.relative_mass_drift;
    answer.ib_seconds = times.immersed_boundary;
    answer.lattice_seconds = times.lattice;
    answer.interface_seconds = times.interface;
    answer.ahead_seconds = times.ahead;
    answer.compute_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    answer.write(reply);
}

void FluidParticipant::control(const protocol::Message& request, protocol::Message& ack,
                               protocol::StepContext& context) {
    CAPSIM_VERIFY(solver_ != nullptr || team_ != nullptr, to_string(request.type()) << " before setup");
    const protocol::ControlRequest control = protocol::ControlRequest::read(request);
    const std::string& path = control.path;
    context.keep_alive(request.step());
    switch (request.type()) {
    case protocol::MessageType::checkpoint:
        save_checkpoint(control);
        break;
    case protocol::MessageType::restore:
        restore_checkpoint(control);
        break;
    case protocol::MessageType::output: {
        std::vector<std::string> files;
        if (team_) {
            const std::vector<ranks::LatticeFields> blocks = team_->gather_block_fields();
            for (std::size_t b = 0; b < blocks.size(); ++b) { // the files one process writes
                files.push_back(block_file(path, b));
                const ranks::LatticeFields& fields = blocks[b];
                write_fields_vti(files.back(), fields.geometry, fields.density, fields.velocity, fields.force,
                                 {});
            }
        } else {
            solver_->complete_blocks();
            files = write_block_vti(*solver_, path);
        }
        protocol::OutputAck{{files.begin(), files.end()}}.write(ack);
        break;
    }
    default:
        Participant::control(request, ack, context);
    }
    context.keep_alive(request.step());
}

namespace {

constexpr const char* checkpoint_kind = "capsim-fluid checkpoint";

std::string this_build() {
    return std::string(build_version()) + " (" + std::string(build_commit()) + ")";
}

} // namespace

void FluidParticipant::save_checkpoint(const protocol::ControlRequest& request) {
    const std::int64_t step = request.step;
    // The coupler checkpoints between steps: before step n the fluid has taken n steps (counted from the
    // start of the run; a restored solver continues the count).
    CAPSIM_VERIFY(solver_step() == step, "checkpoint asked for step " << step << ", but the fluid has taken "
                                                                      << solver_step() << " steps");
    io::StateFileWriter file(request.path);
    file.label("kind", checkpoint_kind);
    file.label("build", this_build());
    file.label("setup", setup_fingerprint_);
    file.label("step", std::to_string(step));
    if (request.case_fingerprint) {
        file.label("case", *request.case_fingerprint);
    }
    if (team_) {
        team_->serialize(file);
    } else {
        solver_->serialize(file);
    }
    file.commit();
}

void FluidParticipant::restore_checkpoint(const protocol::ControlRequest& request) {
    const std::string& path = request.path;
    const std::int64_t step = request.step;
    io::StateFileReader file(path);
    const auto verify = [&](const char* key, const std::string& ours, const char* meaning) {
        const std::string& saved = file.label(key);
        CAPSIM_VERIFY(saved == ours, "the checkpoint '" << path << "' was written " << meaning << " " << saved
                                                        << "; this fluid has " << ours);
    };
    verify("kind", checkpoint_kind, "as");
    verify("build", this_build(), "by the build");
    verify("setup", setup_fingerprint_, "under the setup of fingerprint");
    verify("step", std::to_string(step), "at step");
    if (request.case_fingerprint) { // two cases of the same fluid set-up have the same setup fingerprint
        const auto saved = file.labels().find("case");
        const std::string label = saved == file.labels().end() ? "(none)" : saved->second;
        CAPSIM_VERIFY(label == *request.case_fingerprint,
                      "the checkpoint '" << path << "' was written for the case of fingerprint " << label
                                         << "; this run's case has " << *request.case_fingerprint
                                         << " (a fluid checkpoint of another case)");
    }
    if (team_) {
        team_->serialize(file);
    } else {
        solver_->serialize(file);
    }
    CAPSIM_VERIFY(solver_step() == step, "the checkpoint '" << path << "' is labelled step " << step
                                                            << ", but its fluid state has taken "
                                                            << solver_step() << " steps");
}

} // namespace capsim::fluid
