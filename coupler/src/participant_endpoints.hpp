#pragma once
// The coupler's side of the transport to its participants (coupler_run.cpp makes one per run): where the
// endpoints are bound (ipc sockets in the run folder's private tmp/ipc/, or tcp ports), the run's CURVE keys,
// the launch files from which the launcher starts each participant, and the shared segments offered to the
// participants that can map them. The time loop sees none of it: it gets a protocol::CouplerLink per role.

#include "capsim/core/temporary_folder.hpp"
#include "capsim/coupler/case_config.hpp"
#include "capsim/protocol/curve.hpp"
#include "capsim/protocol/session.hpp"

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

namespace capsim::coupler::detail {

/// The run folder's housekeeping folder: the sockets (ipc/), the CURVE key files (keys/) and the name of a
/// temporary socket folder elsewhere (ipc-folder); the launcher removes it when the run ends.
inline constexpr const char* housekeeping_dir = "tmp";

class ParticipantEndpoints {
public:
    /// For ipc, makes the folder of the sockets: the run folder's tmp/ipc/ (mode 0700) or, where that path
    /// is too long for the socket of `longest_role` (the longest name of the run's roles), a private
    /// temporary folder removed with this object (and named in tmp/ipc-folder, for the launcher to remove
    /// should this object never be destroyed).
    ParticipantEndpoints(const TransportConfig& transport, std::filesystem::path run_dir,
                         const std::string& longest_role = "membrane");

    /// Binds the endpoint of `role` and writes launch/<role> for the launcher: the address to connect to,
    /// the receive timeout, the CURVE key file (tcp), capsim's `program` for the role, the MPI `ranks` to
    /// start it on (1: no mpirun) and the case's `command` in words. With CURVE, `options` gets the keys of
    /// this participant.
    protocol::CouplerLink bind(const std::string& role, protocol::EndpointOptions options,
                               const std::string& command, const std::string& program, int ranks = 1);

    /// Whether the step arrays of `link` go through a shared segment: over ipc (one host), when the case
    /// allows it and the participant offers it (PROTOCOL.md §2.4).
    bool sharing(const protocol::ParticipantLink& link) const;
    /// Whether the steps of `link` go whole through its segment, rung by a doorbell: where sharing(link),
    /// the case allows it and the participant offers it (PROTOCOL.md §2.5).
    bool ringing(const protocol::ParticipantLink& link) const;

    /// `setup` with the shared segment of `link` offered (ipc/<role>.shm), where sharing(link), and its
    /// doorbell where ringing(link). Each half has room for 12 values per node: the fluid's step (positions
    /// and forces, 6) and the membrane's reply (forces and two tensions per triangle, 7) with room to spare;
    /// a message that needs more goes inline.
    protocol::Message offer_shared_memory(protocol::Message setup, const protocol::ParticipantLink& link,
                                          std::size_t node_count) const;

    /// Removes the participants' key files (they read them when they started); never throws.
    void remove_keys() const noexcept;

private:
    TransportConfig transport_;
    std::filesystem::path run_dir_;
    std::filesystem::path socket_dir_;                    ///< of the ipc sockets and the shared segments
    std::optional<TemporaryFolder> temporary_socket_dir_; ///< where the run folder's path is too long
    std::optional<protocol::CurveKeyPair> server_keys_;   ///< tcp with CURVE: the coupler's, for this run
};

} // namespace capsim::coupler::detail
