#include "capsim/replay/standins.hpp"

#include "capsim/core/build_info.hpp"
#include "capsim/core/error.hpp"
#include "capsim/core/names.hpp"
#include "capsim/membrane/diagnostics.hpp"
#include "capsim/protocol/ib_kernels.hpp"

#include <cmath>

namespace capsim::replay {

namespace {

std::string version() {
    return std::string(build_version()) + " (" + std::string(build_commit()) + ")";
}

} // namespace

namespace {

struct LinearFlowName {
    const char* name;
    LinearFlow flow;
};
constexpr LinearFlowName linear_flows[] = {
    {"shear", LinearFlow::shear}, {"rotation", LinearFlow::rotation}, {"strain", LinearFlow::strain}};

} // namespace

LinearFlow linear_flow_from_name(const std::string& name) {
    return entry_named(linear_flows, "linear flow", name).flow;
}

protocol::ParticipantIdentity LinearFlowFluid::identity() const {
    protocol::ParticipantIdentity id;
    id.role = "fluid";
    id.solver = "capsim-standin-fluid";
    id.version = version();
    // The field is sampled where the nodes are, exactly: whichever kernel the coupler names, it is the one
    // in use in the sense that matters (every kernel interpolates a linear field to within its first
    // moment; peskin4 exactly).
    for (const std::string_view k : protocol::ib_kernel_names) {
        if (!id.conventions.kernel.empty()) {
            id.conventions.kernel.append(",");
        }
        id.conventions.kernel.append(k);
    }
    return id;
}

protocol::Message LinearFlowFluid::setup(const protocol::Message& setup) {
    const double k = rate_ >= 0 ? rate_ : setup.number("shear_rate");
    CAPSIM_VERIFY(std::isfinite(k), "the shear rate " << k << " is not finite");
    centre_ = {0.5 * setup.number("nx"), 0.5 * setup.number("ny"), 0.5 * setup.number("nz")};
    gradient_.fill(0.0);
    switch (flow_) {
    case LinearFlow::shear:
        gradient_[2] = k; // du/dz
        break;
    case LinearFlow::rotation:
        gradient_[2] = 0.5 * k;
        gradient_[6] = -0.5 * k; // dw/dx
        break;
    case LinearFlow::strain:
        gradient_[2] = 0.5 * k;
        gradient_[6] = 0.5 * k;
        break;
    }
    node_count_ = static_cast<std::size_t>(setup.integer_in("node_count", 1, std::int64_t{1} << 28));
    velocities_.assign(3 * node_count_, 0.0);
    protocol::Message ready(protocol::MessageType::ready, setup.step(), setup.time());
    ready.set("node_count", static_cast<std::int64_t>(node_count_))
        .set("topology_hash", setup.text("topology_hash"));
    if (setup.has("ib_kernel")) {
        ready.set("ib_kernel", setup.text("ib_kernel"));
    }
    return ready;
}

void LinearFlowFluid::step(const protocol::Message& request, protocol::Message& reply,
                           protocol::StepContext&) {
    const auto X = request.f64("positions", node_count_, 3);
    for (std::size_t n = 0; n < node_count_; ++n) {
        for (int i = 0; i < 3; ++i) {
            double u = 0.0;
            for (int j = 0; j < 3; ++j) {
                u += gradient_[3 * i + j] * (X[3 * n + j] - centre_[j]);
            }
            velocities_[3 * n + i] = u;
        }
    }
    reply.add_f64("velocities", velocities_, 3).set("max_mach", 0.0).set("mass_drift", 0.0);
}

protocol::ParticipantIdentity PrescribedForceMembrane::identity() const {
    protocol::ParticipantIdentity id;
    id.role = "membrane";
    id.solver = "capsim-standin-membrane";
    id.version = version();
    id.conventions.kernel = "none";
    return id;
}

protocol::Message PrescribedForceMembrane::setup(const protocol::Message& setup) {
    node_count_ = static_cast<std::size_t>(setup.integer_in("node_count", 1, std::int64_t{1} << 28));
    const protocol::Array& triangles = setup.array("triangles");
    triangles_.assign(triangles.i32().begin(), triangles.i32().end());
    forces_.assign(3 * node_count_, 0.0);
    protocol::Message ready(protocol::MessageType::ready, setup.step(), setup.time());
    ready.set("node_count", static_cast<std::int64_t>(node_count_))
        .set("topology_hash", setup.text("topology_hash"));
    return ready;
}

void PrescribedForceMembrane::step(const protocol::Message& request, protocol::Message& reply,
                                   protocol::StepContext&) {
    const auto X = request.f64("positions", node_count_, 3);
    membrane::volume_gradient(X, triangles_, forces_);
    for (double& f : forces_) {
        f *= -pressure_;
    }
    reply.add_f64("forces", forces_, 3).set("energy", 0.0);
}

} // namespace capsim::replay
