#include "capsim/coupler/coupler_run.hpp"

#include "participant_endpoints.hpp"
#include "run_report.hpp"
#include "step_times.hpp"

#include "capsim/core/build_info.hpp"
#include "capsim/core/error.hpp"
#include "capsim/core/fingerprint.hpp"
#include "capsim/core/names.hpp"
#include "capsim/core/stop_signal.hpp"
#include "capsim/coupler/capsule_diagnostics.hpp"
#include "capsim/coupler/capsule_setup.hpp"
#include "capsim/coupler/checkpoints.hpp"
#include "capsim/coupler/derived_parameters.hpp"
#include "capsim/coupler/exchange_recording.hpp"
#include "capsim/coupler/integrator.hpp"
#include "capsim/coupler/progress.hpp"
#include "capsim/coupler/run_outputs.hpp"
#include "capsim/coupler/volume_budget.hpp"
#include "capsim/io/text_file.hpp"
#include "capsim/membrane/diagnostics.hpp"
#include "capsim/membrane/fem.hpp"
#include "capsim/membrane/law.hpp"
#include "capsim/protocol/session.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

namespace capsim::coupler {

namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

/// After a stop signal the coupler still waits this long for each reply: the step under way is finished and
/// a checkpoint written before the run stops (the participants keep answering for 3 s, participant_main.hpp).
constexpr std::chrono::milliseconds coupler_stop_grace{2'500};

/// BGK's compressibility error grows as Ma^2; past this the run is stopped (DESIGN §7 guards). Healthy
/// capsule runs stay near the wall Mach number, a few hundredths.

double seconds_between(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
}

void write_text(const fs::path& path, const std::string& text) {
    io::write_text_file(path.string(), text); // whole or not at all, a failure named with its reason
}

void verify_finite(std::span<const double> values, const char* what, std::int64_t step) {
    for (std::size_t i = 0; i < values.size(); ++i) {
        CAPSIM_VERIFY(std::isfinite(values[i]), what << " of node " << i / 3 << " (component " << i % 3
                                                     << ") is " << values[i] << " at step " << step);
    }
}

} // namespace

struct CouplerRun::Impl {
    CaseConfig config;
    fs::path run_dir;
    membrane::TriangleMesh reference;
    DerivedParameters derived;
    std::unique_ptr<membrane::FiniteElementMembrane> fem; // for diagnostics (stretches), never for forces
    std::unique_ptr<NodeIntegrator> integrator;
    std::optional<detail::ParticipantEndpoints> endpoints_; ///< made by run()

    Impl(CaseConfig c, fs::path dir, bool restart)
        : config(std::move(c))
        , run_dir(std::move(dir)) {
        const CaseGeometry geometry = prepare_case(config);
        origin_ = {Fingerprint().add(case_text()).hex(),
                   std::string(build_version()) + " (" + std::string(build_commit()) + ")"};
        derived = geometry.derived;
        reference = place_in_box(geometry.unit, derived);
        fem = std::make_unique<membrane::FiniteElementMembrane>(
            reference, membrane::make_law(config.capsule.law, {derived.modulus_E, config.capsule.C}));
        integrator = make_integrator(config.numerics.integrator);
        if (restart) {
            const auto latest = latest_checkpoint(run_dir);
            CAPSIM_VERIFY(latest, "no complete checkpoint in "
                                      << (run_dir / "checkpoint").string()
                                      << " to restart from (a run stopped before its "
                                         "first checkpoint starts again as a new run)");
            CAPSIM_VERIFY(latest->step < derived.steps,
                          "the checkpoint " << latest->folder.string() << " is of step " << latest->step
                                            << ", the end of this case (" << derived.steps << " steps)");
            restart_.emplace(*latest, origin_);
            first_step_ = latest->step;
        }
    }

    /// The case file as run: its text goes into the recording and its fingerprint into the checkpoints.
    std::string case_text() const {
        std::ifstream in(config.path);
        std::stringstream text;
        text << in.rdbuf();
        return text.str();
    }

