#include "capsim/replay/drive.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/temporary_folder.hpp"
#include "capsim/protocol/role.hpp"
#include "capsim/protocol/session.hpp"
#include "capsim/protocol/setup_messages.hpp"
#include "capsim/recording/recording.hpp"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <optional>
#include <ostream>
#include <sys/wait.h>
#include <unistd.h>

namespace capsim::replay {

namespace {

namespace fs = std::filesystem;

/// The participant drive started: stopped (SIGTERM, then waited for) when drive ends, however it ends.
class ChildProcess {
public:
    ChildProcess(const std::string& command, const std::string& endpoint) {
        pid_ = fork();
        CAPSIM_VERIFY(pid_ >= 0, "cannot start the participant '" << command << "'");
        if (pid_ == 0) {
            // As the launcher does (tools/launch.sh): the command's words, then --endpoint ADDRESS.
            const std::string script = "exec " + command + " --endpoint \"$1\"";
            execl("/bin/sh", "sh", "-c", script.c_str(), "sh", endpoint.c_str(), static_cast<char*>(nullptr));
            _exit(127);
        }
    }
    ~ChildProcess() {
        if (pid_ > 0) {
            int status = 0;
            if (waitpid(pid_, &status, WNOHANG) == 0) {
                kill(pid_, SIGTERM);
                waitpid(pid_, &status, 0);
            }
        }
    }
    ChildProcess(const ChildProcess&) = delete;
    ChildProcess& operator=(const ChildProcess&) = delete;

private:
    pid_t pid_ = -1;
};

/// capsim's program that played `role` in the recording: the membrane solver its hello named
/// (capsim-membrane-spring too), where that is a program beside this one; else capsim's program for the role
/// ("membrane-2" is a membrane: capsim-membrane).
std::string own_participant(const std::string& role, const std::string& recorded_solver) {
    const fs::path folder = fs::read_symlink("/proc/self/exe").parent_path();
    const auto kind = protocol::role_of_instance(role);
    if (kind == protocol::Role::membrane && recorded_solver.rfind("capsim-membrane", 0) == 0 &&
        recorded_solver.find('/') == std::string::npos && fs::is_regular_file(folder / recorded_solver)) {
        return (folder / recorded_solver).string();
    }
    return (folder / ("capsim-" + std::string(protocol::role_name(kind.value_or(protocol::Role::membrane)))))
        .string();
}

protocol::Conventions expected_of(const recording::Recording& recording, const std::string& role) {
    protocol::Conventions expected = protocol::read_hello(recording.handshake(role, "hello")).conventions;
    const protocol::Message setup = recording.handshake(role, "setup");
    if (setup.has("ib_kernel")) {
        expected.kernel = setup.text("ib_kernel");
    } else {
        expected.kernel = expected.kernel.substr(0, expected.kernel.find(','));
    }
    return expected;
}

} // namespace

int drive(const DriveOptions& options, std::ostream& out, std::ostream& err) {
    try {
        const recording::Recording recording(options.recording);
        const auto roles = recording.roles();
        CAPSIM_VERIFY(std::find(roles.begin(), roles.end(), options.role) != roles.end(),
                      "the recording " << options.recording << " has no " << options.role);
        const protocol::ParticipantIdentity recorded =
            protocol::read_hello(recording.handshake(options.role, "hello"));
        out << "recording " << options.recording << ": case " << recording.case_name() << ", coupler "
            << recording.coupler_build() << "; the " << options.role << " then: " << recorded.solver << " "
            << recorded.version << "\n";

        protocol::Message setup = recording.handshake(options.role, "setup");
        for (const auto& [key, factor] : options.perturb) {
            CAPSIM_VERIFY(setup.has(key), "--perturb " << key << ": the recorded setup of the "
                                                       << options.role << " has no attribute '" << key
                                                       << "'");
            setup.set(key, setup.number(key) * factor);
            out << "perturbed: setup " << key << " x " << factor << " = " << setup.text(key) << "\n";
        }
        // A fluid's setup that left the populations' storage to it is replayed with what the recorded fluid
        // stored (its ready's precision; without one, double), so that the fluid now computes as it did,
        // whatever it would choose (PROTOCOL.md §7).
        const std::string precision_key(protocol::setup_key::precision);
        if (options.role == protocol::role_name(protocol::Role::fluid) && !setup.has(precision_key)) {
            setup.set(precision_key,
                      protocol::ParticipantReady::read_precision(recording.handshake(options.role, "ready")));
            out << "the setup asks for the recorded fluid's " << precision_key << " = "
                << setup.text(precision_key) << "\n";
        }

        protocol::EndpointOptions endpoint_options;
        endpoint_options.receive_timeout =
            std::chrono::milliseconds(std::llround(options.receive_timeout * 1000));
        std::optional<TemporaryFolder> folder; // a private folder for the ipc socket
        std::string address = options.endpoint;
        if (address.empty()) {
            folder.emplace("capsim-replay-");
            address = "ipc://" + folder->path() + "/" + options.role + ".sock";
        }
        protocol::CouplerLink link(protocol::Endpoint::bind(address, options.role, endpoint_options),
                                   options.role);
        std::optional<ChildProcess> child;
        if (options.endpoint.empty()) {
            child.emplace(options.command.empty() ? own_participant(options.role, recorded.solver)
                                                  : options.command,
                          link.endpoint().address());
        } else {
            out << "waiting for the " << options.role << " at " << link.endpoint().address() << "\n";
        }
        const protocol::ParticipantIdentity& now = link.await_hello(expected_of(recording, options.role));
        out << "the " << options.role << " now: " << now.solver << " " << now.version << "\n";

        const protocol::Message ready = link.setup(setup);
        const auto ready_differences =
            compare(ready, recording.handshake(options.role, "ready"), options.tolerance);
        out << "ready: " << (ready_differences.empty() ? "no arrays or numbers" : describe(ready_differences))
            << "\n";

        const std::vector<std::int64_t>& steps = recording.steps(options.role);
        std::int64_t first_beyond = -1;
        std::size_t compared = 0;
        for (std::size_t i = 0; i < steps.size(); ++i) {
            if (!options.all_steps && steps[i] != static_cast<std::int64_t>(i)) {
                out << "stopped before step " << steps[i] << ": the recording skips steps " << i << " to "
                    << steps[i] - 1 << ", and the " << options.role
                    << " has state (--all-steps compares a stateless participant at every recorded step)\n";
                break;
            }
            const protocol::Message reply = link.step(recording.request(options.role, i));
            const auto differences = compare(reply, recording.reply(options.role, i), options.tolerance);
            out << "step " << steps[i] << ": " << describe(differences) << "\n";
            if (any_beyond(differences) && first_beyond < 0) {
                first_beyond = steps[i];
            }
            link.keep_alive(steps[i]);
            ++compared;
        }
        link.shutdown();
        if (any_beyond(ready_differences) && first_beyond < 0) {
            out << "FAILED: the ready differs from the recorded one beyond the tolerance\n";
            return 1;
        }
        if (first_beyond >= 0) {
            out << "FAILED: first step beyond the tolerance (rtol " << options.tolerance.rtol << ", atol "
                << options.tolerance.atol << "): " << first_beyond << "\n";
            return 1;
        }
        out << "passed: " << compared << " steps of the " << options.role << " within rtol "
            << options.tolerance.rtol << ", atol " << options.tolerance.atol << "\n";
        return 0;
    } catch (const std::exception& e) {
        err << "capsim-replay drive: " << e.what() << "\n";
        return 2;
    }
}

} // namespace capsim::replay
