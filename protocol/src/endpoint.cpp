#include "capsim/protocol/endpoint.hpp"

#include "doorbell.hpp"
#include "endpoint_refusals.hpp"
#include "zmq_context.hpp"

#include "capsim/core/stop_signal.hpp"
#include "capsim/protocol/codec.hpp"
#include "capsim/protocol/shared_segment.hpp"

#include <zmq.hpp>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <optional>
#include <sstream>
#include <sys/un.h>
#include <thread>

namespace capsim::protocol {

zmq::context_t& detail::process_context() {
    static auto* context = new zmq::context_t(1);
    return *context;
}

namespace {

using detail::process_context;

using Clock = std::chrono::steady_clock;

/// 0, 1, 2, ...: names of this process's monitors and CURVE domains.
int next_number() {
    static std::atomic<int> counter{0};
    return counter++;
}

std::string monitor_address() {
    return "inproc://capsim-monitor-" + std::to_string(next_number());
}

void verify_address(const std::string& address) {
    const bool ipc = address.rfind("ipc://", 0) == 0;
    const bool tcp = address.rfind("tcp://", 0) == 0;
    CAPSIM_VERIFY(ipc || tcp, "endpoint address '" << address << "' must start with ipc:// or tcp://");
    if (ipc) {
        constexpr std::size_t limit = sizeof(sockaddr_un{}.sun_path) - 1;
        const std::size_t length = address.size() - 6;
        CAPSIM_VERIFY(length > 0 && length <= limit,
                      "ipc socket path '"
                          << address.substr(6) << "' has " << length << " characters; the system "
                          << "allows at most " << limit << " (use a shorter run folder, or tcp://)");
    }
}

/// A ZeroMQ message over `frame`'s bytes: an array's values are not copied but lent to ZeroMQ, with a
/// reference to their storage that ZeroMQ's I/O thread drops once it has sent them (zmq_msg_init_data).
zmq::message_t zero_copy_message(const OutFrame& frame) {
    const std::span<const std::byte> bytes = frame.bytes();
    if (!frame.storage || bytes.empty()) {
        return zmq::message_t(bytes.data(), bytes.size());
    }
    auto* lent = new std::shared_ptr<const void>(frame.storage);
    return zmq::message_t(
        const_cast<std::byte*>(bytes.data()), bytes.size(),
        [](void*, void* hint) { delete static_cast<std::shared_ptr<const void>*>(hint); }, lent);
}

double seconds(std::chrono::milliseconds ms) {
    return static_cast<double>(ms.count()) / 1000.0;
}

} // namespace

struct Endpoint::Impl {
    Impl(std::string address_, std::string peer_role_, const EndpointOptions& options_, bool binds_)
        : address(std::move(address_))
        , peer_role(std::move(peer_role_))
        , options(options_)
        , binds(binds_)
        , socket(process_context(), zmq::socket_type::dealer)
        , monitor(process_context(), zmq::socket_type::pair) {
        verify_address(address);
        CAPSIM_VERIFY(options.receive_timeout.count() > 0, "receive timeout must be positive");
        socket.set(zmq::sockopt::linger, 0);
        socket.set(zmq::sockopt::immediate, 1); // queue nothing for a peer that is not connected
        socket.set(zmq::sockopt::maxmsgsize, options.max_message_bytes);
        socket.set(zmq::sockopt::heartbeat_ivl, static_cast<int>(options.heartbeat_interval.count()));
        socket.set(zmq::sockopt::heartbeat_timeout, static_cast<int>(options.connection_timeout.count()));
        socket.set(zmq::sockopt::heartbeat_ttl, static_cast<int>(options.connection_timeout.count()));
        socket.set(zmq::sockopt::sndtimeo, static_cast<int>(options.receive_timeout.count()));
        if (options.curve) {
            CAPSIM_VERIFY(address.rfind("tcp://", 0) == 0,
                          "CURVE security is for tcp; " << address << " is not");
            socket.set(zmq::sockopt::curve_secretkey, options.curve->own.secret_key);
            socket.set(zmq::sockopt::curve_publickey, options.curve->own.public_key);
            if (binds) {
                // The ZAP handler accepts this endpoint's participant key only (curve.hpp).
                curve_domain = "capsim-" + peer_role + "-" + std::to_string(next_number());
                socket.set(zmq::sockopt::curve_server, 1);
                socket.set(zmq::sockopt::zap_domain, curve_domain);
                detail::allow_curve_client(curve_domain, options.curve->peer_public_key);
            } else {
                socket.set(zmq::sockopt::curve_serverkey, options.curve->peer_public_key);
            }
        }
        const std::string monitor_at = monitor_address();
        const int events = ZMQ_EVENT_ACCEPTED | ZMQ_EVENT_CONNECTED | ZMQ_EVENT_DISCONNECTED |
                           ZMQ_EVENT_HANDSHAKE_SUCCEEDED | ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL |
                           ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL | ZMQ_EVENT_HANDSHAKE_FAILED_AUTH;
        CAPSIM_VERIFY(zmq_socket_monitor(socket.handle(), monitor_at.c_str(), events) == 0,
                      "cannot monitor the socket for " << peer_role << ": " << zmq_strerror(zmq_errno()));
        monitor.set(zmq::sockopt::linger, 0);
        monitor.connect(monitor_at);
        try {
            if (binds) {
                socket.bind(address);
                address = socket.get(zmq::sockopt::last_endpoint);
            } else {
                socket.connect(address);
            }
        } catch (const zmq::error_t& e) {
            fail("cannot " + std::string(binds ? "bind " : "connect to ") + address + " for the " +
                 peer_role + ": " + e.what());
        }
        last_send = Clock::now();
    }