    std::vector<std::pair<std::string, double>> numbers() const {
        const auto& d = derived;
        return {{"radius", d.radius},
                {"nx", d.nx},
                {"ny", d.ny},
                {"nz", d.nz},
                {"tau", config.numerics.tau},
                {"nu", d.nu},
                {"shear_rate", d.shear_rate},
                {"modulus_E", d.modulus_E},
                {"Re", d.Re},
                {"G", d.G},
                {"C", config.capsule.C},
                {"aspect_ratio", config.capsule.aspect_ratio},
                {"wall_speed", d.wall_speed},
                {"max_mach", d.max_mach},
                {"steps", static_cast<double>(d.steps)},
                {"node_count", static_cast<double>(d.node_count)},
                {"triangle_count", static_cast<double>(d.triangle_count)},
                {"box", config.flow.box}};
    }

    std::vector<std::pair<std::string, std::string>> texts(const protocol::ParticipantIdentity& m,
                                                           const protocol::ParticipantIdentity& f) const {
        return {{"case", config.name},
                {"law", config.capsule.law},
                {"shape", config.capsule.shape},
                {"integrator", config.numerics.integrator},
                {"kernel", config.numerics.kernel},
                {"precision", config.numerics.precision},
                {"keep_volume", config.capsule.keep_volume ? "true" : "false"},
                {"membrane_solver", m.solver + " " + m.version},
                {"fluid_solver", f.solver + " " + f.version},
                {"theta_unit", "radian"},
                {"units", "fine lattice: dx = dt = rho0 = 1"}};
    }

    int run();

private:
    /// The replies of one coupling step; F and U view into them.
    struct Exchange {
        protocol::Message from_membrane;
        protocol::Message from_fluid;
        std::span<const double> F;
        std::span<const double> U;
    };

    void handshake(protocol::ParticipantLink& membrane, protocol::ParticipantLink& fluid,
                   std::span<protocol::ParticipantLink* const> links);
    /// The coupler's state between steps (checkpoints): the nodes, the integrator's history, the volume
    /// budget, the diagnostics' unwrapping state and the time split.
    void serialize(StateArchive& archive);
    void checkpoint(std::int64_t n, std::span<protocol::ParticipantLink* const> links);
    Exchange exchange(std::int64_t n, bool tensions, protocol::ParticipantLink& membrane,
                      protocol::ParticipantLink& fluid);
    void record(std::int64_t n, const Exchange& step, bool surface_due, protocol::ParticipantLink& fluid);
    /// Ends the run at step n: closes the outputs, then shuts the participants down, or aborts them with
    /// `failure`; `failed_role` is the participant a PeerError blamed for it ("" if none).
    int finish(std::int64_t n, const std::string& failure, const std::string& failed_role,
               std::span<protocol::ParticipantLink* const> links);
    RecordingInfo recording_info() const;

