#include "doorbell.hpp"
#include "session_support.hpp"

#include "capsim/core/stop_signal.hpp"
#include "capsim/protocol/session.hpp"
#include "capsim/protocol/shared_segment.hpp"

#include <iostream>
#include <new>
#include <optional>

namespace capsim::protocol {

using detail::error_message;
using detail::last_ack_wait;
using detail::requested_segment_bytes;
using detail::verify_doorbell_room;

// ---- participant side -----------------------------------------------------------------------------------

void Participant::control(const Message& request, Message& /*ack*/, StepContext& /*context*/) {
    fail(identity().solver + " does not support " + to_string(request.type()));
}

namespace {

/// Acknowledges an abort (so that the coupler may exit) and reports its reason; returns exit_failure.
int acknowledge_abort(Endpoint& endpoint, const Message& abort, const std::string& role) {
    std::cerr << role << ": the coupler aborted the run: "
              << (abort.has("reason") ? abort.text("reason") : "(no reason)") << '\n';
    try {
        endpoint.send(Message(MessageType::ack, abort.step(), abort.time()));
        endpoint.await_peer_gone(last_ack_wait);
    } catch (const capsim::Error&) { // the coupler may be gone already
    }
    return exit_failure;
}

/// After an error reply the participant waits for the coupler's abort (or shutdown), then exits.
int wait_for_end(Endpoint& endpoint, const std::string& role) {
    try {
        while (true) {
            const Message m = endpoint.receive("the coupler's abort after an error");
            if (m.type() == MessageType::abort) {
                return acknowledge_abort(endpoint, m, role);
            }
            if (m.type() == MessageType::shutdown) {
                endpoint.send(Message(MessageType::ack, m.step(), m.time()));
                endpoint.await_peer_gone(last_ack_wait);
                return exit_failure;
            }
        }
    } catch (const capsim::Error& e) {
        std::cerr << role << ": " << e.what() << '\n';
    }
    return exit_failure;
}

} // namespace

namespace {

/// One participant served on one endpoint: the handshake, then the requests until the end.
class Server {
public:
    Server(Endpoint& endpoint, Participant& participant, std::string role)
        : endpoint_(endpoint)
        , participant_(participant)
        , role_(std::move(role)) {}

    /// Sends the hello, builds the participant from the setup and answers ready; returns the exit status
    /// when the handshake ended the run, else nothing (expected_step_ is then the setup's start step).
    std::optional<int> handshake(const ParticipantIdentity& identity);
    /// Answers the requests until shutdown, abort or an error; returns the exit status.
    int serve_requests();

private:
    /// Runs the participant's work for `request`; an exception of its own (a capsim::Error, or any other
    /// std::exception such as std::bad_alloc) is logged and answered with an error reply of `code` (false
    /// returned). A lost coupler (PeerError) is not the participant's failure: it ends serve().
    template <class Work>
    bool attempt(const Message& request, const char* code, const Work& work);
    bool answer_step(const Message& request);
    bool answer_control(const Message& request);

