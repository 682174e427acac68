#include "capsim/coupler/coupler_run.hpp"

#include "coupling_step.hpp"
#include "handshake_report.hpp"
#include "observers/observers.hpp"
#include "run_attributes.hpp"
#include "run_inputs.hpp"
#include "run_report.hpp"
#include "socket_links.hpp"
#include "step_times.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/stop_signal.hpp"
#include "capsim/coupler/capsule_setup.hpp"
#include "capsim/coupler/checkpoints.hpp"
#include "capsim/coupler/derived_parameters.hpp"
#include "capsim/coupler/fluid_ranks.hpp"
#include "capsim/coupler/integrator.hpp"
#include "capsim/coupler/membrane_participants.hpp"
#include "capsim/coupler/run_outputs.hpp"
#include "capsim/coupler/volume_budget.hpp"
#include "capsim/io/text_file.hpp"
#include "capsim/membrane/diagnostics.hpp"
#include "capsim/protocol/run_contract.hpp"
#include "capsim/protocol/setup_messages.hpp"
#include "capsim/recording/exchange_recording.hpp"
#include "capsim/recording/last_steps.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

namespace capsim::coupler {

namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;
using protocol::Role;

double seconds_between(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
}

void write_text(const fs::path& path, const std::string& text) {
    io::write_text_file(path.string(), text); // whole or not at all, a failure named with its reason
}

} // namespace

struct CouplerRun::Impl {
    CaseConfig config;
    fs::path run_dir;
    std::unique_ptr<LinkFactory> factory;
    DerivedParameters derived;
    std::optional<CapsuleSet> capsules; ///< the capsules placed, their nodes at the start

    /// All capsules as one mesh at the start (the membranes' reference is CapsuleSet::unstressed_combined).
    const membrane::TriangleMesh& reference() const { return capsules->combined(); }