    // State of the run, made by run() and handshake().
    CheckpointOrigin origin_;                 ///< what this run's checkpoints belong to
    std::optional<CheckpointReader> restart_; ///< the checkpoint a restart goes on from
    std::int64_t first_step_ = 0;             ///< the step this process starts at
    std::optional<Checkpoints> checkpoints_;
    std::optional<RunOutputs> outputs_;
    std::unique_ptr<ExchangeRecording> recording_;
    std::optional<CapsuleDiagnostics> diagnostics_;
    std::optional<VolumeBudget> volume_;
    std::vector<double> X_;
    std::vector<double> area_change_;
    std::optional<DiagnosticRow> last_row_;
    detail::StepTimes times_;
    bool fluid_output_ = false;
};

CouplerRun::CouplerRun(CaseConfig config, fs::path run_dir, bool restart)
    : impl_(std::make_unique<Impl>(std::move(config), std::move(run_dir), restart)) {}
CouplerRun::~CouplerRun() = default;

int CouplerRun::run() {
    return impl_->run();
}

int CouplerRun::Impl::run() {
    std::cout << "capsim-coupler: case " << config.name << " (" << config.path << ")\n"
              << describe(derived) << std::flush;
    write_text(run_dir / "derived.txt", describe(derived));
    endpoints_.emplace(config.transport, run_dir);
    protocol::EndpointOptions options;
    options.receive_timeout =
        std::chrono::milliseconds(std::llround(config.transport.receive_timeout * 1000));
    options.stop_grace = coupler_stop_grace;
    if (restart_) {
        std::cout << "capsim-coupler: restart from " << restart_->checkpoint.folder.string() << " (step "
                  << first_step_ << ", kt " << static_cast<double>(first_step_) * derived.shear_rate << ")\n";
    }
    checkpoints_.emplace(run_dir, derived.checkpoint_every, config.output.checkpoints_kept);
    const auto& solver = entry_named(membrane_solvers, "membrane solver", config.membrane_solver.solver);
    auto membrane_process = endpoints_->bind("membrane", options, config.membrane.command, solver.program);
    auto fluid_process = endpoints_->bind("fluid", options, config.fluid.command, "capsim-fluid");
    if (config.record.enabled) {
        // A restart records the steps it runs to a file of its own: the first run's stays as it was.
        const std::string name =
            restart_ ? "exchange-restart-" + std::to_string(first_step_) + ".h5" : std::string("exchange.h5");
        recording_ =
            std::make_unique<ExchangeRecording>((run_dir / name).string(), config.record, recording_info());
    }
    // The time loop talks to the links; the recording is the layer around them (none: they forward).
    RecordedLink membrane(membrane_process, recording_.get());
    RecordedLink fluid(fluid_process, recording_.get());
    protocol::ParticipantLink* const links[] = {&membrane, &fluid};
    // While the coupler waits for one participant, the other hears from it: a slow participant that
    // heartbeats must not make the idle one time out (PROTOCOL.md §8).
    std::int64_t n = first_step_;
    membrane_process.endpoint().set_idle_task([&] { fluid_process.keep_alive(n); });
    fluid_process.endpoint().set_idle_task([&] { membrane_process.keep_alive(n); });

    std::string failure;
    std::string failed_role; // the participant a PeerError blamed for the failure, if any
    try {
        handshake(membrane, fluid, links);
        Progress progress(derived.steps, derived.lattice_updates(), config.output.progress_interval,
                          first_step_);
        for (n = first_step_; n < derived.steps; ++n) {
            if (stop_requested()) {
                if (n > first_step_) { // between steps every process is at step n: keep what was done
                    checkpoint(n, links);
                }
                throw protocol::StopRequested("stop signal at step " + std::to_string(n));
            }
            if (checkpoints_->due(n, first_step_)) {
                checkpoint(n, links);
            }
            const bool last = n + 1 == derived.steps;
            const bool surface_due = derived.surface_every > 0 && (n % derived.surface_every == 0 || last);
            const Exchange step = exchange(n, surface_due, membrane, fluid);
            const auto t_replied = Clock::now();
            record(n, step, surface_due, fluid); // the state at step n: V(X^n), the budget of steps < n
            volume_->add_flux(X_, step.U);
            integrator->advance(X_, step.U);
            volume_->restore(X_);
            verify_finite(X_, "the position", n + 1);
            for (auto* link : links) {
                link->keep_alive(n);
            }
            times_.coupler += seconds_between(t_replied, Clock::now());
            ++times_.steps;
            if (last_row_) {
                progress.update(n + 1, last_row_->kt, last_row_->taylor_D, last_row_->inclination);
            }
        }
    } catch (const protocol::StopRequested&) {
        failure = "";
    } catch (const protocol::PeerError& e) {
        failure = e.what();
        failed_role = e.peer();
    } catch (const std::exception& e) {
        failure = e.what();
    }
    return finish(n, failure, failed_role, links);
}

RecordingInfo CouplerRun::Impl::recording_info() const {
    return {config.name, case_text(), derived.steps, static_cast<std::int64_t>(reference.node_count())};
}

void CouplerRun::Impl::serialize(StateArchive& archive) {
    archive.array("nodes/positions", std::span<double>(X_));
    integrator->serialize(archive);
    volume_->serialize(archive);
    diagnostics_->serialize(archive);
    times_.serialize(archive);
}

void CouplerRun::Impl::checkpoint(std::int64_t n, std::span<protocol::ParticipantLink* const> links) {
    // What was written before the checkpoint is on the disk before it: a run killed after it and restarted
    // from it loses no row, surface or recorded step.
    outputs_->flush();
    if (recording_) {
        recording_->flush();
    }
    const auto start = Clock::now();
    const fs::path folder = write_checkpoint(*checkpoints_, n, origin_, links,
                                             [this](StateArchive& archive) { serialize(archive); });
    char text[160];
    std::snprintf(text, sizeof text, " (kt %.4g, %.2f s)", static_cast<double>(n) * derived.shear_rate,
                  seconds_between(start, Clock::now()));
    std::cout << "capsim-coupler: checkpoint of step " << n << " in " << folder.string() << text << std::endl;
}

void CouplerRun::Impl::handshake(protocol::ParticipantLink& membrane, protocol::ParticipantLink& fluid,
                                 std::span<protocol::ParticipantLink* const> links) {
    membrane.await_hello(expected_conventions(config, "membrane"));
    fluid.await_hello(expected_conventions(config, "fluid"));
    const std::size_t nodes = reference.node_count();
    membrane.setup(endpoints_->offer_shared_memory(membrane_setup(config, derived, reference, first_step_),
                                                   membrane, nodes));
    fluid.setup(
        endpoints_->offer_shared_memory(fluid_setup(config, derived, reference, first_step_), fluid, nodes));
    std::cout << "membrane: " << membrane.identity().solver << " " << membrane.identity().version
              << "; fluid: " << fluid.identity().solver << " " << fluid.identity().version << "\n";
    std::string shared;
    for (const protocol::ParticipantLink* link : links) {
        if (endpoints_->sharing(*link)) {
            shared.append(shared.empty() ? "the " : " and the ").append(link->role());
        }
    }
    if (!shared.empty()) {
        std::cout << "capsim-coupler: the step arrays of " << shared << " go through shared memory\n";
    }
    for (const protocol::ParticipantLink* link : links) {
        const auto& id = link->identity();
        if (!restart_ && !protocol::has_capability(id, protocol::capability_checkpoint) &&
            !protocol::has_capability(id, protocol::capability_stateless)) {
            std::cout << "capsim-coupler: the " << link->role() << " (" << id.solver
                      << ") neither keeps checkpoints nor says it is stateless: the checkpoints hold the "
                         "coupler's state and the other participant's, and a restart gives the "
                      << link->role() << " its setup alone\n";
        }
    }
    std::optional<ResumePoint> resume;
    if (restart_) {
        resume = ResumePoint{first_step_, derived.shear_rate};
    }
    outputs_.emplace(run_dir, numbers(), texts(membrane.identity(), fluid.identity()), resume);
    diagnostics_.emplace(*fem);
    volume_.emplace(reference.triangles, membrane::enclosed_volume(reference.nodes, reference.triangles),
                    config.capsule.keep_volume);
    X_ = reference.nodes;
    area_change_.assign(reference.triangle_count(), 0.0);
    fluid_output_ =
        derived.fluid_every > 0 && protocol::has_capability(fluid.identity(), protocol::capability_output);
    if (restart_) {
        restore_checkpoint(*restart_, links, [this](StateArchive& archive) { serialize(archive); });
    }
}

CouplerRun::Impl::Exchange CouplerRun::Impl::exchange(std::int64_t n, bool tensions,
                                                      protocol::ParticipantLink& membrane,
                                                      protocol::ParticipantLink& fluid) {
    const std::size_t N = reference.node_count();
    const double time = static_cast<double>(n);
    Exchange step;
    const double recorded_before = recording_ ? recording_->seconds() : 0.0;
    const auto t0 = Clock::now();
    // One copy of the positions goes to both participants, and the membrane's forces go on to the fluid as
    // they arrived: the protocol lends arrays to ZeroMQ instead of copying them (codec.hpp).
    const protocol::Array positions("positions", std::vector<double>(X_.begin(), X_.end()),
                                    static_cast<std::uint32_t>(N), 3);
    protocol::Message to_membrane(protocol::MessageType::step, n, time);
    to_membrane.add(positions);
    if (tensions) {
        to_membrane.set("tensions", 1);
    }
    step.from_membrane = membrane.step(to_membrane);
    const auto t1 = Clock::now();
    step.F = step.from_membrane.f64("forces", N, 3);
    verify_finite(step.F, "the membrane force", n);