    Endpoint& endpoint_;
    Participant& participant_;
    std::string role_;
    std::int64_t expected_step_ = 0;
};

template <class Work>
bool Server::attempt(const Message& request, const char* code, const Work& work) {
    std::string text;
    try {
        work();
        return true;
    } catch (const PeerError&) {
        throw;
    } catch (const capsim::Error& e) {
        text = e.what();
    } catch (const std::bad_alloc&) { // the most common of the unexpected ones, said in words
        text =
            "out of memory (std::bad_alloc): the " + role_ +
            " could not allocate what the request needs; lower the resolution or run it on a host with more "
            "memory";
    } catch (const std::exception& e) { // std::length_error, ...: still an answer
        text = std::string("unexpected failure: ") + e.what();
    }
    std::cerr << role_ << ": " << request.describe() << " failed: " << text << '\n';
    endpoint_.send(error_message(request, code, text));
    return false;
}

std::optional<int> Server::handshake(const ParticipantIdentity& identity) {
    endpoint_.send(make_hello(identity));
    const Message setup = endpoint_.receive("the setup");
    if (setup.type() == MessageType::abort) {
        return acknowledge_abort(endpoint_, setup, role_);
    }
    if (setup.type() != MessageType::setup) {
        endpoint_.send(error_message(setup, "protocol", "expected setup, got " + setup.describe()));
        return wait_for_end(endpoint_, role_);
    }
    Message ready;
    std::shared_ptr<SharedSegment> segment;
    if (!attempt(setup, "setup_failed", [&] {
            // Read first: a start_step that is no step is refused before ready, for every participant.
            expected_step_ = setup_start_step(setup);
            ready = participant_.setup(without_transport_keys(setup));
            if (setup.has(shared_memory_key)) {
                segment = SharedSegment::open(setup.text(shared_memory_key), requested_segment_bytes(setup));
                ready.set(std::string(shared_memory_key), setup.text(shared_memory_key));
                if (setup.has(shared_memory_doorbell_key)) {
                    const std::int64_t mailbox = setup.integer(shared_memory_doorbell_key);
                    CAPSIM_VERIFY(mailbox == static_cast<std::int64_t>(doorbell_mailbox_bytes),
                                  "the setup's " << shared_memory_doorbell_key << " asks for mailboxes of "
                                                 << mailbox << " bytes; this participant's are "
                                                 << doorbell_mailbox_bytes << " (PROTOCOL.md §2.5)");
                    verify_doorbell_room(segment->size());
                    ready.set(std::string(shared_memory_doorbell_key), mailbox);
                }
            }
        })) {
        return wait_for_end(endpoint_, role_);
    }
    endpoint_.send(ready);
    if (segment) {
        endpoint_.share(std::move(segment), setup.has(shared_memory_doorbell_key));
    }
    return std::nullopt;
}

bool Server::answer_step(const Message& request) {
    if (request.step() != expected_step_) {
        endpoint_.send(error_message(request, "out_of_order",
                                     "step " + std::to_string(request.step()) + " requested, step " +
                                         std::to_string(expected_step_) + " expected"));
        return false;
    }
    Message reply(MessageType::step_reply, request.step(), request.time());
    if (!attempt(request, "step_failed", [&] { participant_.step(request, reply, endpoint_); })) {
        return false;
    }
    if (stop_requested()) { // the coupler stops after this step, with a checkpoint (§8)
        reply.set("stop_signal", stop_signal());
    }
    endpoint_.send(reply);
    ++expected_step_;
    return true;
}

bool Server::answer_control(const Message& request) {
    Message ack(MessageType::ack, request.step(), request.time());
    if (!attempt(request, "control_failed", [&] { participant_.control(request, ack, endpoint_); })) {
        return false;
    }
    endpoint_.send(ack);
    if (request.type() == MessageType::restore) {
        expected_step_ = request.step();
    }
    return true;
}

int Server::serve_requests() {
    while (true) {
        const Message request = endpoint_.receive("the next request");
        switch (request.type()) {
        case MessageType::step:
            if (!answer_step(request)) {
                return wait_for_end(endpoint_, role_);
            }
            break;
        case MessageType::output:
        case MessageType::checkpoint:
        case MessageType::restore:
            if (!answer_control(request)) {
                return wait_for_end(endpoint_, role_);
            }
            break;
        case MessageType::shutdown:
            endpoint_.send(Message(MessageType::ack, request.step(), request.time()));
            endpoint_.await_peer_gone(last_ack_wait);
            return stop_requested() ? 128 + stop_signal() : exit_shutdown;
        case MessageType::abort:
            return acknowledge_abort(endpoint_, request, role_);
        default:
            endpoint_.send(error_message(request, "protocol", "unexpected " + request.describe()));
            return wait_for_end(endpoint_, role_);
        }
    }
}

} // namespace

int serve(Endpoint& endpoint, Participant& participant) {
    ParticipantIdentity identity = participant.identity();
    for (const std::string_view served : {capability_shared_memory, capability_doorbell}) { // for every one
        if (!has_capability(identity, served)) {
            identity.capabilities.emplace_back(served);
        }
    }
    const std::string role = identity.role;
    Server server(endpoint, participant, role);
    try {
        if (const auto ended = server.handshake(identity)) {
            return *ended;
        }
        return server.serve_requests();
    } catch (const StopRequested& e) {
        std::cerr << role << ": " << e.what() << '\n';
        return 128 + stop_signal();
    } catch (const PeerError& e) { // the coupler went away, fell silent or sent what cannot be read
        std::cerr << role << ": " << e.what() << '\n';
        return e.peer().empty() ? exit_failure : exit_coupler_failed;
    } catch (const capsim::Error& e) {
        std::cerr << role << ": " << e.what() << '\n';
        return exit_failure;
    }
}

} // namespace capsim::protocol
