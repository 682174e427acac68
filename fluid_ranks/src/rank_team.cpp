// The fluid's ranks as one participant (rank_team.hpp).

#include "capsim/fluid_ranks/rank_team.hpp"

#include "rank_rows.hpp"

#include "capsim/core/error.hpp"
#include "capsim/fluid/lattice.hpp"
#include "capsim/fluid/lattice_boltzmann.hpp"
#include "capsim/fluid_ranks/rank_waits.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <omp.h>
#include <string>

namespace capsim::fluid::ranks {

namespace {

enum Command : std::int64_t {
    setup_command = 1,
    step_command,
    output_command,
    checkpoint_command,
    restore_command,
    stop_command
};

/// The configuration as it travels (a broadcast of plain numbers).
struct ConfigWire {
    std::int64_t nx, ny, nz, threads, kernel, precision, grid[3];
    double tau, shear_rate;
};

ConfigWire to_wire(const ShearFlowConfig& c, const RankGrid& grid) {
    return {c.nx,
            c.ny,
            c.nz,
            c.threads,
            static_cast<std::int64_t>(c.kernel),
            static_cast<std::int64_t>(c.precision),
            {grid.ranks[0], grid.ranks[1], grid.ranks[2]},
            c.tau,
            c.shear_rate};
}

ShearFlowConfig from_wire(const ConfigWire& w, RankGrid& grid) {
    ShearFlowConfig c;
    c.nx = static_cast<int>(w.nx);
    c.ny = static_cast<int>(w.ny);
    c.nz = static_cast<int>(w.nz);
    c.threads = static_cast<int>(w.threads);
    c.kernel = static_cast<DeltaKernel>(w.kernel);
    c.precision = static_cast<PopulationPrecision>(w.precision);
    c.tau = w.tau;
    c.shear_rate = w.shear_rate;
    grid.ranks = {static_cast<int>(w.grid[0]), static_cast<int>(w.grid[1]), static_cast<int>(w.grid[2])};
    return c;
}

/// Broadcasts `bytes` from rank 0; rank 0 waits at most rank_silence_limit_s, the others for ever.
void broadcast(MPI_Comm comm, void* data, std::size_t bytes, bool root, const std::string& what) {
    MPI_Request request;
    check_mpi(MPI_Ibcast(data, static_cast<int>(bytes), MPI_BYTE, 0, comm, &request), "a broadcast");
    const int peer = root ? -1 : 0;
    std::span<MPI_Request> one(&request, 1);
    wait_for(one, std::span<const int>(&peer, 1), what, root);
}

/// A rank's report of one step or of its setup, all numbers: a header, the velocities, the row values, the
/// error's characters.
constexpr std::size_t report_header = 9;

std::vector<double> encode(const RankStepReport& r, std::span<const double> velocities) {
    std::vector<double> m = {static_cast<double>(r.error.size()),     r.max_speed2,
                             static_cast<double>(r.max_speed_row),    r.fastest.speed2,
                             static_cast<double>(r.fastest.cell[0]),  static_cast<double>(r.fastest.cell[1]),
                             static_cast<double>(r.fastest.cell[2]),  static_cast<double>(velocities.size()),
                             static_cast<double>(r.row_values.size())};
    m.insert(m.end(), velocities.begin(), velocities.end());
    m.insert(m.end(), r.row_values.begin(), r.row_values.end());
    for (char c : r.error) {
        m.push_back(static_cast<unsigned char>(c));
    }
    return m;
}

RankStepReport decode(const std::vector<unsigned char>& bytes, std::vector<double>& velocities) {
    std::vector<double> m(bytes.size() / sizeof(double));
    std::memcpy(m.data(), bytes.data(), m.size() * sizeof(double));
    CAPSIM_VERIFY(m.size() >= report_header, "a rank's report has " << m.size() << " numbers");
    RankStepReport r;
    r.max_speed2 = m[1];
    r.max_speed_row = static_cast<std::int64_t>(m[2]);
    r.fastest.speed2 = m[3];
    r.fastest.cell = {static_cast<int>(m[4]), static_cast<int>(m[5]), static_cast<int>(m[6])};
    const auto error_length = static_cast<std::size_t>(m[0]);
    const auto values = static_cast<std::size_t>(m[7]);
    const auto rows = static_cast<std::size_t>(m[8]);
    CAPSIM_VERIFY(m.size() == report_header + values + rows + error_length, "a rank's report is cut short");
    const auto at = m.begin() + report_header;
    velocities.assign(at, at + static_cast<std::ptrdiff_t>(values));
    r.row_values.assign(at + static_cast<std::ptrdiff_t>(values),
                        at + static_cast<std::ptrdiff_t>(values + rows));
    for (auto c = at + static_cast<std::ptrdiff_t>(values + rows); c != m.end(); ++c) {
        r.error.push_back(static_cast<char>(*c));
    }
    return r;
}

/// Puts a rank's row values (its owned rows in order, `per_row` values each) into the whole lattice's
/// array of rows (row j + ny k at [per_row (j + ny k)]).
void place_rows(const RankBox& box, std::span<const double> values, std::size_t per_row,
                std::vector<double>& whole) {
    const std::size_t ny = static_cast<std::size_t>(box.lattice_extent()[1]);
    CAPSIM_VERIFY(values.size() == per_row * static_cast<std::size_t>(box.owned(1) * box.owned(2)),
                  "fluid rank " << box.rank() << " sent " << values.size() << " row values");
    auto at = values.begin();
    for (int k = box.lower()[2]; k < box.upper()[2]; ++k) {
        for (int j = box.lower()[1]; j < box.upper()[1]; ++j) {
            std::copy_n(at, per_row, whole.begin() + static_cast<std::ptrdiff_t>(per_row * (j + ny * k)));
            at += static_cast<std::ptrdiff_t>(per_row);
        }
    }
}

/// The mass as one process's step sums its rows: each of `threads` threads its contiguous range of rows
/// in order (row_partition.hpp's split, which part_range repeats), then the threads' sums in order.
double summed_as_one_process(const std::vector<double>& row_masses, int threads) {
    double total = 0.0;
    for (int t = 0; t < threads; ++t) {
        const auto [begin, end] = part_range(static_cast<int>(row_masses.size()), threads, t);
        double part = 0.0;
        for (int r = begin; r < end; ++r) {
            part += row_masses[static_cast<std::size_t>(r)];
        }
        total += part;
    }
    return total;
}

void send_to_root(MPI_Comm comm, const std::vector<double>& message, int tag) {
    check_mpi(MPI_Send(message.data(), static_cast<int>(message.size()), MPI_DOUBLE, 0, tag, comm),
              "a send to rank 0");
}

void send_bytes_to_root(MPI_Comm comm, const std::vector<unsigned char>& message) {
    check_mpi(MPI_Send(message.data(), static_cast<int>(message.size()), MPI_BYTE, 0, state_rows, comm),
              "a send of the state's rows to rank 0");
}

} // namespace

namespace {

/// The whole lattice's block, for a checkpoint or output on rank 0.
std::unique_ptr<Block> lattice_block(const RankSolver& solver, const BlockGeometry& lattice) {
    const ShearFlowConfig& c = solver.config();
    const double speed = c.shear_rate * c.nz / 2.0;
    return std::make_unique<Block>(lattice, shear_faces({-speed, 0.0, 0.0}, {speed, 0.0, 0.0}), c.tau,
                                   c.threads, c.precision);
}

RankBox box_of_rank(const RankSolver& solver, int rank) {
    const ShearFlowConfig& c = solver.config();
    const double speed = c.shear_rate * c.nz / 2.0;
    return RankBox({c.nx, c.ny, c.nz}, shear_faces({-speed, 0.0, 0.0}, {speed, 0.0, 0.0}),
                   solver.box().grid(), rank);
}

} // namespace

bool launched_by_mpirun() {
    return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMIX_RANK") != nullptr;
}

void RankTeam::command(int what, std::int64_t a) {
    std::int64_t header[2] = {what, a};
    try {
        broadcast(comm_, header, sizeof header, true, "rank 0's next command");
    } catch (const Error&) {
        broken_ = true;
        throw;
    }
}

RankTeam::RankTeam(const ShearFlowConfig& config, std::optional<RankGrid> grid, MPI_Comm comm)
    : comm_(comm)
    , lattice_{{config.nx, config.ny, config.nz}, {0.0, 0.0, 0.0}, 1.0} {
    MPI_Comm_size(comm, &size_);
    const RankGrid chosen = grid ? *grid : choose_rank_grid(size_, lattice_.extent);
    validate_rank_grid(chosen, size_, lattice_.extent);
    CAPSIM_VERIFY(!config.refinement, "the fluid on " << size_ << " ranks runs one grid: a refinement box ("
                                                      << describe(*config.refinement) << ") needs one rank");
    validate(config);
    command(setup_command);
    ConfigWire wire = to_wire(config, chosen);
    broadcast(comm_, &wire, sizeof wire, true, "the setup");
    solver_ = std::make_unique<RankSolver>(config, chosen, comm);
    // The initial mass as one process takes it (summarize: the cells in order), from every rank's densities.
    for (int r = 0; r < size_; ++r) {
        boxes_.push_back(box_of_rank(*solver_, r));
    }
    const std::size_t nx = static_cast<std::size_t>(config.nx);
    std::vector<double> density(nx * static_cast<std::size_t>(config.ny) *
                                static_cast<std::size_t>(config.nz));
    place_rows(boxes_[0], solver_->owned_density(), nx, density);
    std::string failed;
    for (int r = 1; r < size_; ++r) {
        std::vector<double> velocities;
        const RankStepReport ready = decode(receive_from(comm_, r, step_result, "its setup"), velocities);
        if (!ready.error.empty()) {
            failed = failed.empty() ? "fluid rank " + std::to_string(r) + ": " + ready.error : failed;
            continue;
        }
        place_rows(boxes_[static_cast<std::size_t>(r)], ready.row_values, nx, density);
    }
    for (double rho : density) {
        initial_mass_ += rho;
    }
    if (!failed.empty()) {
        broken_ = true;
        CAPSIM_VERIFY(false, failed);
    }
}

RankTeam::~RankTeam() {
    if (broken_) {
        std::cerr << "capsim-fluid: stopping every rank (MPI_Abort): one fell silent or failed\n";
        MPI_Abort(comm_, 1);
    }
    try {
        command(stop_command);
    } catch (const Error& error) {
        std::cerr << "capsim-fluid: " << error.what() << "; stopping every rank (MPI_Abort)\n";
        MPI_Abort(comm_, 1);
    }
}

void RankTeam::advance(std::span<const double> X, std::span<const double> F, std::span<double> U) {
    CAPSIM_VERIFY(X.size() == F.size() && X.size() == U.size(),
                  "advance got " << X.size() << " position, " << F.size() << " force and " << U.size()
                                 << " velocity values; all three must be 3 per node");
    command(step_command, static_cast<std::int64_t>(X.size()));
    std::vector<double> nodes(X.begin(), X.end());
    nodes.insert(nodes.end(), F.begin(), F.end());
    const std::string which = "the nodes of step " + std::to_string(solver_->step() + 1);
    try {
        broadcast(comm_, nodes.data(), nodes.size() * sizeof(double), true, which);
    } catch (const Error&) {
        broken_ = true;
        throw;
    }
    RankStepReport mine;
    try {
        mine = solver_->advance(X, F, U);
    } catch (const Error&) {
        // A node's refusal comes to every rank alike before any message; a silent neighbour does not.
        broken_ = broken_ || solver_->met_neighbours();
        throw;
    }
    std::vector<RankStepReport> reports{mine};
    std::vector<double> velocities;
    for (int r = 1; r < size_; ++r) {
        try {
            reports.push_back(decode(
                receive_from(comm_, r, step_result, "its part of step " + std::to_string(solver_->step())),
                velocities));
        } catch (const Error&) {
            broken_ = true;
            throw;
        }
        std::size_t m = 0;
        for (std::size_t n = 0; 3 * n < U.size(); ++n) {
            if (solver_->owner_of_node(static_cast<std::int64_t>(n)) == r) {
                CAPSIM_VERIFY(m + 3 <= velocities.size(), "fluid rank " << r << " sent too few velocities");
                std::copy_n(velocities.begin() + static_cast<std::ptrdiff_t>(m), 3, U.begin() + 3 * n);
                m += 3;
            }
        }
    }
    // The health of the whole lattice: the largest speed as one process finds it (the lowest row of the
    // largest |u|^2, then its fastest node), the mass of every row summed as one process sums them.
    std::vector<double> row_masses(static_cast<std::size_t>(lattice_.extent[1]) * lattice_.extent[2]);
    const RankStepReport* fastest = nullptr;
    for (std::size_t r = 0; r < reports.size(); ++r) {
        CAPSIM_VERIFY(reports[r].error.empty(),
                      reports[r].error << (r > 0 ? " (fluid rank " + std::to_string(r) + ")" : ""));
        place_rows(boxes_[r], reports[r].row_values, 1, row_masses);
        const RankStepReport& p = reports[r];
        if (p.max_speed_row >= 0 &&
            (fastest == nullptr || p.max_speed2 > fastest->max_speed2 ||
             (p.max_speed2 == fastest->max_speed2 && p.max_speed_row < fastest->max_speed_row))) {
            fastest = &p;
        }
    }
    const int threads = solver_->config().threads > 0 ? solver_->config().threads : omp_get_max_threads();
    const double mass = summed_as_one_process(row_masses, threads);
    health_.total_mass = mass;
    health_.relative_mass_drift = (mass - initial_mass_) / initial_mass_;
    if (fastest != nullptr) {
        health_.max_mach = std::sqrt(std::max(fastest->fastest.speed2, 0.0) / d3q19::cs2);
        health_.max_mach_cell = fastest->fastest.cell;
        health_.max_mach_position = lattice_.node_position(fastest->fastest.cell[0], fastest->fastest.cell[1],
                                                           fastest->fastest.cell[2]);
        last_.max_speed2 = fastest->max_speed2;
        last_.max_speed_row = fastest->max_speed_row;
    }
    last_.mass = mass;
}

std::unique_ptr<Block> RankTeam::gather_block(int kind) {
    command(kind);
    std::unique_ptr<Block> whole = lattice_block(*solver_, lattice_);
    std::vector<unsigned char> rows;
    if (kind == output_command) {
        compute_velocity(solver_->block());
    }
    stream_owned_rows(solver_->block(), solver_->box(), false, true, rows);
    stream_owned_rows(*whole, solver_->box(), true, false, rows);
    for (int r = 1; r < size_; ++r) {
        try {
            rows = receive_from(comm_, r, state_rows, "its rows of the fluid's state");
        } catch (const Error&) {
            broken_ = true;
            throw;
        }
        const RankBox box = box_of_rank(*solver_, r);
        std::vector<unsigned char> expected;
        stream_owned_rows(*whole, box, true, true, expected);
        CAPSIM_VERIFY(rows.size() == expected.size(), "fluid rank " << r << " sent " << rows.size()
                                                                    << " bytes of its state, not "
                                                                    << expected.size());
        stream_owned_rows(*whole, box, true, false, rows);
    }
    return whole;
}

LatticeFields RankTeam::gather_fields() {
    const std::unique_ptr<Block> whole = gather_block(output_command);
    return {lattice_,
            whole->density(),
            {whole->velocity().begin(), whole->velocity().end()},
            {whole->force().begin(), whole->force().end()}};
}

void RankTeam::serialize(StateArchive& archive) {
    // The names and the order of ShearFlowSolver::serialize, with one block: the one-process layout.
    std::unique_ptr<Block> whole =
        archive.reading() ? lattice_block(*solver_, lattice_) : gather_block(checkpoint_command);
    std::int64_t step_count = solver_->step();
    double cached_mass = 0.0;
    archive.integer("step", step_count);
    archive.number("initial_mass", initial_mass_);
    archive.number("cached_mass", cached_mass);
    last_.serialize(archive, "summary");
    whole->serialize(archive, "block");
    if (!archive.reading()) {
        return;
    }
    CAPSIM_VERIFY(step_count >= 0, "restored fluid step " << step_count << " must not be negative");
    command(restore_command, step_count);
    std::vector<unsigned char> rows;
    for (int r = 1; r < size_; ++r) {
        stream_owned_rows(*whole, box_of_rank(*solver_, r), true, true, rows);
        check_mpi(MPI_Send(rows.data(), static_cast<int>(rows.size()), MPI_BYTE, r, state_rows, comm_),
                  "a send of the state's rows");
    }
    stream_owned_rows(*whole, solver_->box(), true, true, rows);
    stream_owned_rows(solver_->block(), solver_->box(), false, false, rows);
    solver_->set_step(step_count);
    solver_->forget_stencils();
}

namespace {

/// One step on a rank other than 0: its report and its nodes' velocities go to rank 0.
void step_other_rank(MPI_Comm comm, RankSolver& solver, std::int64_t values) {
    std::vector<double> nodes(static_cast<std::size_t>(2 * values));
    broadcast(comm, nodes.data(), nodes.size() * sizeof(double), false, "the nodes");
    const std::span<const double> X(nodes.data(), static_cast<std::size_t>(values));
    const std::span<const double> F(nodes.data() + values, static_cast<std::size_t>(values));
    std::vector<double> U(static_cast<std::size_t>(values), 0.0);
    RankStepReport report;
    try {
        report = solver.advance(X, F, U);
    } catch (const Error& error) {
        if (!solver.met_neighbours()) {
            return; // a refusal of the nodes, which rank 0 met too and reports
        }
        report.error = error.what();
    }
    std::vector<double> owned;
    for (std::int64_t n : solver.owned_nodes()) {
        owned.insert(owned.end(), U.begin() + 3 * n, U.begin() + 3 * n + 3);
    }
    send_to_root(comm, encode(report, owned), step_result);
}

} // namespace

int serve_other_rank(MPI_Comm comm) {
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    std::unique_ptr<RankSolver> solver;
    while (true) {
        std::int64_t header[2] = {0, 0};
        broadcast(comm, header, sizeof header, false, "rank 0's next command");
        if (header[0] == stop_command) {
            return 0;
        }
        if (header[0] == setup_command) {
            ConfigWire wire{};
            broadcast(comm, &wire, sizeof wire, false, "the setup");
            RankStepReport ready;
            try {
                RankGrid grid;
                const ShearFlowConfig config = from_wire(wire, grid);
                solver = std::make_unique<RankSolver>(config, grid, comm);
                ready.row_values = solver->owned_density();
            } catch (const std::exception& error) {
                ready.error = error.what();
            }
            send_to_root(comm, encode(ready, {}), step_result);
            continue;
        }
        CAPSIM_VERIFY(solver != nullptr,
                      "fluid rank " << rank << " got command " << header[0] << " before its setup");
        std::vector<unsigned char> rows;
        switch (header[0]) {
        case step_command:
            step_other_rank(comm, *solver, header[1]);
            break;
        case output_command:
            compute_velocity(solver->block());
            [[fallthrough]];
        case checkpoint_command:
            stream_owned_rows(solver->block(), solver->box(), false, true, rows);
            send_bytes_to_root(comm, rows);
            break;
        case restore_command:
            rows = receive_from(comm, 0, state_rows, "the restored state", false);
            stream_owned_rows(solver->block(), solver->box(), false, false, rows);
            solver->set_step(header[1]);
            solver->forget_stencils();
            break;
        default:
            CAPSIM_VERIFY(false, "fluid rank " << rank << " got the unknown command " << header[0]);
        }
    }
}

} // namespace capsim::fluid::ranks
