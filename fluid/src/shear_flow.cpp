#include "capsim/fluid/shear_flow.hpp"

#include "capsim/core/error.hpp"
#include "capsim/fluid/lattice.hpp"

#include <algorithm>
#include <chrono>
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
    if (c.refinement) {
        CAPSIM_VERIFY(
            c.nx % 2 == 0 && c.ny % 2 == 0 && c.nz % 2 == 0,
            "a fluid with a refinement box needs even extents (the coarse block has half the nodes); got "
                << c.nx << " x " << c.ny << " x " << c.nz);
        validate_refinement(*c.refinement, {c.nx, c.ny, c.nz});
    }
}

ShearFlowSolver::ShearFlowSolver(const ShearFlowConfig& config)
    : config_(validated(config)) {
    const double k = config.shear_rate;
    const double middle = config.nz / 2.0;
    const auto shear = [k, middle](const std::array<double, 3>& x) {
        FlowState s;
        s.velocity = {k * (x[2] - middle), 0.0, 0.0};
        s.velocity_gradient[0][2] = k;
        return s;
    };
    if (config.refinement) {
        const BlockGeometry coarse{{config.nx / 2, config.ny / 2, config.nz / 2}, {0.0, 0.0, 0.0}, 2.0};
        lattice_ = std::make_unique<TwoLevelLattice>(coarse, faces_of(config), config.tau, *config.refinement,
                                                     config.threads, config.precision);
        lattice_->initialize(shear);
        last_ = summarize(lattice_->fine());
        initial_mass_ = cached_mass_ = lattice_->totals().mass;
    } else {
        single_ = std::make_unique<Block>(geometry_of(config), faces_of(config), config.tau, config.threads,
                                          config.precision);
        initialize_flow(*single_, shear);
        last_ = summarize(*single_);
        initial_mass_ = last_.mass;
    }
}

std::vector<const Block*> ShearFlowSolver::blocks() const {
    if (lattice_) {
        return {&lattice_->coarse(), &lattice_->fine()};
    }
    return {single_.get()};
}

void ShearFlowSolver::check_finite(const Block& block, const StepSummary& summary) const {
    if (summary.nonfinite_row < 0) {
        return;
    }
    const BlockGeometry& g = block.geometry();
    const auto n = block.cells();
    const int nx = g.extent[0];
    const std::vector<double> rho = block.density();
    auto u = block.velocity();
    const char* which = lattice_ ? (&block == &lattice_->fine() ? "fine block " : "coarse block ") : "";
    for (int i = 0; i < nx; ++i) {
        const std::int64_t c = summary.nonfinite_row * nx + i;
        const bool bad = !std::isfinite(rho[c]) || !std::isfinite(u[c]) || !std::isfinite(u[n + c]) ||
                         !std::isfinite(u[2 * n + c]);
        const auto cell = g.cell_of_index(c);
        const auto p = g.node_position(cell[0], cell[1], cell[2]);
        CAPSIM_VERIFY(!bad, "fluid diverged at step "
                                << step_ + 1 << ": " << which << "cell (" << cell[0] << ", " << cell[1]
                                << ", " << cell[2] << ") at (" << p[0] << ", " << p[1] << ", " << p[2]
                                << ") has density " << rho[c] << " and velocity (" << u[c] << ", " << u[n + c]
                                << ", " << u[2 * n + c] << ")");
    }
    CAPSIM_VERIFY(false, "fluid diverged at step " << step_ + 1 << " in " << which << "row "
                                                   << summary.nonfinite_row);
}

