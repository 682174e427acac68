#pragma once
// The fluid's side of the capsim protocol (protocol/PROTOCOL.md §7): builds the shear-flow solver from the
// setup message alone; each step spreads the coupler's nodal forces at its positions, advances one fine
// time step and answers with the fluid velocity interpolated at the same positions. Serves `output`
// by writing the block as a VTK image (.vti).

#include "capsim/fluid/shear_flow.hpp"
#include "capsim/protocol/session.hpp"

#include <memory>
#include <string>
#include <vector>

namespace capsim::fluid {

class FluidParticipant final : public protocol::Participant {
public:
    protocol::ParticipantIdentity identity() const override;
    protocol::Message setup(const protocol::Message& setup) override;
    /// velocities (N x 3), max_mach, mass_drift, compute_seconds and its parts ib_seconds, lattice_seconds,
    /// interface_seconds.
    void step(const protocol::Message& request, protocol::Message& reply,
              protocol::Endpoint& endpoint) override;
    /// output: writes density, velocity and force of the block to the request's `path` (.vti).
    void control(const protocol::Message& request, protocol::Message& ack,
                 protocol::Endpoint& endpoint) override;

private:
    std::unique_ptr<ShearFlowSolver> solver_;
    std::size_t node_count_ = 0;
    std::vector<double> velocities_;
};

/// Writes the solver's blocks as VTK images: density, velocity (eq. 14) and force density per node, each
/// block with its own origin and spacing. The first (coarse, or only) block goes to `path`, the fine block to
/// `path` with "-fine" before ".vti". Returns the files written, coarsest first.
std::vector<std::string> write_block_vti(const ShearFlowSolver& solver, const std::string& path);

} // namespace capsim::fluid