    protocol::Message to_fluid(protocol::MessageType::step, n, time);
    to_fluid.add(positions).add(step.from_membrane.array("forces"));
    step.from_fluid = fluid.step(to_fluid);
    const auto t2 = Clock::now();
    step.U = step.from_fluid.f64("velocities", N, 3);
    verify_finite(step.U, "the fluid velocity", n);
    if (step.from_fluid.has("max_mach")) {
        const double mach = step.from_fluid.number("max_mach");
        CAPSIM_VERIFY(
            mach <= max_mach_allowed,
            "the fluid's Mach number reached "
                << mach << " at step " << n << " (limit " << max_mach_allowed
                << "): the lattice Boltzmann solution is no longer valid. The walls move at Mach "
                << derived.max_mach
                << (mach > 2 * derived.max_mach
                        ? ": a local speed far above theirs comes from an unstable membrane (one too stiff "
                          "for the time step: raise capsule.G)"
                        : ": lower flow.Re or numerics.tau, or raise numerics.radius"));
    }
    const auto compute = [](const protocol::Message& reply) {
        return reply.has("compute_seconds") ? reply.number("compute_seconds") : 0.0;
    };
    times_.membrane += compute(step.from_membrane);
    times_.fluid += compute(step.from_fluid);
    if (step.from_fluid.has("ib_seconds") && step.from_fluid.has("lattice_seconds") &&
        step.from_fluid.has("interface_seconds")) {
        times_.fluid_parts = true;
        times_.fluid_ib += step.from_fluid.number("ib_seconds");
        times_.fluid_lattice += step.from_fluid.number("lattice_seconds");
        times_.fluid_interface += step.from_fluid.number("interface_seconds");
    }
    if (step.from_fluid.has("ahead_seconds")) {
        times_.fluid_ahead += step.from_fluid.number("ahead_seconds");
    }
    // Writing the recorded steps (inside the recorded links' step()) is the coupler's own work, not waiting.
    const double recorded = recording_ ? recording_->seconds() - recorded_before : 0.0;
    times_.exchange += seconds_between(t0, t1) - compute(step.from_membrane) + seconds_between(t1, t2) -
                       compute(step.from_fluid) - recorded;
    times_.coupler += recorded;
    // A participant that got a stop signal says so in its replies: the run stops after this step, with a
    // checkpoint, as if the coupler had got the signal (PROTOCOL.md §8).
    for (const auto& [role, reply] :
         {std::pair{&membrane, &step.from_membrane}, {&fluid, &step.from_fluid}}) {
        if (reply->has("stop_signal") && !stop_requested()) {
            const auto signal = reply->integer_in("stop_signal", 1, 64);
            std::cout << "capsim-coupler: the " << role->role() << " got signal " << signal << " at step "
                      << n << ": the run stops after it\n";
            request_stop(static_cast<int>(signal));
        }
    }
    return step;
}

void CouplerRun::Impl::record(std::int64_t n, const Exchange& step, bool surface_due,
                              protocol::ParticipantLink& fluid) {
    const double kt = static_cast<double>(n) * derived.shear_rate;
    const bool last = n + 1 == derived.steps;
    const auto attribute = [](const protocol::Message& reply, const char* key) {
        return reply.has(key) ? reply.number(key) : std::nan("");
    };
    if (n % config.output.diagnostics_every == 0 || last) {
        DiagnosticRow row = diagnostics_->measure(n, kt, X_);
        row.energy = attribute(step.from_membrane, "energy");
        row.max_mach = attribute(step.from_fluid, "max_mach");
        row.mass_drift = attribute(step.from_fluid, "mass_drift");
        row.volume_flux = volume_->flux();
        row.volume_correction = volume_->correction();
        row.pressure_jump = volume_->pressure_jump(X_, step.F) * derived.radius / derived.modulus_E;
        outputs_->append(row);
        last_row_ = row;
    }
    if (n % config.output.flush_every == 0) {
        outputs_->flush();
    }
    if (surface_due) {
        membrane::element_area_changes(reference.nodes, X_, reference.triangles, area_change_);
        const std::span<const double> tensions =
            step.from_membrane.has_array("tensions")
                ? step.from_membrane.f64("tensions", reference.triangle_count(), 2)
                : std::span<const double>{};
        outputs_->write_surface(n, kt, X_, reference.triangles, step.U, step.F, tensions, area_change_);
    }
    if (fluid_output_ && ((n + 1) % derived.fluid_every == 0 || last)) {
        // The fluid's state after step n belongs to time n + 1.
        const auto file = outputs_->fluid_file(n + 1);
        protocol::Message request(protocol::MessageType::output, n + 1, static_cast<double>(n + 1));
        request.set("path", file.string());
        const protocol::Message ack = fluid.control(request);
        // The fluid names the files it wrote, coarsest block first, separated by commas.
        std::vector<std::filesystem::path> files;
        if (ack.has("files")) {
            std::istringstream list(ack.text("files"));
            for (std::string item; std::getline(list, item, ',');) {
                files.emplace_back(item);
            }
        }
        if (files.empty()) {
            files.push_back(file);
        }
        for (std::size_t b = 0; b < files.size(); ++b) {
            outputs_->add_fluid_file(static_cast<double>(n + 1) * derived.shear_rate, files[b], b);
        }
    }
}

int CouplerRun::Impl::finish(std::int64_t n, const std::string& failure, const std::string& failed_role,
                             std::span<protocol::ParticipantLink* const> links) {
    const bool interrupted = stop_requested();
    endpoints_->remove_keys();
    // Outputs that could not be completed (a full or read-only disk): said after the cause of the stop, which
    // is the line a user reads first; each keeps what its last flush wrote.
    std::vector<std::string> incomplete;
    if (recording_) {
        try {
            recording_->close();
        } catch (const std::exception& e) {
            incomplete.push_back(e.what());
        }
    }
    if (outputs_) {
        try {
            outputs_->close();
        } catch (const std::exception& e) {
            incomplete.push_back(e.what());
        }
    }
    const auto report_incomplete = [&incomplete, &failure] {
        for (const std::string& what : incomplete) {
            if (what == failure) {
                continue; // the output whose failure stopped the run: said once, as the cause
            }
            std::cerr << "capsim-coupler: an output is incomplete (it keeps what its last flush wrote): "
                      << what << '\n';
        }
    };
    if (interrupted) {
        report_incomplete();
        std::cerr << "capsim-coupler: interrupted by signal " << stop_signal() << " at step " << n
                  << "; outputs flushed\n";
        for (auto* link : links) {
            link->shutdown();
        }
        return 128 + stop_signal();
    }
    if (!failure.empty()) {
        std::cerr << "capsim-coupler: error at step " << n << ": " << failure << '\n';
        report_incomplete();
        if (failed_role == "membrane" || failed_role == "fluid") {
            // For the launcher, which names the process that failed: its role, then the reason.
            try {
                write_text(run_dir / "failure", failed_role + "\n" + failure + "\n");
            } catch (const std::exception& e) {
                std::cerr << "capsim-coupler: " << e.what() << '\n';
            }
        }
        for (auto* link : links) {
            link->abort("the coupler stopped the run at step " + std::to_string(n) + ": " + failure);
        }
        return 2;
    }
    if (!incomplete.empty()) { // the run itself ended, but its outputs did not
        std::cerr << "capsim-coupler: the run reached its end at step " << n << ", but " << incomplete.front()
                  << '\n';
        incomplete.erase(incomplete.begin());
        report_incomplete();
        for (auto* link : links) {
            link->abort("the coupler could not complete its outputs");
        }
        return 2;
    }
    for (auto* link : links) {
        link->shutdown();
    }
    write_run_report(run_dir, config, derived, times_, last_row_);
    return 0;
}

} // namespace capsim::coupler
