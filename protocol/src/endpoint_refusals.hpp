#pragma once
// The sentences with which an endpoint refuses a connection that is not its peer's (endpoint.cpp): what
// connected, from where, and whom the launcher should blame (PROTOCOL.md §1).

#include <cstdint>
#include <string>

namespace capsim::protocol::detail {

/// The endpoint a refusal speaks for.
struct RefusingEndpoint {
    const std::string& peer_role;
    const std::string& address;
    bool binds;                      ///< the coupler's side
    bool curve;                      ///< secured with CURVE
    const std::string& curve_domain; ///< the ZAP domain of a CURVE server endpoint, or empty
};

/// A connection that closed before any connection of this endpoint completed ZeroMQ's handshake: bytes
/// that are not ZMTP (a port scanner, an HTTP client), which libzmq drops without a handshake event. Not
/// the participant's doing: it is named as a foreign process. Throws PeerError.
[[noreturn]] void refuse_stranger(const std::string& peer_role, const std::string& address);

/// A failed handshake (the monitor's event `id`, from `where`): another CURVE key, no key, another
/// mechanism, or not ZMTP at all. Throws PeerError naming what connected, and whom it blames.
[[noreturn]] void refuse_handshake(const RefusingEndpoint& endpoint, std::uint16_t id,
                                   const std::string& where);

} // namespace capsim::protocol::detail
