#pragma once
// One end of a capsim connection: the coupler binds one Endpoint per participant, each participant
// connects one. Every receive has a deadline; a peer that disconnects (its process exited or was killed)
// or stays silent past the deadline is reported by name; heartbeats from a busy peer extend the deadline.
// ZeroMQ stays behind this header (pimpl): only capsim::protocol includes it.

#include "capsim/core/error.hpp"
#include "capsim/protocol/curve.hpp"
#include "capsim/protocol/message.hpp"
#include "capsim/protocol/step_context.hpp"

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace capsim::protocol {

class SharedSegment;

/// The peer died, went silent, broke the protocol, or reported an error.
/// The peer failed or broke the protocol: gone, silent past its deadline, unreadable, an error reply, a
/// mismatch. peer() names the role it blames ("membrane", "fluid", "coupler"), so that the launcher can name
/// the process that failed; it is empty when the failure is no peer's own (a foreign process at the port).
class PeerError : public capsim::Error {
public:
    explicit PeerError(const std::string& message, std::string peer = {})
        : capsim::Error(message)
        , peer_(std::move(peer)) {}
    const std::string& peer() const { return peer_; }

private:
    std::string peer_;
};

/// The peer() of a PeerError that blames no participant but a process that is none of the run's (a
/// second connection, another CURVE key, bytes that are not ZMTP): the coupler's failure file names it so,
/// and the launcher says so instead of naming a participant or the coupler (docs/running.md).
inline constexpr std::string_view foreign_peer = "foreign";

/// SIGINT or SIGTERM arrived while waiting (see capsim/core/stop_signal.hpp).
class StopRequested : public capsim::Error {
public:
    using capsim::Error::Error;
};

struct EndpointOptions {
    /// How long a receive waits for the peer's next message (heartbeats restart the wait).
    std::chrono::milliseconds receive_timeout{30'000};
    /// keep_alive() sends a heartbeat when nothing was sent for this long; also ZeroMQ's own (ZMTP)
    /// heartbeat interval, which detects a frozen or unreachable peer process.
    std::chrono::milliseconds heartbeat_interval{1'000};
    /// A connection whose ZMTP heartbeats go unanswered this long is closed and counts as lost.
    std::chrono::milliseconds connection_timeout{5'000};
    /// Larger incoming messages are refused by ZeroMQ before they are read.
    std::int64_t max_message_bytes = std::int64_t{1} << 30;
    /// After a stop signal, how long each receive (and send) still waits for the peer before it throws
    /// StopRequested; 0: at once. A stop signal reaches every process of a terminal at the same moment: the
    /// coupler then finishes the step under way and writes a checkpoint, which needs its participants to
    /// answer a little longer (PROTOCOL.md §8).
    std::chrono::milliseconds stop_grace{0};
    /// CURVE security (curve.hpp), for tcp: on the coupler's side its key pair and the one participant key
    /// it accepts; on a participant's side its key pair and the coupler's public key. A connection that
    /// fails the handshake (another key, no key, another mechanism) is refused and reported by the next
    /// send or receive, naming where it came from.
    std::optional<CurveSettings> curve;
};

class Endpoint final : public StepContext {
public:
    /// Coupler side: binds `address` (ipc://path or tcp://host:port, port * for any) for the participant
    /// playing `peer_role`. Only one peer may connect.
    static Endpoint bind(const std::string& address, std::string peer_role,
                         const EndpointOptions& options = {});
    /// Participant side: connects to the coupler at `address`; `peer_role` names the coupler in messages.
    static Endpoint connect(const std::string& address, std::string peer_role,
                            const EndpointOptions& options = {});

    Endpoint(Endpoint&&) noexcept;
    Endpoint& operator=(Endpoint&&) noexcept;
    ~Endpoint();

    /// The address as bound (a wildcard tcp port resolved) or as connected to.
    const std::string& address() const;
    const std::string& peer_role() const;
    const EndpointOptions& options() const;
    /// Whether a peer has ever connected (a participant that never started or exited at once has not).
    bool ever_connected() const noexcept;
    /// Changes options().stop_grace from the next receive or send on: the coupler waits out none before
    /// its first step, when a stop has nothing to finish (PROTOCOL.md §8).
    void set_stop_grace(std::chrono::milliseconds grace);

    /// Sends `message`; throws PeerError when the peer is gone or the message cannot leave in time (within
    /// the receive timeout: a message waits for a connection, ZMQ_IMMEDIATE).
    void send(const Message& message);
    /// The same, waiting at most `timeout` for a connection to take it: for the last word to a peer that
    /// may never have connected (a shutdown or an abort must not wait the whole receive timeout).
    void send(const Message& message, std::chrono::milliseconds timeout);

    /// The peer's next message other than a heartbeat. `awaited` completes the sentence of a timeout:
    /// "<peer> sent nothing for <awaited> in 30 s". Throws PeerError (silence, disconnect, malformed
    /// message) or StopRequested (a stop signal arrived, and stop_grace has passed since this call saw it).
    Message receive(std::string_view awaited);
    /// The same with a deadline other than options().receive_timeout.
    Message receive(std::string_view awaited, std::chrono::milliseconds timeout);

    /// After a participant's last message (its ack of a shutdown or an abort): waits until the peer has
    /// closed the connection, at most `timeout`, and swallows every error. ZeroMQ sends from a background
    /// thread, and a process that exits right after send() can take its last message with it; the peer
    /// hanging up after reading it is the proof that it arrived.
    void await_peer_gone(std::chrono::milliseconds timeout) noexcept;

    /// Sends a heartbeat for `step` when nothing was sent for heartbeat_interval; cheap to call often
    /// from long computations and output writing.
    void keep_alive(std::int64_t step) override;

    /// From now on, steps and step replies sent carry their arrays in `segment` (the sender's half), and
    /// arrays received may lie in it (shared_segment.hpp). Both ends call it once the handshake agreed on
    /// the segment; the endpoint keeps it mapped as long as it lives. With `doorbell` (agreed too,
    /// PROTOCOL.md §2.5) steps and step replies travel whole through the segment's mailboxes, each message
    /// over ZeroMQ rings the peer's bell after it, and receive() sleeps on this end's bell.
    void share(std::shared_ptr<SharedSegment> segment, bool doorbell = false);

    /// A task receive() runs whenever it wakes while waiting (at least every 200 ms), e.g. the coupler's
    /// heartbeats to its other participant, which must not time out while this one computes.
    void set_idle_task(std::function<void()> task) override;

private:
    struct Impl;
    explicit Endpoint(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

} // namespace capsim::protocol
