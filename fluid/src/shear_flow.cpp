#include "capsim/fluid/shear_flow.hpp"

#include "capsim/core/error.hpp"
#include "capsim/fluid/lattice.hpp"

#include <algorithm>
#include <cmath>

namespace capsim::fluid {

namespace {

BlockGeometry geometry_of(const ShearFlowConfig& c) {
    return {{c.nx, c.ny, c.nz}, {0.0, 0.0, 0.0}, 1.0};
}

BlockFaces faces_of(const ShearFlowConfig& c) {
    const double speed = c.shear_rate * c.nz / 2.0;
    return shear_faces({-speed, 0.0, 0.0}, {speed, 0.0, 0.0});
}

const ShearFlowConfig& validated(const ShearFlowConfig& c) {
    validate(c);
    return c;
}

} // namespace

void validate(const ShearFlowConfig& c) {
    CAPSIM_VERIFY(c.tau > 0.5 && std::isfinite(c.tau),
                  "fluid tau = " << c.tau
                                 << " must be greater than 1/2 (nu = (tau - 1/2)/3 must be positive)");
    const int extent[] = {c.nx, c.ny, c.nz};
    const char* names[] = {"nx", "ny", "nz"};
    for (int a = 0; a < 3; ++a) {
        CAPSIM_VERIFY(extent[a] >= 4, "fluid block "
                                          << names[a] << " = " << extent[a]
                                          << " is too small for the 4-point delta kernel: it needs at "
                                             "least 4 nodes");
    }
    CAPSIM_VERIFY(std::isfinite(c.shear_rate), "fluid shear_rate = " << c.shear_rate << " must be finite");
    const double wall_mach = std::abs(c.shear_rate) * c.nz / 2.0 / std::sqrt(d3q19::cs2);
    CAPSIM_VERIFY(wall_mach < 0.5, "fluid wall speed |k| nz / 2 = "
                                       << std::abs(c.shear_rate) * c.nz / 2.0 << " is Mach " << wall_mach
                                       << "; lattice Boltzmann needs Mach well below "
                                          "1 (lower shear_rate or nz, below Mach 0.5)");
    CAPSIM_VERIFY(c.threads >= 0,
                  "fluid threads = " << c.threads << " must be 0 (OpenMP default) or positive");
}

ShearFlowSolver::ShearFlowSolver(const ShearFlowConfig& config)
    : config_(validated(config))
    , block_(geometry_of(config), faces_of(config), config.tau, config.threads) {
    const double k = config.shear_rate;
    const double middle = config.nz / 2.0;
    initialize_flow(block_, [k, middle](const std::array<double, 3>& x) {
        FlowState s;
        s.velocity = {k * (x[2] - middle), 0.0, 0.0};
        s.velocity_gradient[0][2] = k;
        return s;
    });
    last_ = summarize(block_);
    initial_mass_ = last_.mass;
}

void ShearFlowSolver::advance(std::span<const double> X, std::span<const double> F, std::span<double> U) {
    CAPSIM_VERIFY(X.size() == F.size() && X.size() == U.size(),
                  "advance got " << X.size() << " position, " << F.size() << " force and " << U.size()
                                 << " velocity values; all three must be 3 per node");
    const BlockGeometry& g = block_.geometry();
    const int threads = block_.threads();
    compute_stencils(g, block_.faces(), config_.kernel, X, stencils_, threads);
    if (force_field_dirty_) {
        std::fill(block_.force().begin(), block_.force().end(), 0.0);
        force_field_dirty_ = false;
    } else {
        clear_stencil_region(g, previous_stencils_, block_.force(), threads);
    }
    spread_forces(g, stencils_, F, block_.force(), threads);
    last_ = collide_stream(block_, true);
    if (last_.nonfinite_row >= 0) {
        const auto n = block_.cells();
        const int nx = g.extent[0];
        const std::vector<double> rho = block_.density();
        auto u = block_.velocity();
        for (int i = 0; i < nx; ++i) {
            const std::int64_t c = last_.nonfinite_row * nx + i;
            const bool bad = !std::isfinite(rho[c]) || !std::isfinite(u[c]) || !std::isfinite(u[n + c]) ||
                             !std::isfinite(u[2 * n + c]);
            const auto cell = g.cell_of_index(c);
            const auto p = g.node_position(cell[0], cell[1], cell[2]);
            CAPSIM_VERIFY(!bad, "fluid diverged at step " << step_ + 1 << ": cell (" << cell[0] << ", "
                                                          << cell[1] << ", " << cell[2] << ") at (" << p[0]
                                                          << ", " << p[1] << ", " << p[2] << ") has density "
                                                          << rho[c] << " and velocity (" << u[c] << ", "
                                                          << u[n + c] << ", " << u[2 * n + c] << ")");
        }
        CAPSIM_VERIFY(false, "fluid diverged at step " << step_ + 1 << " in row " << last_.nonfinite_row);
    }
    interpolate_velocity(g, stencils_, block_.velocity(), U, threads);
    std::swap(stencils_, previous_stencils_);
    ++step_;
}

FluidHealth ShearFlowSolver::health() const {
    FluidHealth h;
    h.total_mass = last_.mass;
    h.relative_mass_drift = (last_.mass - initial_mass_) / initial_mass_;
    const BlockGeometry& g = block_.geometry();
    const int nx = g.extent[0];
    const auto n = block_.cells();
    auto u = block_.velocity();
    double best = -1.0;
    std::int64_t at = 0;
    for (int i = 0; i < nx && last_.max_speed_row >= 0; ++i) {
        const std::int64_t c = last_.max_speed_row * nx + i;
        const double u2 = u[c] * u[c] + u[n + c] * u[n + c] + u[2 * n + c] * u[2 * n + c];
        if (u2 > best) {
            best = u2;
            at = c;
        }
    }
    h.max_mach = std::sqrt(std::max(best, 0.0) / d3q19::cs2);
    h.max_mach_cell = g.cell_of_index(at);
    h.max_mach_position = g.node_position(h.max_mach_cell[0], h.max_mach_cell[1], h.max_mach_cell[2]);
    return h;
}

void ShearFlowSolver::restore(std::int64_t step, std::span<const double> populations,
                              std::span<const double> force) {
    CAPSIM_VERIFY(step >= 0, "restored fluid step " << step << " must not be negative");
    CAPSIM_VERIFY(force.size() == block_.force().size(), "restored fluid force field has "
                                                             << force.size() << " values; the block needs "
                                                             << block_.force().size());
    block_.restore_populations(populations);
    std::copy(force.begin(), force.end(), block_.force().begin());
    compute_velocity(block_);
    last_ = summarize(block_);
    CAPSIM_VERIFY(last_.nonfinite_row < 0, "restored fluid state has a NaN/Inf density or velocity in row "
                                               << last_.nonfinite_row << " (j + ny k)");
    previous_stencils_.clear();
    force_field_dirty_ = true;
    step_ = step;
}

} // namespace capsim::fluid
