#include "capsim/protocol/endpoint.hpp"

#include "capsim/core/stop_signal.hpp"
#include "capsim/protocol/codec.hpp"

#include <zmq.hpp>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <optional>
#include <sstream>
#include <sys/un.h>

namespace capsim::protocol {

namespace {

using Clock = std::chrono::steady_clock;

// One context per process, deliberately never destroyed: zmq_ctx_term() blocks while any socket is open,
// and a process that exits from an error path must never hang on it.
zmq::context_t& process_context() {
    static auto* context = new zmq::context_t(1);
    return *context;
}

std::string monitor_address() {
    static std::atomic<int> counter{0};
    return "inproc://capsim-monitor-" + std::to_string(counter++);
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
        const std::string monitor_at = monitor_address();
        const int events = ZMQ_EVENT_ACCEPTED | ZMQ_EVENT_CONNECTED | ZMQ_EVENT_DISCONNECTED;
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
    ~Impl() { zmq_socket_monitor(socket.handle(), nullptr, 0); }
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
            } else if (id == ZMQ_EVENT_DISCONNECTED) {
                --connections;
                lost = true;
            }
        }
        if (binds && connections > 1) {
            throw PeerError("a second process connected to the " + peer_role + " endpoint " + address +
                            "; only one " + peer_role + " may take part");
        }
    }

    std::string lost_message(std::string_view awaited) const {
        return peer_role + " disconnected while waiting for " + std::string(awaited) +
               " (its process exited, was killed, or stopped answering)";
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
        std::vector<FrameView> views;
        views.reserve(parts.size());
        for (const auto& p : parts) {
            views.emplace_back(static_cast<const std::byte*>(p.data()), p.size());
        }
        try {
            return decode(views);
        } catch (const capsim::Error& e) {
            throw PeerError(peer_role + " sent a message this program cannot read: " + e.what());
        }
    }

    std::string address;
    std::string peer_role;
    EndpointOptions options;
    std::function<void()> idle_task; // run while receive() waits (set_idle_task)
    bool binds;
    zmq::socket_t socket;
    zmq::socket_t monitor;
    int connections = 0;
    bool ever_connected = false;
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
const EndpointOptions& Endpoint::options() const {
    return impl_->options;
}

void Endpoint::send(const Message& message) {
    Impl& m = *impl_;
    m.drain_monitor();
    if (m.lost && m.connections <= 0) {
        throw PeerError("cannot send " + message.describe() + " to the " + m.peer_role + ": " +
                        m.lost_message("it"));
    }
    const std::vector<Frame> frames = encode(message);
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const auto flags = i + 1 < frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::none;
        std::optional<std::size_t> sent;
        for (bool interrupted = true; interrupted;) {
            interrupted = false;
            try {
                sent = m.socket.send(zmq::const_buffer(frames[i].data(), frames[i].size()), flags);
            } catch (const zmq::error_t& e) {
                if (e.num() != EINTR) {
                    throw PeerError("cannot send " + message.describe() + " to the " + m.peer_role + ": " +
                                    e.what());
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
                            std::to_string(seconds(m.options.receive_timeout)) + " s: no connection");
        }
    }
    m.last_send = Clock::now();
}

Message Endpoint::receive(std::string_view awaited) {
    return receive(awaited, impl_->options.receive_timeout);
}

Message Endpoint::receive(std::string_view awaited, std::chrono::milliseconds timeout) {
    Impl& m = *impl_;
    auto deadline = Clock::now() + timeout;
    std::optional<Clock::time_point> stop_deadline; // set when this call first sees a stop signal
    while (true) {
        m.drain_monitor();
        if (auto message = m.try_read()) {
            if (message->type() == MessageType::heartbeat) {
                deadline = Clock::now() + timeout;
                continue;
            }
            return std::move(*message);
        }
        if (m.lost && m.connections <= 0) {
            throw PeerError(m.lost_message(awaited));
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
            throw PeerError(text.str());
        }
        if (m.idle_task) {
            m.idle_task();
        }
        // Wake at least every 200 ms so a stop flag set by another thread or a late signal is seen.
        auto wait = std::min<Clock::duration>(deadline - now, std::chrono::milliseconds(200));
        if (stop_deadline) {
            wait = std::min<Clock::duration>(wait, *stop_deadline - now);
        }
        zmq::pollitem_t items[] = {{m.socket.handle(), 0, ZMQ_POLLIN, 0},
                                   {m.monitor.handle(), 0, ZMQ_POLLIN, 0}};
        try {
            zmq::poll(items, 2,
                      std::chrono::duration_cast<std::chrono::milliseconds>(wait) +
                          std::chrono::milliseconds(1));
        } catch (const zmq::error_t& e) {
            if (e.num() != EINTR) {
                throw PeerError("waiting for " + std::string(awaited) + " from the " + m.peer_role + ": " +
                                e.what());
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
    const std::vector<Frame> frames = encode(Message(MessageType::heartbeat, step, 0.0));
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const auto flags = i + 1 < frames.size() ? zmq::send_flags::sndmore | zmq::send_flags::dontwait
                                                 : zmq::send_flags::dontwait;
        if (!m.socket.send(zmq::const_buffer(frames[i].data(), frames[i].size()), flags)) {
            return; // no connection right now: the next real send reports it
        }
    }
    m.last_send = Clock::now();
}

} // namespace capsim::protocol
