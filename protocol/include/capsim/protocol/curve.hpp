#pragma once
// ZeroMQ CURVE on tcp: the coupler's endpoints are CURVE servers that accept one client
// key each, the key of the participant the coupler made it for; a participant is a CURVE client that knows
// the coupler's public key. Keys are the 40-character Z85 text of ZeroMQ (RFC 32). Everything on the wire is
// then encrypted and authenticated: a process without the participant's secret key cannot connect, and a
// process that is not the coupler cannot pose as it.
//
// The key of each endpoint is checked by a ZAP handler (ZeroMQ's RFC 27), one per process, that answers for
// every CURVE server endpoint by its domain; a refused connection is kept, for the endpoint to report.

#include <optional>
#include <string>
#include <vector>

namespace capsim::protocol {

struct CurveKeyPair {
    std::string public_key; ///< Z85, 40 characters
    std::string secret_key;
};

/// A fresh key pair (zmq_curve_keypair); throws capsim::Error when this libzmq has no CURVE.
CurveKeyPair make_curve_key_pair();

/// What an endpoint needs for CURVE. The coupler's side (a server): its own pair and the one client public
/// key it accepts. A participant's side (a client): its own pair and the server's public key.
struct CurveSettings {
    CurveKeyPair own;
    std::string peer_public_key;
};

/// The key file the coupler hands a participant (mode 0600): lines "server_public=", "public=", "secret=".
void write_curve_key_file(const std::string& path, const CurveKeyPair& participant,
                          const std::string& server_public_key);
/// Reads such a file into a participant's settings; throws capsim::Error naming the file and the line.
CurveSettings read_curve_key_file(const std::string& path);

namespace detail {
/// Lets the ZAP handler accept `client_public_key` (and nothing else) for `domain`; starts the handler.
void allow_curve_client(const std::string& domain, const std::string& client_public_key);
/// Stops accepting clients for `domain`.
void forget_curve_domain(const std::string& domain);
/// The connections refused for `domain` since the last call ("address 127.0.0.1, key ..."), taken.
std::vector<std::string> take_refused_curve_clients(const std::string& domain);
} // namespace detail

} // namespace capsim::protocol