    // Stop the monitor before its reader closes: libzmq writes events to the monitor's PAIR socket from
    // its I/O thread without a timeout, and a PAIR without a peer blocks that thread, and with it every
    // connection of the process.
    ~Impl() {
        zmq_socket_monitor(socket.handle(), nullptr, 0);
        if (!curve_domain.empty()) {
            detail::forget_curve_domain(curve_domain);
        }
    }
    Impl(const Impl&) = delete;
    Impl& operator=(const Impl&) = delete;

    /// Reads the monitor's pending events; keeps count of live connections.
    void drain_monitor() {
        zmq::message_t event;
        while (monitor.recv(event, zmq::recv_flags::dontwait)) {
            std::uint16_t id = 0;
            if (event.size() >= sizeof id) {
                std::memcpy(&id, event.data(), sizeof id);
            }
            zmq::message_t where;
            (void)monitor.recv(where, zmq::recv_flags::dontwait); // second frame: the endpoint
            if (id == ZMQ_EVENT_ACCEPTED || id == ZMQ_EVENT_CONNECTED) {
                ++connections;
                ever_connected = true;
            } else if (id == ZMQ_EVENT_HANDSHAKE_SUCCEEDED) {
                handshaken = true;
            } else if (id == ZMQ_EVENT_DISCONNECTED) {
                --connections;
                lost = true;
                if (binds && !handshaken) {
                    detail::refuse_stranger(peer_role, address);
                }
            } else { // a handshake failed: another key, no key, another mechanism or not ZMTP at all
                detail::refuse_handshake({peer_role, address, binds, options.curve.has_value(), curve_domain},
                                         id, where.to_string());
            }
        }
        if (binds && connections > 1) {
            throw PeerError("a second process connected to the " + peer_role + " endpoint " + address +
                                "; only one " + peer_role + " may take part",
                            std::string(foreign_peer));
        }
    }

    std::string lost_message(std::string_view awaited) const {
        return peer_role + " disconnected while waiting for " + std::string(awaited) +
               " (its process exited, was killed, or stopped answering)";
    }

