// The fluid's ranks as one participant (rank_team.hpp).

#include "capsim/fluid_ranks/rank_team.hpp"

#include "rank_rows.hpp"

#include "capsim/core/error.hpp"
#include "capsim/fluid/lattice.hpp"
#include "capsim/fluid/lattice_boltzmann.hpp"
#include "capsim/fluid_ranks/rank_waits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <omp.h>
#include <sstream>
#include <string>
#include <unistd.h>

namespace capsim::fluid::ranks {

namespace {

enum Command : std::int64_t {
    setup_command = 1,
    step_command,
    output_command,
    checkpoint_command,
    restore_command,
    end_team_command, // the team ends: the ranks drop their solvers and wait for the next setup
    exit_command      // the fluid ends: serve_other_rank returns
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

/// Sends `bytes` from rank 0 to every other rank; rank 0 waits at most rank_silence_limit_s and names the
/// ranks that did not take them, the others wait for ever. Sends one by one rather than MPI_Ibcast, whose
/// root cannot tell which rank holds it up; at hundreds of ranks a tree of sends would replace it.
void broadcast(MPI_Comm comm, void* data, std::size_t bytes, bool root, const std::string& what,
               Patience others = Patience::next_command) {
    std::vector<MPI_Request> requests;
    std::vector<int> peers;
    if (root) {
        int size = 1;
        MPI_Comm_size(comm, &size);
        for (int r = 1; r < size; ++r) {
            requests.emplace_back();
            check_mpi(
                MPI_Isend(data, static_cast<int>(bytes), MPI_BYTE, r, command_data, comm, &requests.back()),
                "a send of rank 0's command");
            peers.push_back(r);
        }
    } else {
        requests.emplace_back();
        check_mpi(MPI_Irecv(data, static_cast<int>(bytes), MPI_BYTE, 0, command_data, comm, &requests.back()),
                  "a receive of rank 0's command");
        peers.push_back(0);
    }
    wait_for(requests, peers, what, root ? Patience::within_step : others);
}

/// A rank's report of one step or of its setup, all numbers: a header, the velocities, the row values, the
/// error's characters.
constexpr std::size_t report_header = 11;

std::vector<double> encode(const RankStepReport& r, std::span<const double> velocities) {
    std::vector<double> m = {static_cast<double>(r.error.size()),
                             r.max_speed2,
                             static_cast<double>(r.max_speed_row),
                             r.fastest.speed2,
                             static_cast<double>(r.fastest.cell[0]),
                             static_cast<double>(r.fastest.cell[1]),
                             static_cast<double>(r.fastest.cell[2]),
                             static_cast<double>(velocities.size()),
                             static_cast<double>(r.row_values.size()),
                             static_cast<double>(r.pid),
                             static_cast<double>(r.machine)};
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
    r.pid = static_cast<long>(m[9]);
    r.machine = static_cast<std::uint32_t>(m[10]);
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

} // namespace

namespace {

/// The whole lattice's block, for a checkpoint or output on rank 0.
std::unique_ptr<Block> lattice_block(const RankSolver& solver, const BlockGeometry& lattice) {
    const ShearFlowConfig& c = solver.config();
    const double speed = c.shear_rate * c.nz / 2.0;
    return std::make_unique<Block>(lattice, shear_faces({-speed, 0.0, 0.0}, {speed, 0.0, 0.0}), c.tau,
                                   c.threads, c.precision);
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
    , lattice_{{config.nx, config.ny, config.nz}, {0.0, 0.0, 0.0}, 1.0}
    , lattice_faces_(shear_faces({-config.shear_rate * config.nz / 2.0, 0.0, 0.0},
                                 {config.shear_rate * config.nz / 2.0, 0.0, 0.0})) {
    MPI_Comm_size(comm, &size_);
    CAPSIM_VERIFY(!config.refinement, "the fluid on " << size_ << " ranks runs one grid: a refinement box ("
                                                      << describe(*config.refinement)
                                                      << ") needs one process");
    validate(config);
    const RankGrid chosen = grid ? *grid : choose_rank_grid(size_, lattice_.extent);
    validate_rank_grid(chosen, size_, lattice_.extent);
    for (int r = 0; r < size_; ++r) {
        boxes_.emplace_back(lattice_.extent, lattice_faces_, chosen, r);
    }
    command(setup_command);
    ConfigWire wire = to_wire(config, chosen);
    broadcast(comm_, &wire, sizeof wire, true, "the setup");
    // Every rank's ready is taken, whatever rank 0's own solver did, so that no report is left behind for
    // the next team; a team that could not start is ended on every rank before the error is thrown.
    std::string failed;
    std::vector<RankStepReport> reports(1);
    try {
        solver_ = std::make_unique<RankSolver>(config, chosen, comm);
        reports[0] = solver_->initial_report();
    } catch (const Error& error) {
        failed = error.what();
    }
    std::vector<RankProcess> processes;
    std::ostringstream pids;
    pids << getpid();
    for (int r = 1; r < size_; ++r) {
        std::vector<double> velocities;
        reports.push_back(decode(receive_from(comm_, r, step_result, "its setup"), velocities));
        if (!reports.back().error.empty() && failed.empty()) {
            failed = "fluid rank " + std::to_string(r) + ": " + reports.back().error;
        }
        processes.push_back({r, reports.back().pid, reports.back().machine == machine_number()});
        pids << ", " << reports.back().pid;
    }
    if (!failed.empty()) {
        command(end_team_command);
        CAPSIM_VERIFY(false, failed);
    }
    watch_rank_processes(processes);
    std::cerr << "capsim-fluid: " << size_ << " ranks, rank grid " << describe(chosen) << ", pids "
              << pids.str() << " (rank 0 first)\n";
    // The initial mass and largest speed as one process takes them (summarize: the cells in order).
    const std::size_t nx = static_cast<std::size_t>(config.nx);
    std::vector<double> density(nx * static_cast<std::size_t>(config.ny) *
                                static_cast<std::size_t>(config.nz));
    for (int r = 0; r < size_; ++r) {
        place_rows(boxes_[static_cast<std::size_t>(r)], reports[static_cast<std::size_t>(r)].row_values, nx,
                   density);
    }
    for (double rho : density) {
        initial_mass_ += rho;
    }
    take_health(reports, initial_mass_);
}

RankTeam::~RankTeam() {
    if (broken_) {
        std::cerr << "capsim-fluid: stopping every rank (MPI_Abort): one fell silent or failed\n";
        MPI_Abort(comm_, 1);
    }
    try {
        command(end_team_command);
    } catch (const Error& error) {
        std::cerr << "capsim-fluid: " << error.what() << "; stopping every rank (MPI_Abort)\n";
        MPI_Abort(comm_, 1);
    }
}

void RankTeam::take_health(const std::vector<RankStepReport>& reports, double mass) {
    // The largest speed as one process finds it: the lowest row of the largest |u|^2, then its fastest node.
    const RankStepReport* fastest = nullptr;
    for (const RankStepReport& p : reports) {
        if (p.max_speed_row >= 0 &&
            (fastest == nullptr || p.max_speed2 > fastest->max_speed2 ||
             (p.max_speed2 == fastest->max_speed2 && p.max_speed_row < fastest->max_speed_row))) {
            fastest = &p;
        }
    }
    last_ = StepSummary{};
    last_.mass = mass;
    if (fastest != nullptr) {
        last_.max_speed2 = fastest->max_speed2;
        last_.max_speed_row = fastest->max_speed_row;
    }
    health_from(mass, fastest != nullptr ? fastest->fastest : FastestNode{});
}

void RankTeam::health_from(double mass, const FastestNode& fastest) {
    health_ = FluidHealth{};
    health_.total_mass = mass;
    health_.relative_mass_drift = (mass - initial_mass_) / initial_mass_;
    health_.max_mach = std::sqrt(std::max(fastest.speed2, 0.0) / d3q19::cs2);
    health_.max_mach_cell = fastest.cell;
    health_.max_mach_position = lattice_.node_position(fastest.cell[0], fastest.cell[1], fastest.cell[2]);
}

std::vector<std::vector<std::int64_t>> RankTeam::nodes_of_ranks(std::span<const double> X) const {
    // A node goes to every rank whose velocity frame (owned box and 2 cells beyond a shared face) a cell
    // of its stencil lies in: the ranks that own one of the cells c - 3 ... c + 4 around the stencil's
    // second cell c = floor(x - 1/2) along y and along z (parts own at least 4 cells, so at most 3 parts a
    // direction). Along an axis kept whole that is the one part.
    const RankGrid& grid = solver_->box().grid();
    std::vector<std::vector<std::int64_t>> nodes(static_cast<std::size_t>(size_));
    const auto parts_near = [this, &grid](int axis, double x, std::array<int, 3>& out) {
        const int n = lattice_.extent[axis];
        const int parts = grid.ranks[axis];
        int count = 0;
        const int c = static_cast<int>(std::floor(x - 0.5));
        for (int cell = c - 3; cell <= c + 4 && parts > 1; ++cell) {
            const bool periodic = axis == 1; // y wraps; z has walls
            if (!periodic && (cell < 0 || cell >= n)) {
                continue;
            }
            const int part = part_of(n, parts, ((cell % n) + n) % n);
            if (std::find(out.begin(), out.begin() + count, part) == out.begin() + count) {
                out[static_cast<std::size_t>(count++)] = part;
            }
        }
        if (parts == 1) {
            out[0] = 0;
            count = 1;
        }
        return count;
    };
    for (std::size_t v = 0; 3 * v < X.size(); ++v) {
        std::array<int, 3> ys{}, zs{};
        const int ny = parts_near(1, X[3 * v + 1], ys);
        const int nz = parts_near(2, X[3 * v + 2], zs);
        for (int a = 0; a < ny; ++a) {
            for (int b = 0; b < nz; ++b) {
                nodes[static_cast<std::size_t>(ys[a] + grid.ranks[1] * zs[b])].push_back(
                    static_cast<std::int64_t>(v));
            }
        }
    }
    return nodes;
}

void RankTeam::advance(std::span<const double> X, std::span<const double> F, std::span<double> U) {
    CAPSIM_VERIFY(X.size() == F.size() && X.size() == U.size(),
                  "advance got " << X.size() << " position, " << F.size() << " force and " << U.size()
                                 << " velocity values; all three must be 3 per node");
    // The nodes are judged here, before any rank is told of the step, with the one-process solver's words.
    try {
        compute_stencils(lattice_, lattice_faces_, solver_->config().kernel, X, stencils_,
                         solver_->config().threads);
    } catch (const Error& error) {
        CAPSIM_VERIFY(false, "at step " << solver_->step() + 1 << ": " << error.what());
    }
    check_forces_finite(F);
    const std::vector<std::vector<std::int64_t>> nodes = nodes_of_ranks(X);
    command(step_command, solver_->step());
    std::vector<std::vector<double>> messages(static_cast<std::size_t>(size_));
    std::vector<MPI_Request> requests;
    std::vector<int> peers;
    for (int r = 1; r < size_; ++r) {
        std::vector<double>& m = messages[static_cast<std::size_t>(r)];
        for (std::int64_t v : nodes[static_cast<std::size_t>(r)]) {
            m.insert(m.end(), {static_cast<double>(v), X[3 * v], X[3 * v + 1], X[3 * v + 2], F[3 * v],
                               F[3 * v + 1], F[3 * v + 2]});
        }
        requests.emplace_back();
        check_mpi(MPI_Isend(m.data(), static_cast<int>(m.size()), MPI_DOUBLE, r, step_nodes, comm_,
                            &requests.back()),
                  "a send of a rank's nodes");
        peers.push_back(r);
    }
    std::vector<double> mine_x, mine_f;
    for (std::int64_t v : nodes[0]) {
        mine_x.insert(mine_x.end(), X.begin() + 3 * v, X.begin() + 3 * v + 3);
        mine_f.insert(mine_f.end(), F.begin() + 3 * v, F.begin() + 3 * v + 3);
    }
    RankStepReport mine;
    try {
        mine = solver_->advance(nodes[0], mine_x, mine_f);
        wait_for(requests, peers, "its nodes of step " + std::to_string(solver_->step()));
    } catch (const Error&) {
        broken_ = true;
        throw;
    }
    // Each rank's velocities are those of the nodes it owns, ascending: the owner of a node is the rank of
    // its stencil's second cell.
    std::vector<std::vector<std::int64_t>> owned(static_cast<std::size_t>(size_));
    for (std::size_t v = 0; v < stencils_.size(); ++v) {
        owned[static_cast<std::size_t>(solver_->box().owner_of(stencils_[v].iy[1], stencils_[v].iz[1]))]
            .push_back(static_cast<std::int64_t>(v));
    }
    std::vector<RankStepReport> reports{mine};
    std::vector<double> velocities = solver_->owned_velocities();
    for (int r = 0; r < size_; ++r) {
        if (r > 0) {
            try {
                reports.push_back(decode(receive_from(comm_, r, step_result,
                                                      "its part of step " + std::to_string(solver_->step())),
                                         velocities));
            } catch (const Error&) {
                broken_ = true;
                throw;
            }
        }
        const std::vector<std::int64_t>& theirs = owned[static_cast<std::size_t>(r)];
        CAPSIM_VERIFY(velocities.size() == 3 * theirs.size(),
                      "fluid rank " << r << " sent " << velocities.size() << " velocity values for its "
                                    << theirs.size() << " nodes");
        for (std::size_t m = 0; m < theirs.size(); ++m) {
            std::copy_n(velocities.begin() + static_cast<std::ptrdiff_t>(3 * m), 3,
                        U.begin() + 3 * theirs[m]);
        }
    }
    // The mass of every row summed as one process sums them (its threads' split of the rows).
    std::vector<double> row_masses(static_cast<std::size_t>(lattice_.extent[1]) * lattice_.extent[2]);
    for (std::size_t r = 0; r < reports.size(); ++r) {
        CAPSIM_VERIFY(reports[r].error.empty(),
                      reports[r].error << (r > 0 ? " (fluid rank " + std::to_string(r) + ")" : ""));
        place_rows(boxes_[r], reports[r].row_values, 1, row_masses);
    }
    const int threads = solver_->config().threads > 0 ? solver_->config().threads : omp_get_max_threads();
    take_health(reports, summed_as_one_process(row_masses, threads));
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
            rows = receive_stream(comm_, r, state_rows, "its rows of the fluid's state");
        } catch (const Error&) {
            broken_ = true;
            throw;
        }
        const RankBox& box = boxes_[static_cast<std::size_t>(r)];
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
        stream_owned_rows(*whole, boxes_[static_cast<std::size_t>(r)], true, true, rows);
        send_stream(comm_, r, state_rows, rows);
    }
    stream_owned_rows(*whole, solver_->box(), true, true, rows);
    stream_owned_rows(solver_->block(), solver_->box(), false, false, rows);
    solver_->set_step(step_count);
    solver_->forget_stencils();
    // The health as the restored one process gives it: the saved summary's mass and row, that row's
    // fastest node in the restored populations.
    health_from(last_.mass, fastest_node_in_row(*whole, last_.max_speed_row));
}

namespace {

/// One step on a rank other than 0: its report and its nodes' velocities go to rank 0.
void step_other_rank(MPI_Comm comm, RankSolver& solver) {
    const std::vector<unsigned char> bytes =
        receive_from(comm, 0, step_nodes, "its nodes", Patience::after_command);
    std::vector<double> m(bytes.size() / sizeof(double));
    std::memcpy(m.data(), bytes.data(), m.size() * sizeof(double));
    std::vector<std::int64_t> nodes;
    std::vector<double> X, F;
    for (std::size_t at = 0; at + 7 <= m.size(); at += 7) {
        nodes.push_back(static_cast<std::int64_t>(m[at]));
        X.insert(X.end(), m.begin() + static_cast<std::ptrdiff_t>(at + 1),
                 m.begin() + static_cast<std::ptrdiff_t>(at + 4));
        F.insert(F.end(), m.begin() + static_cast<std::ptrdiff_t>(at + 4),
                 m.begin() + static_cast<std::ptrdiff_t>(at + 7));
    }
    RankStepReport report;
    try {
        report = solver.advance(nodes, X, F);
    } catch (const Error& error) {
        report.error = error.what();
    }
    send_to_root(comm, encode(report, solver.owned_velocities()), step_result);
}

} // namespace

void release_other_ranks(MPI_Comm comm) {
    std::int64_t header[2] = {exit_command, 0};
    broadcast(comm, header, sizeof header, true, "rank 0's last command");
}

int serve_other_rank(MPI_Comm comm) {
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    std::unique_ptr<RankSolver> solver;
    while (true) {
        std::int64_t header[2] = {0, 0};
        broadcast(comm, header, sizeof header, false, "rank 0's next command");
        if (header[0] == exit_command) {
            return 0;
        }
        if (header[0] == end_team_command) {
            solver.reset();
            continue;
        }
        if (header[0] == setup_command) {
            ConfigWire wire{};
            broadcast(comm, &wire, sizeof wire, false, "the setup");
            RankStepReport ready;
            try {
                RankGrid grid;
                const ShearFlowConfig config = from_wire(wire, grid);
                solver = std::make_unique<RankSolver>(config, grid, comm);
                ready = solver->initial_report();
            } catch (const std::exception& error) {
                ready.error = error.what();
            }
            ready.pid = static_cast<long>(getpid());
            ready.machine = machine_number();
            send_to_root(comm, encode(ready, {}), step_result);
            continue;
        }
        CAPSIM_VERIFY(solver != nullptr,
                      "fluid rank " << rank << " got command " << header[0] << " before its setup");
        std::vector<unsigned char> rows;
        switch (header[0]) {
        case step_command:
            step_other_rank(comm, *solver);
            break;
        case output_command:
            compute_velocity(solver->block());
            [[fallthrough]];
        case checkpoint_command:
            stream_owned_rows(solver->block(), solver->box(), false, true, rows);
            send_stream(comm, 0, state_rows, rows);
            break;
        case restore_command:
            rows = receive_stream(comm, 0, state_rows, "the restored state", Patience::next_command);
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