void ShearFlowSolver::advance(std::span<const double> X, std::span<const double> F, std::span<double> U) {
    CAPSIM_VERIFY(X.size() == F.size() && X.size() == U.size(),
                  "advance got " << X.size() << " position, " << F.size() << " force and " << U.size()
                                 << " velocity values; all three must be 3 per node");
    Block& block = ib_block();
    const BlockGeometry& g = block.geometry();
    const int threads = block.threads();
    using Clock = std::chrono::steady_clock;
    const auto seconds = [](Clock::time_point a, Clock::time_point b) {
        return std::chrono::duration<double>(b - a).count();
    };
    const auto t0 = Clock::now();
    try {
        compute_stencils(g, block.faces(), config_.kernel, X, stencils_, threads);
    } catch (const Error& error) {
        CAPSIM_VERIFY(false, "at step " << step_ + 1 << ": " << error.what()
                                        << (lattice_ ? " (the fine block of the refinement box " : "")
                                        << (lattice_ ? describe(lattice_->box()) + ")" : std::string()));
    }
    if (force_field_dirty_) {
        std::fill(block.force().begin(), block.force().end(), 0.0);
        force_field_dirty_ = false;
    } else {
        clear_stencil_region(g, previous_stencils_, block.force(), threads);
    }
    spread_forces(g, stencils_, F, block.force(), threads);
    // Sparse forcing: only the rows the stencils reach read the force and write the velocity.
    forced_rows_.assign(static_cast<std::size_t>(g.extent[1]) * g.extent[2], 0);
    mark_stencil_rows(g, stencils_, forced_rows_);
    const auto t1 = Clock::now();
    if (lattice_) {
        const InterfaceTimes before = lattice_->times();
        last_ = lattice_->advance(true, false, forced_rows_.data());
        const InterfaceTimes& after = lattice_->times();
        times_.lattice = after.coarse_step - before.coarse_step + after.fine_step - before.fine_step;
        times_.interface = after.interface - before.interface;
        times_.ahead = after.ahead - ahead_counted_;
        ahead_counted_ = after.ahead;
        check_finite(lattice_->coarse(), lattice_->coarse_summary());
    } else {
        last_ = collide_stream(block, true, forced_rows_.data());
        times_.lattice = seconds(t1, Clock::now());
    }
    check_finite(block, last_);
    const auto t2 = Clock::now();
    interpolate_velocity(g, stencils_, block.velocity(), U, threads);
    times_.immersed_boundary = seconds(t0, t1) + seconds(t2, Clock::now());
    std::swap(stencils_, previous_stencils_);
    ++step_;
    // The two-level mass needs a sweep over both blocks (about a step's memory traffic): taken after every
    // mass_sweep_every-th coarse step, when both blocks are at the same time.
    constexpr std::int64_t mass_sweep_every = 64;
    if (lattice_ && step_ % mass_sweep_every == 0) {
        cached_mass_ = lattice_->totals().mass;
    }
}

void ShearFlowSolver::prepare_next_step() {
    if (lattice_) {
        lattice_->prepare_even_step();
    }
}

void ShearFlowSolver::complete_blocks() {
    if (lattice_) {
        lattice_->complete();
    }
    compute_velocity(ib_block());
}

FluidHealth ShearFlowSolver::health() const {
    FluidHealth h;
    h.total_mass = lattice_ ? cached_mass_ : last_.mass;
    h.relative_mass_drift = (h.total_mass - initial_mass_) / initial_mass_;
    // The largest speed of the fine (or only) block and, with two levels, of the coarse block.
    std::vector<std::pair<const Block*, const StepSummary*>> candidates = {{&block(), &last_}};
    if (lattice_) {
        candidates.emplace_back(&lattice_->coarse(), &lattice_->coarse_summary());
    }
    double best = -1.0;
    // The step's summary has the largest |u|^2 and its row; the cell is found from the populations (the
    // velocity field of a row outside the immersed boundary's is not written: sparse forcing).
    for (const auto& [b, summary] : candidates) {
        const BlockGeometry& g = b->geometry();
        const int nx = g.extent[0];
        for (int i = 0; i < nx && summary->max_speed_row >= 0; ++i) {
            const auto cell = g.cell_of_index(summary->max_speed_row * nx + i);
            const auto u = node_velocity(*b, cell[0], cell[1], cell[2]);
            const double u2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
            if (u2 > best) {
                best = u2;
                h.max_mach_cell = cell;
                h.max_mach_position = g.node_position(cell[0], cell[1], cell[2]);
            }
        }
    }
    h.max_mach = std::sqrt(std::max(best, 0.0) / d3q19::cs2);
    return h;
}

void ShearFlowSolver::serialize(StateArchive& archive) {
    archive.integer("step", step_);
    archive.number("initial_mass", initial_mass_);
    archive.number("cached_mass", cached_mass_);
    last_.serialize(archive, "summary");
    if (lattice_) {
        lattice_->serialize(archive);
    } else {
        single_->serialize(archive, "block");
    }
    if (archive.reading()) {
        CAPSIM_VERIFY(step_ >= 0, "restored fluid step " << step_ << " must not be negative");
        previous_stencils_.clear();
        force_field_dirty_ = true;
    }
}

} // namespace capsim::fluid