    /// The directions of this end's messages in a shared segment: the coupler binds, a participant connects.
    SharedDirection outgoing() const {
        return binds ? SharedDirection::to_participant : SharedDirection::to_coupler;
    }
    SharedDirection incoming() const {
        return binds ? SharedDirection::to_coupler : SharedDirection::to_participant;
    }

    /// One multipart message, if one is waiting.
    std::optional<Message> try_read() {
        std::vector<zmq::message_t> parts;
        while (true) {
            zmq::message_t part;
            if (!socket.recv(part, zmq::recv_flags::dontwait)) {
                if (parts.empty()) {
                    return std::nullopt;
                }
                continue; // the rest of a multipart message is delivered atomically: it is already here
            }
            const bool more = part.more();
            parts.push_back(std::move(part));
            if (!more) {
                break;
            }
        }
        // The arrays of the message view the received parts (no copy) and keep them alive.
        auto received = std::make_shared<const std::vector<zmq::message_t>>(std::move(parts));
        std::vector<FrameView> views;
        views.reserve(received->size());
        for (const auto& p : *received) {
            views.emplace_back(static_cast<const std::byte*>(p.data()), p.size());
        }
        try {
            return decode(views, array_area(incoming()), received);
        } catch (const capsim::Error& e) {
            throw PeerError(peer_role + " sent a message this program cannot read: " + e.what(), peer_role);
        }
    }

    /// The message the peer posted through the doorbell, if one is waiting there.
    std::optional<Message> try_take() {
        try {
            std::optional<detail::PostedFrames> posted = doorbell->take();
            if (!posted) {
                return std::nullopt;
            }
            return decode(posted->frames, array_area(incoming()), posted->storage);
        } catch (const capsim::Error& e) {
            throw PeerError(peer_role + " posted a message this program cannot read: " + e.what(), peer_role);
        }
    }

    /// Where the arrays of `direction`'s messages may lie in the shared segment: none without one, the
    /// half without its mailbox with the doorbell.
    std::span<std::byte> array_area(SharedDirection direction) const {
        if (!shared) {
            return {};
        }
        return doorbell ? doorbell->arrays(direction) : shared->half(direction);
    }

