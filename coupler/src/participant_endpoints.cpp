#include "participant_endpoints.hpp"

#include "capsim/io/text_file.hpp"
#include "capsim/protocol/shared_segment.hpp"

#include <iostream>
#include <sstream>
#include <system_error>

namespace capsim::coupler::detail {

namespace fs = std::filesystem;

namespace {

/// The address the coupler binds for `role` (connect_address() gives the participants' side).
std::string bind_address(const TransportConfig& t, const fs::path& socket_dir, const std::string& role) {
    if (t.kind == "ipc") {
        return "ipc://" + (socket_dir / (role + ".sock")).string();
    }
    // membrane at port, fluid at port + 1 (as before there were several membranes), membrane-k at port + k.
    const std::string_view instance = role;
    const int offset = role == "membrane" ? 0
                       : role == "fluid"  ? 1
                                          : std::stoi(std::string(instance.substr(instance.rfind('-') + 1)));
    const std::string port = t.port == 0 ? "*" : std::to_string(t.port + offset);
    return "tcp://" + t.host + ":" + port;
}

std::string connect_address(const std::string& bound) {
    // A wildcard host cannot be connected to; the participants on this host use loopback.
    const std::string any = "tcp://0.0.0.0:";
    return bound.rfind(any, 0) == 0 ? "tcp://127.0.0.1:" + bound.substr(any.size()) : bound;
}

} // namespace

namespace {

/// RUN/tmp/<name>, made private (0700) with RUN/tmp: the run's housekeeping, which the launcher removes at
/// the end of the run whatever became of the coupler (docs/running.md, "The run folder").
fs::path housekeeping_folder(const fs::path& run_dir, const std::string& name) {
    const fs::path folder = run_dir / housekeeping_dir / name;
    fs::create_directories(folder);
    fs::permissions(folder.parent_path(), fs::perms::owner_all, fs::perm_options::replace);
    fs::permissions(folder, fs::perms::owner_all, fs::perm_options::replace);
    return folder;
}

} // namespace

ParticipantEndpoints::ParticipantEndpoints(const TransportConfig& transport, fs::path run_dir,
                                           const std::string& longest_role)
    : transport_(transport)
    , run_dir_(std::move(run_dir)) {
    if (transport_.kind != "ipc") {
        return;
    }
    // 108 bytes with the terminating zero, as a deep sweep folder can exceed.
    constexpr std::size_t max_socket_path = 107;
    const fs::path in_run = run_dir_ / housekeeping_dir / "ipc";
    if ((in_run / (longest_role + ".sock")).string().size() <= max_socket_path) {
        socket_dir_ = housekeeping_folder(run_dir_, "ipc");
        return;
    }
    temporary_socket_dir_.emplace("capsim-ipc-");
    std::cout << "capsim-coupler: ipc sockets in " << temporary_socket_dir_->path()
              << " (the run folder's path is too long for a socket's " << max_socket_path << " characters)\n";
    socket_dir_ = temporary_socket_dir_->path();
    // For the launcher, which removes it at the end also when the coupler was killed and could not.
    housekeeping_folder(run_dir_, "");
    io::write_text_file((run_dir_ / housekeeping_dir / "ipc-folder").string(), socket_dir_.string() + "\n");
}

protocol::CouplerLink ParticipantEndpoints::bind(const std::string& role, protocol::EndpointOptions options,
                                                 const std::string& command, const std::string& program,
                                                 int ranks) {
    // tcp with CURVE: a key pair of the coupler's for the run, one for each participant, whose public key is
    // the only one its endpoint accepts; the participant's pair goes to tmp/keys/<role>.key (0600).
    std::string key_file;
    if (transport_.kind == "tcp" && transport_.curve) {
        if (!server_keys_) {
            server_keys_ = protocol::make_curve_key_pair();
            housekeeping_folder(run_dir_, "keys");
        }
        const protocol::CurveKeyPair participant = protocol::make_curve_key_pair();
        key_file = (run_dir_ / housekeeping_dir / "keys" / (role + ".key")).string();
        protocol::write_curve_key_file(key_file, participant, server_keys_->public_key);
        options.curve = protocol::CurveSettings{*server_keys_, participant.public_key};
    }
    protocol::Endpoint endpoint =
        protocol::Endpoint::bind(bind_address(transport_, socket_dir_, role), role, options);
    if (transport_.kind == "tcp" && !transport_.curve) {
        // Plain tcp (loopback only, case_file.cpp): nothing tells the participant from any other process of
        // the host, so the first to connect takes the role. Said loudly, once per endpoint.
        std::cout << "capsim-coupler: WARNING: transport.curve = false: the " << role << " endpoint "
                  << endpoint.address() << " is unauthenticated: the first process of this host to connect "
                  << "is taken as the " << role << ", whoever runs it; remove transport.curve (CURVE is the "
                  << "default on tcp) unless a participant of your own cannot use it\n";
    }
    // The launcher starts the participants from these files, fields ended by NUL (no character of a path or
    // a command can break them): the address, the receive timeout in seconds (for capsim's own
    // participants), the key file (empty: none; passed to every participant as --curve-keys), capsim's
    // program for the role (run when the case gives no command), the MPI ranks to start it on (1: as a
    // process of its own; more: the launcher adds mpirun's words, for it knows how this host runs mpirun:
    // docs/running.md, "The fluid on several ranks"), then the words of the case's command, which the
    // launcher runs without a shell.
    fs::create_directories(run_dir_ / "launch");
    std::ostringstream launch;
    launch << connect_address(endpoint.address()) << '\0' << transport_.receive_timeout << '\0' << key_file
           << '\0' << program << '\0' << ranks << '\0';
    for (const std::string& word : command_words(command)) {
        launch << word << '\0';
    }
    // Written whole and renamed into place: the launcher starts the participant as soon as it is there.
    io::write_text_file((run_dir_ / "launch" / role).string(), launch.str());
    return protocol::CouplerLink(std::move(endpoint), role);
}

bool ParticipantEndpoints::sharing(const protocol::ParticipantLink& link) const {
    return transport_.kind == "ipc" && transport_.shared_memory &&
           protocol::has_capability(link.identity(), protocol::capability_shared_memory);
}

bool ParticipantEndpoints::ringing(const protocol::ParticipantLink& link) const {
    return sharing(link) && transport_.doorbell &&
           protocol::has_capability(link.identity(), protocol::capability_doorbell);
}

protocol::Message ParticipantEndpoints::offer_shared_memory(protocol::Message setup,
                                                            const protocol::ParticipantLink& link,
                                                            std::size_t node_count) const {
    if (sharing(link)) {
        const bool doorbell = ringing(link);
        const std::size_t bytes =
            protocol::SharedSegment::size_for(12 * node_count * sizeof(double), 4, doorbell);
        setup.set(std::string(protocol::shared_memory_key), (socket_dir_ / (link.role() + ".shm")).string())
            .set(std::string(protocol::shared_memory_bytes_key), static_cast<std::int64_t>(bytes));
        if (doorbell) {
            setup.set(std::string(protocol::shared_memory_doorbell_key),
                      static_cast<std::int64_t>(protocol::doorbell_mailbox_bytes));
        }
    }
    return setup;
}

void ParticipantEndpoints::remove_keys() const noexcept {
    std::error_code ignored;
    fs::remove_all(run_dir_ / housekeeping_dir / "keys", ignored);
}

} // namespace capsim::coupler::detail