    Impl(CaseConfig c, fs::path dir, bool restart, std::unique_ptr<LinkFactory> links)
        : config(std::move(c))
        , run_dir(std::move(dir))
        , factory(std::move(links)) {
        if (config.capsules.empty()) { // a config built in code: [capsule] alone
            config.capsules = {config.capsule};
        }
        origin_ = make_origin(detail::run_inputs(config, run_dir, restart));
        const CaseGeometry geometry = prepare_case(config);
        derived = geometry.derived;
        capsules.emplace(place_capsules(config, geometry.units, derived));
        // Before any endpoint is bound or anything allocated: the last steps a recording keeps in memory.
        recording::verify_last_steps_fit(config.record, static_cast<std::int64_t>(reference().node_count()),
                                         run_dir);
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

    int run();

private:
    /// The links of every role, through the recording where there is one.
    void open_links();
    /// Hellos, setups and readies of every link; then the step, the observers and, on a restart, the state.
    void handshake();
    /// Sets up each membrane participant with its capsules (PROTOCOL.md §6); returns their links.
    std::vector<protocol::ParticipantLink*> setup_membranes();
    void make_observers();
    /// The loop from first_step_ to the end; n is the step under way.
    void loop(std::int64_t& n);
    /// The coupler's state between steps (checkpoints): the nodes, the integrator's history, the volume
    /// budget, the observers' states and the time split.
    void serialize(StateArchive& archive);
    /// Returns its folder.
    fs::path checkpoint(std::int64_t n);
    /// Why a stopped run has no checkpoint of its stop, or which it has: the line a user reads to know
    /// what a restart goes on from (docs/running.md, "Checkpoints and restart").
    std::string stop_checkpoint_text(std::int64_t n) const;
    /// Ends the run at step n: closes the outputs, then shuts the participants down, or aborts them with
    /// `failure`; `failed_role` is the participant a PeerError blamed for it ("" if none).
    int finish(std::int64_t n, const std::string& failure, const std::string& failed_role);
    /// Closes every observer, last first; returns the failures (outputs that could not be completed).
    std::vector<std::string> close_observers() noexcept;

    CheckpointOrigin origin_;                 ///< what this run's checkpoints belong to
    std::optional<CheckpointReader> restart_; ///< the checkpoint a restart goes on from
    std::int64_t first_step_ = 0;             ///< the step this process starts at
    std::optional<Checkpoints> checkpoints_;
    std::unique_ptr<recording::ExchangeRecording> recording_;
    std::deque<recording::RecordedLink> recorded_;  ///< the layer around each link (none: forwards)
    std::vector<MembranePart> membrane_parts_;      ///< the membrane participants, in the order of links_
    std::vector<protocol::ParticipantLink*> links_; ///< the membrane participants', then the fluid's
    std::optional<detail::CouplingStep> step_;
    std::optional<RunOutputs> outputs_;
    const detail::DiagnosticRows* rows_ = nullptr;        ///< among observers_
    std::vector<std::unique_ptr<RunObserver>> observers_; ///< in the order they see a step
    detail::StepTimes times_;
    detail::HandshakeOutcome agreed_;         ///< what the fluid's ready reports (handshake_report.hpp)
    std::string stop_reason_;                 ///< where a stop signal ended the run ("": none did)
    std::optional<fs::path> stop_checkpoint_; ///< the checkpoint written at the stop
};

CouplerRun::CouplerRun(CaseConfig config, fs::path run_dir, bool restart, std::unique_ptr<LinkFactory> links)
    : impl_(std::make_unique<Impl>(std::move(config), std::move(run_dir), restart, std::move(links))) {}
CouplerRun::~CouplerRun() = default;

int CouplerRun::run() {
    return impl_->run();
}

int CouplerRun::Impl::run() {
    std::cout << "capsim-coupler: case " << config.name << " (" << config.path << ")\n"
              << describe(derived) << std::flush;
    write_text(run_dir / "derived.txt", describe(derived));
    if (!factory) {
        factory = detail::make_socket_links(config, run_dir);
    }
    if (restart_) {
        std::cout << "capsim-coupler: restart from " << restart_->checkpoint.folder.string() << " (step "
                  << first_step_ << ", kt " << static_cast<double>(first_step_) * derived.shear_rate << ")\n";
    }
    checkpoints_.emplace(run_dir, derived.checkpoint_every, config.output.checkpoints_kept);
    open_links();
    std::int64_t n = first_step_;
    // While the coupler waits for one participant, the others hear from it: a slow participant that
    // heartbeats must not make an idle one time out (PROTOCOL.md §8).
    factory->keep_each_other_alive(&n);
    std::string failure;
    std::string failed_role; // the participant a PeerError blamed for the failure, if any
    try {
        handshake();
        factory->steps_begin();
        loop(n);
    } catch (const protocol::StopRequested& e) {
        stop_reason_ = e.what();
    } catch (const protocol::PeerError& e) {
        failure = e.what();
        failed_role = e.peer();
    } catch (const std::exception& e) {
        failure = e.what();
    }
    return finish(n, failure, failed_role);
}

void CouplerRun::Impl::open_links() {
    std::vector<protocol::ParticipantLink*> opened;
    membrane_parts_ = membrane_parts(config);
    for (const MembranePart& part : membrane_parts_) {
        opened.push_back(&factory->open(part.role, config));
    }
    opened.push_back(&factory->open(protocol::to_string(Role::fluid), config));
    if (membrane_parts_.size() > 1) { // which process computes which capsules (docs/case-file.md)
        std::string text;
        for (const MembranePart& part : membrane_parts_) {
            text.append(text.empty() ? "" : ", ")
                .append(part.role)
                .append(" (")
                .append(part.solver)
                .append(":");
            for (const std::size_t c : part.capsules) {
                text.append(" ").append(capsules->name(c));
            }
            text.append(")");
        }
        std::cout << "capsim-coupler: membrane participants " << text << "\n";
    }
    if (config.record.enabled) {
        // A restart records the steps it runs to a file of its own: the first run's stays as it was.
        const std::string name =
            restart_ ? "exchange-restart-" + std::to_string(first_step_) + ".h5" : std::string("exchange.h5");
        recording_ = std::make_unique<recording::ExchangeRecording>(
            (run_dir / name).string(), config.record,
            recording::RecordingInfo{config.name, config.text, derived.steps,
                                     static_cast<std::int64_t>(reference().node_count())});
    }
    // The loop talks to the links; the recording is the layer around them.
    for (protocol::ParticipantLink* link : opened) {
        links_.push_back(&recorded_.emplace_back(*link, recording_.get()));
    }
}

void CouplerRun::Impl::loop(std::int64_t& n) {
    for (n = first_step_; n < derived.steps; ++n) {
        if (stop_requested()) {
            if (n > first_step_) { // between steps every process is at step n: keep what was done
                stop_checkpoint_ = checkpoint(n);
            }
            throw protocol::StopRequested("stop signal at the top of step " + std::to_string(n));
        }
        if (checkpoints_->due(n, first_step_)) {
            checkpoint(n);
        }
        bool tensions = false;
        for (const auto& observer : observers_) {
            tensions = tensions || observer->wants_tensions(n);
        }
        const StepState& state =
            step_->exchange(n, static_cast<double>(n) * derived.shear_rate, n + 1 == derived.steps, tensions);
        const auto t_replied = Clock::now();
        for (const auto& observer : observers_) {
            if (observer->due(n)) {
                observer->after_step(state);
            }
        }
        step_->advance();
        for (auto* link : links_) {
            link->keep_alive(n);
        }
        times_.coupler += seconds_between(t_replied, Clock::now());
        ++times_.steps;
    }
}

void CouplerRun::Impl::serialize(StateArchive& archive) {
    step_->serialize(archive);
    for (const auto& observer : observers_) {
        observer->serialize(archive);
    }
    times_.serialize(archive);
}

fs::path CouplerRun::Impl::checkpoint(std::int64_t n) {
    // What was written before the checkpoint is on the disk before it: a run killed after it and restarted
    // from it loses no row, surface or recorded step.
    for (const auto& observer : observers_) {
        observer->flush();
    }
    const auto start = Clock::now();
    const fs::path folder = write_checkpoint(*checkpoints_, n, origin_, links_,
                                             [this](StateArchive& archive) { serialize(archive); });
    char text[160];
    std::snprintf(text, sizeof text, " (kt %.4g, %.2f s)", static_cast<double>(n) * derived.shear_rate,
                  seconds_between(start, Clock::now()));
    std::cout << "capsim-coupler: checkpoint of step " << n << " in " << folder.string() << text << std::endl;
    return folder;
}

void CouplerRun::Impl::handshake() {
    for (protocol::ParticipantLink* link : links_) {
        link->await_hello(expected_conventions(config, link->role()));
    }
    std::vector<protocol::ParticipantLink*> membranes = setup_membranes();
    protocol::ParticipantLink& fluid = *links_.back();
    const std::size_t nodes = reference().node_count();
    const protocol::Message ready = fluid.setup(
        factory->transport_setup(fluid_setup(config, derived, *capsules, first_step_), fluid, nodes));
    agreed_.fluid_ranks = checked_fluid_ready(config, fluid, ready);
    agreed_.fluid_precision = protocol::ParticipantReady::read_precision(ready); // verify_ready checked it
    agreed_.fluid_chose_precision = config.numerics.precision == fluid_precision_choice;
    agreed_.restart = restart_.has_value();
    detail::report_handshake(std::cout, links_, *factory, agreed_);
    std::vector<VolumeBudget> volumes;
    for (std::size_t c = 0; c < capsules->size(); ++c) {
        const membrane::TriangleMesh& mesh = capsules->mesh(c);
        volumes.emplace_back(mesh.triangles, membrane::enclosed_volume(mesh.nodes, mesh.triangles),
                             config.capsule_list()[c].keep_volume);
    }
    // One grid is periodic in x and y: a capsule may cross those faces, and the fluid sees its nodes wrapped.
    const std::array<double, 3> period =
        derived.refined
            ? std::array<double, 3>{0.0, 0.0, 0.0}
            : std::array<double, 3>{static_cast<double>(derived.nx), static_cast<double>(derived.ny), 0.0};
    std::vector<std::vector<std::size_t>> parts;
    for (const MembranePart& part : membrane_parts_) {
        parts.push_back(part.capsules);
    }
    step_.emplace(std::move(membranes), std::move(parts), fluid, *capsules,
                  make_integrator(config.numerics.integrator), std::move(volumes), period,
                  contact_parameters(config, derived), recording_.get(), times_);
    make_observers();
    if (restart_) {
        restore_checkpoint(*restart_, links_, [this](StateArchive& archive) { serialize(archive); });
    }
}

std::vector<protocol::ParticipantLink*> CouplerRun::Impl::setup_membranes() {
    std::vector<protocol::ParticipantLink*> membranes;
    for (std::size_t i = 0; i < membrane_parts_.size(); ++i) {
        const MembranePart& part = membrane_parts_[i];
        protocol::ParticipantLink& link = *links_[i];
        CAPSIM_VERIFY(part.capsules.size() == 1 ||
                          protocol::has_capability(link.identity(), protocol::capability_capsules),
                      "the " << link.role() << " computes " << part.capsules.size() << " capsules, and it ("
                             << link.identity().solver << ") does not say it computes several (capability \""
                             << protocol::capability_capsules << "\", PROTOCOL.md §5)");
        std::size_t nodes = 0;
        for (const std::size_t c : part.capsules) {
            nodes += capsules->mesh(c).node_count();
        }
        link.setup(factory->transport_setup(membrane_setup(config, derived, *capsules, part, first_step_),
                                            link, nodes));
        membranes.push_back(&link);
    }
    return membranes;
}

void CouplerRun::Impl::make_observers() {
    const protocol::ParticipantIdentity& fluid = links_.back()->identity();
    std::optional<ResumePoint> resume;
    if (restart_) {
        resume = ResumePoint{first_step_, derived.shear_rate};
    }
    std::vector<const protocol::ParticipantIdentity*> membranes;
    for (std::size_t i = 0; i + 1 < links_.size(); ++i) { // the fluid's link is the last
        membranes.push_back(&links_[i]->identity());
    }
    outputs_.emplace(run_dir, detail::run_numbers(config, derived, *capsules, agreed_.fluid_ranks),
                     detail::run_texts(config, *capsules, membranes, links_.back()->identity(),
                                       agreed_.fluid_ranks, agreed_.fluid_precision),
                     capsules->names(), resume);
    auto rows = std::make_unique<detail::DiagnosticRows>(*capsules, *outputs_, *step_, derived,
                                                         config.output.diagnostics_every);
    rows_ = rows.get();
    // The order in which they see a step: the guard first, so that a step it refuses writes nothing.
    observers_.push_back(detail::make_mach_guard(derived.max_mach));
    observers_.push_back(std::move(rows));
    observers_.push_back(detail::make_output_flushes(*outputs_, config.output.flush_every));
    observers_.push_back(detail::make_surfaces(*outputs_, *capsules, derived.surface_every, derived.steps));
    if (derived.fluid_every > 0 && protocol::has_capability(fluid, protocol::capability_output)) {
        observers_.push_back(detail::make_fluid_fields(*outputs_, *links_.back(), derived.fluid_every,
                                                       derived.steps, derived.shear_rate));
    }
    observers_.push_back(detail::make_progress(
        Progress(derived.steps, derived.lattice_updates(), config.output.progress_interval, first_step_),
        *rows_));
    if (recording_) {
        observers_.push_back(detail::make_recording_flushes(*recording_));
    }
}

std::vector<std::string> CouplerRun::Impl::close_observers() noexcept {
    std::vector<std::string> incomplete;
    for (auto observer = observers_.rbegin(); observer != observers_.rend(); ++observer) {
        try {
            (*observer)->close();
        } catch (const std::exception& e) {
            incomplete.push_back(e.what());
        }
    }
    if (observers_.empty() && recording_) { // the run failed before its observers existed
        try {
            recording_->close();
        } catch (const std::exception& e) {
            incomplete.push_back(e.what());
        }
    }
    return incomplete;
}

std::string CouplerRun::Impl::stop_checkpoint_text(std::int64_t n) const {
    if (stop_checkpoint_) {
        return "the stop's checkpoint is " + stop_checkpoint_->string();
    }
    const auto newest = latest_checkpoint(run_dir);
    const std::string restart_from = newest ? "a restart goes on from " + newest->folder.string() +
                                                  " (step " + std::to_string(newest->step) + ")"
                                            : "the run has no checkpoint: a restart is refused, run it anew";
    if (!step_ || n == first_step_) {
        return "no checkpoint of the stop: no step had been done (" + restart_from + ")";
    }
    return "no checkpoint of the stop: the reply it waited for did not come within the stop's grace (" +
           restart_from + ")";
}

int CouplerRun::Impl::finish(std::int64_t n, const std::string& failure, const std::string& failed_role) {
    // A signal after the last step, or while the run's outputs close, stops nothing: the run has reached
    // its end, and ends as a finished run (without this, it ended as interrupted and without a checkpoint).
    const bool completed = n >= derived.steps && failure.empty() && stop_reason_.empty();
    if (completed && stop_requested()) {
        std::cout << "capsim-coupler: signal " << stop_signal() << " came after the last step (" << n
                  << "): the run is complete\n";
    }
    const bool interrupted = stop_requested() && !completed;
    if (factory) {
        factory->release();
    }
    // Outputs that could not be completed (a full or read-only disk): said after the cause of the stop, which
    // is the line a user reads first; each keeps what its last flush wrote.
    std::vector<std::string> incomplete = close_observers();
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
        // A failure while the stop was under way (its checkpoint refused, a participant gone) is what ended
        // the run; said, not hidden behind the signal.
        std::cerr << "capsim-coupler: interrupted by signal " << stop_signal() << " at step " << n << " ("
                  << (!failure.empty()       ? "and then: " + failure
                      : stop_reason_.empty() ? std::string("during the run's end")
                                             : stop_reason_)
                  << "); outputs flushed; " << stop_checkpoint_text(n) << '\n';
        for (auto* link : links_) {
            link->shutdown();
        }
        return protocol::run_contract::exit_signal_base + stop_signal();
    }
    if (!failure.empty()) {
        std::cerr << "capsim-coupler: error at step " << n << ": " << failure << '\n';
        report_incomplete();
        if (protocol::role_of_instance(failed_role) || failed_role == protocol::foreign_peer) {
            // For the launcher, which names the process that failed: its role, then the reason.
            try {
                write_text(run_dir / protocol::run_contract::failure_file,
                           failed_role + "\n" + failure + "\n");
            } catch (const std::exception& e) {
                std::cerr << "capsim-coupler: " << e.what() << '\n';
            }
        }
        for (auto* link : links_) {
            link->abort("the coupler stopped the run at step " + std::to_string(n) + ": " + failure);
        }
        return protocol::run_contract::exit_failure;
    }
    if (!incomplete.empty()) { // the run itself ended, but its outputs did not
        std::cerr << "capsim-coupler: the run reached its end at step " << n << ", but " << incomplete.front()
                  << '\n';
        incomplete.erase(incomplete.begin());
        report_incomplete();
        for (auto* link : links_) {
            link->abort("the coupler could not complete its outputs");
        }
        return protocol::run_contract::exit_failure;
    }
    for (auto* link : links_) {
        link->shutdown();
    }
    write_run_report(run_dir, config, derived, times_, *capsules,
                     rows_ ? rows_->last_rows() : std::vector<DiagnosticRow>{},
                     step_ ? step_->contact() : std::nullopt);
    return 0;
}

} // namespace capsim::coupler