    std::string address;
    std::string peer_role;
    EndpointOptions options;
    std::function<void()> idle_task;          // run while receive() waits (set_idle_task)
    std::shared_ptr<SharedSegment> shared;    // the step arrays' data path, once agreed (share())
    std::optional<detail::Doorbell> doorbell; // the steps' own path through it, once agreed
    bool binds;
    std::string curve_domain; // the ZAP domain of a CURVE server endpoint
    zmq::socket_t socket;
    zmq::socket_t monitor;
    int connections = 0;
    bool ever_connected = false;
    bool handshaken = false; ///< a connection completed ZeroMQ's handshake
    bool lost = false;
    Clock::time_point last_send;
};

Endpoint::Endpoint(std::unique_ptr<Impl> impl)
    : impl_(std::move(impl)) {}
Endpoint::Endpoint(Endpoint&&) noexcept = default;
Endpoint& Endpoint::operator=(Endpoint&&) noexcept = default;
Endpoint::~Endpoint() = default;

Endpoint Endpoint::bind(const std::string& address, std::string peer_role, const EndpointOptions& options) {
    return Endpoint(std::make_unique<Impl>(address, std::move(peer_role), options, true));
}

Endpoint Endpoint::connect(const std::string& address, std::string peer_role,
                           const EndpointOptions& options) {
    return Endpoint(std::make_unique<Impl>(address, std::move(peer_role), options, false));
}

const std::string& Endpoint::address() const {
    return impl_->address;
}
const std::string& Endpoint::peer_role() const {
    return impl_->peer_role;
}
bool Endpoint::ever_connected() const noexcept {
    try {
        impl_->drain_monitor();
    } catch (...) { // a refused second connection: what counts here is whether one came
    }
    return impl_->ever_connected;
}

void Endpoint::set_stop_grace(std::chrono::milliseconds grace) {
    impl_->options.stop_grace = grace;
}

const EndpointOptions& Endpoint::options() const {
    return impl_->options;
}

void Endpoint::share(std::shared_ptr<SharedSegment> segment, bool doorbell) {
    Impl& m = *impl_;
    m.shared = std::move(segment);
    m.doorbell.reset();
    if (doorbell) {
        m.doorbell.emplace(m.shared, m.outgoing());
    }
}

void Endpoint::send(const Message& message, std::chrono::milliseconds timeout) {
    Impl& m = *impl_;
    m.socket.set(zmq::sockopt::sndtimeo, static_cast<int>(timeout.count()));
    try {
        send(message);
    } catch (...) {
        m.socket.set(zmq::sockopt::sndtimeo, static_cast<int>(m.options.receive_timeout.count()));
        throw;
    }
    m.socket.set(zmq::sockopt::sndtimeo, static_cast<int>(m.options.receive_timeout.count()));
}

void Endpoint::send(const Message& message) {
    Impl& m = *impl_;
    m.drain_monitor();
    if (m.lost && m.connections <= 0) {
        throw PeerError("cannot send " + message.describe() + " to the " + m.peer_role + ": " +
                            m.lost_message("it"),
                        m.peer_role);
    }
    // Only steps and their replies alternate strictly (PROTOCOL.md §4), so only they may use the segment.
    const bool through_segment =
        m.shared && (message.type() == MessageType::step || message.type() == MessageType::step_reply);
    const std::vector<OutFrame> frames =
        encode(message, through_segment ? m.array_area(m.outgoing()) : std::span<std::byte>{});
    if (through_segment && m.doorbell && m.doorbell->post(frames)) {
        m.last_send = Clock::now();
        return;
    }
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const auto flags = i + 1 < frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::none;
        zmq::message_t part = zero_copy_message(frames[i]);
        std::optional<std::size_t> sent;
        for (bool interrupted = true; interrupted;) {
            interrupted = false;
            try {
                sent = m.socket.send(part, flags); // on failure the part stays ours, to send again
            } catch (const zmq::error_t& e) {
                if (e.num() != EINTR) {
                    throw PeerError("cannot send " + message.describe() + " to the " + m.peer_role + ": " +
                                        e.what(),
                                    m.peer_role);
                }
                if (stop_requested() && m.options.stop_grace.count() == 0) {
                    throw StopRequested("stop signal while sending " + message.describe() + " to the " +
                                        m.peer_role);
                }
                interrupted = true; // a signal, during a stop's grace or another one: the frame is not sent
            }
        }
        if (!sent) {
            throw PeerError("cannot send " + message.describe() + " to the " + m.peer_role + " within " +
                                std::to_string(seconds(m.options.receive_timeout)) + " s: no connection",
                            m.peer_role);
        }
    }
    if (m.doorbell && message.type() != MessageType::heartbeat) { // a peer asleep on the bell wakes for it
        m.doorbell->ring_for_socket_message();
    }
    m.last_send = Clock::now();
}

