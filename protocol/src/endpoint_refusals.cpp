#include "endpoint_refusals.hpp"

#include "capsim/protocol/curve.hpp"
#include "capsim/protocol/endpoint.hpp"

#include <zmq.hpp>

#include <vector>

namespace capsim::protocol::detail {

void refuse_stranger(const std::string& peer_role, const std::string& address) {
    throw PeerError("a process that does not speak ZeroMQ's protocol connected to the " + peer_role +
                        " endpoint " + address +
                        " and was dropped (its bytes are not ZMTP, and were "
                        "not read); the " +
                        peer_role + " itself had not connected yet; the run stops",
                    std::string(foreign_peer));
}

void refuse_handshake(const RefusingEndpoint& endpoint, std::uint16_t id, const std::string& where) {
    const std::string& peer_role = endpoint.peer_role;
    const std::string& address = endpoint.address;
    std::string who;
    for (const std::string& refused : endpoint.curve_domain.empty()
                                          ? std::vector<std::string>{}
                                          : take_refused_curve_clients(endpoint.curve_domain)) {
        who += (who.empty() ? " (" : "; ") + refused;
    }
    who += who.empty() ? "" : ")";
    const char* why = id == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH ? "its CURVE key is not the expected one"
                      : id == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL
                          ? "it does not speak ZeroMQ's protocol with this endpoint's security"
                          : "the security handshake failed";
    if (endpoint.binds && endpoint.curve && id != ZMQ_EVENT_HANDSHAKE_FAILED_AUTH) {
        // ZMTP without CURVE: most likely the participant's own command, started without the key file
        // the launcher passes (--curve-keys): the participant is named.
        throw PeerError("a process without CURVE tried to connect to the " + peer_role + " endpoint " +
                            address + who +
                            " and was refused: it did not complete the CURVE handshake (no key, or "
                            "ZeroMQ without security) (the " +
                            peer_role +
                            " command must take the key file it is given, --curve-keys, PROTOCOL.md §1; "
                            "or a process that is not the " +
                            peer_role + "); the run stops",
                        peer_role);
    }
    if (endpoint.binds) {
        throw PeerError("a process that is not the " + peer_role + " tried to connect to the " + peer_role +
                            " endpoint " + address + who + " and was refused: " + why +
                            (endpoint.curve ? " (tcp with CURVE accepts the participant the coupler made "
                                              "the key for, and nothing else)"
                                            : "") +
                            "; the run stops",
                        std::string(foreign_peer));
    }
    throw PeerError(
        "the " + peer_role + " at " + where + " failed the handshake: " + why +
        (endpoint.curve ? " (it is not the coupler whose public key this participant holds)" : ""));
}

} // namespace capsim::protocol::detail
