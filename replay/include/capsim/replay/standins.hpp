#pragma once
// Stand-in participants: a fluid that answers with the velocity of a prescribed linear flow at the
// nodes, and a membrane that answers with prescribed forces, so that either physical side can be validated
// without the other. capsim-standin serves them (app/standin.cpp).

#include "capsim/protocol/session.hpp"

#include <array>
#include <string>
#include <vector>

namespace capsim::replay {

/// The paper's shear flow u = (k z', 0, 0) about the box centre (z' = z - nz/2), or one of its two parts:
/// its rotation u = (k/2) (z', 0, -x') and its pure strain u = (k/2) (z', 0, x').
enum class LinearFlow { shear, rotation, strain };

/// "shear", "rotation", "strain"; other names are refused with the allowed ones.
LinearFlow linear_flow_from_name(const std::string& name);

class LinearFlowFluid final : public protocol::Participant {
public:
    /// `rate` < 0: the setup's shear_rate k.
    LinearFlowFluid(LinearFlow flow, double rate)
        : flow_(flow)
        , rate_(rate) {}
    protocol::ParticipantIdentity identity() const override;
    protocol::Message setup(const protocol::Message& setup) override;
    void step(const protocol::Message& request, protocol::Message& reply,
              protocol::StepContext& context) override;

private:
    LinearFlow flow_;
    double rate_;
    std::array<double, 9> gradient_{}; // du_i/dx_j, row-major
    std::array<double, 3> centre_{};
    std::size_t node_count_ = 0;
    std::vector<double> velocities_;
};

/// Answers every step with the forces -P dV/dX of a uniform pressure jump P (lattice units) at the nodes'
/// current positions: 0 gives zero forces, an unstressed membrane; P > 0 the inward pull of a uniform
/// tension, as a pressurized capsule's.
class PrescribedForceMembrane final : public protocol::Participant {
public:
    explicit PrescribedForceMembrane(double pressure)
        : pressure_(pressure) {}
    protocol::ParticipantIdentity identity() const override;
    protocol::Message setup(const protocol::Message& setup) override;
    void step(const protocol::Message& request, protocol::Message& reply,
              protocol::StepContext& context) override;

private:
    double pressure_;
    std::vector<std::int32_t> triangles_;
    std::size_t node_count_ = 0;
    std::vector<double> forces_;
};

} // namespace capsim::replay