void Endpoint::await_peer_gone(std::chrono::milliseconds timeout) noexcept {
    Impl& m = *impl_;
    const auto deadline = Clock::now() + timeout;
    try {
        while (Clock::now() < deadline) {
            m.drain_monitor();
            if (m.lost && m.connections <= 0) {
                return;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
    } catch (...) { // a second connection or a failed handshake now changes nothing: the message is out
    }
}

Message Endpoint::receive(std::string_view awaited) {
    return receive(awaited, impl_->options.receive_timeout);
}

Message Endpoint::receive(std::string_view awaited, std::chrono::milliseconds timeout) {
    Impl& m = *impl_;
    auto deadline = Clock::now() + timeout;
    std::optional<Clock::time_point> stop_deadline; // set when this call first sees a stop signal
    while (true) {
        // Read before looking: a message that comes after the look moves the bell, and the wait below
        // returns at once.
        const std::uint32_t bell = m.doorbell ? m.doorbell->bell() : 0;
        m.drain_monitor();
        if (auto message = m.try_read()) {
            if (message->type() == MessageType::heartbeat) {
                deadline = Clock::now() + timeout;
                continue;
            }
            if (m.doorbell) {
                m.doorbell->count_socket_message();
            }
            return std::move(*message);
        }
        if (m.doorbell) {
            if (auto message = m.try_take()) {
                return std::move(*message);
            }
        }
        if (m.lost && m.connections <= 0) {
            throw PeerError(m.lost_message(awaited), m.peer_role);
        }
        const auto now = Clock::now();
        if (stop_requested()) {
            if (!stop_deadline) {
                stop_deadline = now + m.options.stop_grace;
            }
            if (now >= *stop_deadline) {
                throw StopRequested("stop signal (" + std::to_string(stop_signal()) + ") while waiting for " +
                                    std::string(awaited) + " from the " + m.peer_role);
            }
        }
        if (now >= deadline) {
            std::ostringstream text;
            text << m.peer_role << " sent nothing for " << awaited << " in " << seconds(timeout) << " s"
                 << (m.ever_connected ? "" : " (it never connected)");
            throw PeerError(text.str(), m.peer_role);
        }
        if (m.idle_task) {
            m.idle_task();
        }
        // Wake at least every 200 ms so a stop flag set by another thread or a late signal is seen.
        auto wait = std::min<Clock::duration>(deadline - now, std::chrono::milliseconds(200));
        if (stop_deadline) {
            wait = std::min<Clock::duration>(wait, *stop_deadline - now);
        }
        if (m.doorbell && !m.doorbell->socket_message_due()) {
            // The next message comes through the mailbox, or over ZeroMQ with a ring after it. A peer that
            // dies rings nothing: its disconnect is seen by the monitor within one wait.
            m.doorbell->wait(bell, wait);
            continue;
        }
        zmq::pollitem_t items[] = {{m.socket.handle(), 0, ZMQ_POLLIN, 0},
                                   {m.monitor.handle(), 0, ZMQ_POLLIN, 0}};
        try {
            const int events = zmq::poll(items, 2,
                                         std::chrono::duration_cast<std::chrono::milliseconds>(wait) +
                                             std::chrono::milliseconds(1));
            if (events == 0 && m.doorbell) {
                // A whole wait for a message the peer counts but that never came: its count is wrong. Take
                // it as read, so that the mailbox's messages are not each waited for on the socket (a late
                // message is still read at the top of the loop).
                m.doorbell->forget_socket_messages();
            }
        } catch (const zmq::error_t& e) {
            if (e.num() != EINTR) {
                throw PeerError("waiting for " + std::string(awaited) + " from the " + m.peer_role + ": " +
                                    e.what(),
                                m.peer_role);
            }
        }
    }
}

void Endpoint::set_idle_task(std::function<void()> task) {
    impl_->idle_task = std::move(task);
}

void Endpoint::keep_alive(std::int64_t step) {
    Impl& m = *impl_;
    if (Clock::now() - m.last_send < m.options.heartbeat_interval) {
        return;
    }
    const std::vector<OutFrame> frames = encode(Message(MessageType::heartbeat, step, 0.0));
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const auto flags = i + 1 < frames.size() ? zmq::send_flags::sndmore | zmq::send_flags::dontwait
                                                 : zmq::send_flags::dontwait;
        const auto bytes = frames[i].bytes();
        if (!m.socket.send(zmq::const_buffer(bytes.data(), bytes.size()), flags)) {
            return; // no connection right now: the next real send reports it
        }
    }
    m.last_send = Clock::now();
}

} // namespace capsim::protocol
