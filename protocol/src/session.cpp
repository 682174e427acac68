#include "capsim/protocol/session.hpp"

#include "capsim/core/fingerprint.hpp"
#include "capsim/core/stop_signal.hpp"
#include "capsim/protocol/population_precisions.hpp"
#include "capsim/protocol/setup_messages.hpp"
#include "capsim/protocol/shared_segment.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <new>
#include <sstream>

namespace capsim::protocol {

namespace {

constexpr std::chrono::milliseconds shutdown_wait{2'000};
// The coupler waits this long for the ack of an abort: sockets have linger 0, so a message still queued
// when the coupler exits would be lost, and the participant would not learn why the run stopped.
constexpr std::chrono::milliseconds abort_wait{1'000};
// A participant waits at most this long, after its last ack, for the coupler to hang up
// (Endpoint::await_peer_gone): the ack leaves in microseconds, and the coupler closes at its exit, usually
// within a few hundred milliseconds of reading it; a coupler that stays longer costs its participants this.
constexpr std::chrono::milliseconds last_ack_wait{500};

std::string join(const std::vector<std::string>& items) {
    std::string out;
    for (const auto& item : items) {
        out += (out.empty() ? "" : ",") + item;
    }
    return out;
}

std::vector<std::string> split(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream stream(text);
    for (std::string item; std::getline(stream, item, ',');) {
        if (!item.empty()) {
            out.push_back(item);
        }
    }
    return out;
}

bool same_number(double a, double b) {
    return std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b));
}

/// The size of the shared segment a setup asks for (shared_memory_bytes), range-checked.
std::size_t requested_segment_bytes(const Message& setup) {
    return static_cast<std::size_t>(setup.integer_in(shared_memory_bytes_key, 128, std::int64_t{1} << 40));
}

Message error_message(const Message& about, const std::string& code, const std::string& text) {
    Message reply(MessageType::error, about.step(), about.time());
    reply.set("code", code).set("text", text);
    return reply;
}

} // namespace

bool has_capability(const ParticipantIdentity& identity, std::string_view capability) {
    return std::find(identity.capabilities.begin(), identity.capabilities.end(), capability) !=
           identity.capabilities.end();
}

bool is_transport_key(std::string_view key) {
    return key == shared_memory_key || key == shared_memory_bytes_key;
}

Message without_transport_keys(const Message& setup) {
    Message stripped(setup.type(), setup.step(), setup.time());
    for (const auto& [key, value] : setup.attributes()) {
        if (!is_transport_key(key)) {
            stripped.set(key, value);
        }
    }
    for (const Array& a : setup.arrays()) {
        stripped.add(a);
    }
    return stripped;
}

std::string setup_fingerprint(const Message& setup) {
    auto attributes = setup.attributes();
    std::sort(attributes.begin(), attributes.end());
    Fingerprint hash;
    for (const auto& [key, value] : attributes) {
        if (key != "start_step" && !is_transport_key(key)) {
            hash.add(key).add("=").add(value).add("\n");
        }
    }
    for (const Array& a : setup.arrays()) {
        hash.add(a.name())
            .add_int32(static_cast<std::int32_t>(a.dtype()))
            .add_int32(static_cast<std::int32_t>(a.rows()))
            .add_int32(static_cast<std::int32_t>(a.cols()))
            .add(a.bytes());
    }
    return hash.hex();
}

Message make_hello(const ParticipantIdentity& identity) {
    Message hello(MessageType::hello);
    hello.set("role", identity.role)
        .set("solver", identity.solver)
        .set("solver_version", identity.version)
        .set("capabilities", join(identity.capabilities))
        .set("units.dx", identity.conventions.dx)
        .set("units.dt", identity.conventions.dt)
        .set("units.rho0", identity.conventions.rho0)
        .set("force_convention", identity.conventions.force)
        .set("ib_kernel", identity.conventions.kernel);
    return hello;
}

ParticipantIdentity read_hello(const Message& hello) {
    CAPSIM_VERIFY(hello.type() == MessageType::hello, "expected a hello, got " << hello.describe());
    ParticipantIdentity identity;
    identity.role = hello.text("role");
    identity.solver = hello.text("solver");
    identity.version = hello.text("solver_version");
    identity.capabilities = split(hello.has("capabilities") ? hello.text("capabilities") : "");
    identity.conventions.dx = hello.number("units.dx");
    identity.conventions.dt = hello.number("units.dt");
    identity.conventions.rho0 = hello.number("units.rho0");
    identity.conventions.force = hello.text("force_convention");
    identity.conventions.kernel = hello.text("ib_kernel");
    return identity;
}

void verify_conventions(const Conventions& expected, const Conventions& declared,
                        const std::string& peer_role) {
    const auto number = [&](const char* name, const char* meaning, double want, double got) {
        CAPSIM_VERIFY(same_number(want, got), "units mismatch with the "
                                                  << peer_role << ": the coupler expects " << name << " = "
                                                  << want << " (" << meaning << "), the " << peer_role
                                                  << " declares " << name << " = " << got);
    };
    number("units.dx", "fine lattice spacing", expected.dx, declared.dx);
    number("units.dt", "fine time step", expected.dt, declared.dt);
    number("units.rho0", "reference density", expected.rho0, declared.rho0);
    CAPSIM_VERIFY(expected.force == declared.force, "force convention mismatch with the "
                                                        << peer_role << ": the coupler expects '"
                                                        << expected.force << "', the " << peer_role
                                                        << " declares '" << declared.force << "'");
    const std::vector<std::string> offered = split(declared.kernel);
    CAPSIM_VERIFY(std::find(offered.begin(), offered.end(), expected.kernel) != offered.end(),
                  "immersed-boundary kernel mismatch with the " << peer_role << ": the coupler expects '"
                                                                << expected.kernel << "', the " << peer_role
                                                                << " declares '" << declared.kernel << "'");
}

void verify_identity(const ParticipantIdentity& identity, const std::string& role,
                     const Conventions& expected) {
    CAPSIM_VERIFY(identity.role == role, "the process at the " << role << " endpoint says it is a '"
                                                               << identity.role << "', not a '" << role
                                                               << "'");
    verify_conventions(expected, identity.conventions, role);
}

namespace {

/// When the setup asks for `key`, the ready must report the same value (`absent`: what a ready without the
/// key reports).
void verify_echo(const Message& setup, const Message& ready, const std::string& role, const std::string& key,
                 const std::string& what, const std::string& absent) {
    if (!setup.has(key)) {
        return;
    }
    const std::string& asked = setup.text(key);
    const std::string& in_use = ready.has(key) ? ready.text(key) : absent;
    CAPSIM_VERIFY(in_use == asked, what << " mismatch: the coupler asked for " << key << " = " << asked
                                        << ", the " << role << " reports " << key << " = " << in_use);
}

} // namespace

void verify_ready(const Message& setup, const Message& ready, const ParticipantIdentity& identity,
                  const std::string& role) {
    for (const std::string_view key : {setup_key::node_count, setup_key::topology_hash}) {
        const std::string& ours = setup.text(key);
        const std::string theirs = ready.has(key) ? ready.text(key) : std::string("(none)");
        const std::string what = key == setup_key::node_count ? "node count" : "mesh topology hash";
        CAPSIM_VERIFY(ours == theirs, what << " mismatch: the coupler has " << key << " = " << ours
                                           << ", the " << role << " reports " << key << " = " << theirs);
    }
    // The kernel asked for must be the kernel in use: the ready echoes it. A participant that offers one
    // kernel only (its hello says which) may leave the echo out.
    const bool only_kernel =
        setup.has(setup_key::ib_kernel) && identity.conventions.kernel == setup.text(setup_key::ib_kernel);
    verify_echo(setup, ready, role, std::string(setup_key::ib_kernel), "immersed-boundary kernel",
                only_kernel ? identity.conventions.kernel : std::string("(none)"));
    // So must the storage precision asked for: a fluid that leaves it out of ready stores double (the
    // default, and all a fluid without the option has).
    verify_echo(setup, ready, role, std::string(setup_key::precision), "population precision",
                std::string(default_population_precision));
    // And the shared segment: the steps use it only when the participant has mapped it.
    verify_echo(setup, ready, role, std::string(shared_memory_key), "shared-memory data path", "(none)");
}

// ---- coupler side ---------------------------------------------------------------------------------------

CouplerLink::CouplerLink(Endpoint endpoint, std::string role)
    : endpoint_(std::move(endpoint))
    , role_(std::move(role)) {}

const ParticipantIdentity& CouplerLink::await_hello(const Conventions& expected) {
    hello_ = endpoint_.receive("its hello");
    try {
        identity_ = read_hello(hello_);
        verify_identity(identity_, role_, expected);
    } catch (const capsim::Error& e) {
        refuse(e.what()); // a hello that does not fit the case: the participant's fault
    }
    return identity_;
}

Message CouplerLink::setup(const Message& setup) {
    CAPSIM_VERIFY(setup.type() == MessageType::setup, "CouplerLink::setup needs a setup message");
    std::shared_ptr<SharedSegment> segment;
    if (setup.has(shared_memory_key)) { // made before the participant is told to map it
        segment = SharedSegment::create(setup.text(shared_memory_key), requested_segment_bytes(setup));
    }
    endpoint_.send(setup);
    Message ready = await_reply(setup, MessageType::ready);
    try {
        verify_ready(setup, ready, identity_, role_);
    } catch (const capsim::Error& e) {
        refuse(e.what()); // a ready that does not confirm the setup: the participant's fault
    }
    if (segment) {
        endpoint_.share(std::move(segment));
    }
    return ready;
}

void CouplerLink::refuse(const std::string& reason) {
    abort(reason);
    throw PeerError(reason, role_);
}

Message CouplerLink::step(const Message& request) {
    endpoint_.send(request);
    return await_reply(request, MessageType::step_reply);
}

Message CouplerLink::control(const Message& request) {
    endpoint_.send(request);
    return await_reply(request, MessageType::ack);
}

Message CouplerLink::await_reply(const Message& request, MessageType expected) {
    const std::string awaited = request.type() == MessageType::step ? "step " + std::to_string(request.step())
                                                                    : "its reply to " + request.describe();
    Message reply = endpoint_.receive(awaited);
    if (reply.type() == MessageType::error) {
        const std::string code = reply.has("code") ? reply.text("code") : "unknown";
        const std::string text = reply.has("text") ? reply.text("text") : "(no text)";
        throw PeerError(role_ + " reported an error (" + code + ") at " + request.describe() + ": " + text,
                        role_);
    }
    if (reply.type() != expected) {
        throw PeerError(role_ + " answered " + request.describe() + " with " + reply.describe() +
                            ", expected " + to_string(expected),
                        role_);
    }
    if (reply.step() != request.step() || reply.time() != request.time()) {
        std::ostringstream text;
        text.precision(17);
        text << role_ << " answered out of order: its " << to_string(reply.type()) << " is for step "
             << reply.step() << " (time " << reply.time() << "), the request was step " << request.step()
             << " (time " << request.time() << ")";
        throw PeerError(text.str(), role_);
    }
    return reply;
}

void CouplerLink::shutdown() noexcept {
    if (ended_) {
        return;
    }
    ended_ = true;
    try {
        const Message request(MessageType::shutdown);
        endpoint_.send(request, shutdown_wait);
        (void)endpoint_.receive("its ack of shutdown", shutdown_wait);
    } catch (...) { // a participant that is already gone needs no shutdown
    }
}

void CouplerLink::abort(const std::string& reason) noexcept {
    if (ended_) {
        return;
    }
    ended_ = true;
    try {
        Message request(MessageType::abort);
        request.set("reason", reason);
        endpoint_.send(request, abort_wait);
        (void)endpoint_.receive("its ack of abort", abort_wait);
    } catch (...) { // best effort: the peer may be gone
    }
}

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

int serve(Endpoint& endpoint, Participant& participant) {
    ParticipantIdentity identity = participant.identity();
    if (!has_capability(identity, capability_shared_memory)) { // served here, for every participant
        identity.capabilities.emplace_back(capability_shared_memory);
    }
    const std::string& role = identity.role;
    // Runs the participant's work for `request`; an exception of its own (a capsim::Error, or any other
    // std::exception such as std::bad_alloc) is logged and answered with an error reply of `code` (false
    // returned). A lost coupler (PeerError) is not the participant's
    // failure: it ends serve() below.
    const auto attempt = [&](const Message& request, const char* code, const auto& work) {
        try {
            work();
            return true;
        } catch (const PeerError&) {
            throw;
        } catch (const capsim::Error& e) {
            std::cerr << role << ": " << request.describe() << " failed: " << e.what() << '\n';
            endpoint.send(error_message(request, code, e.what()));
            return false;
        } catch (const std::bad_alloc&) { // the most common of the unexpected ones, said in words
            const std::string text = "out of memory (std::bad_alloc): the " + role +
                                     " could not allocate what the request needs; lower the resolution or "
                                     "run it on a host with more memory";
            std::cerr << role << ": " << request.describe() << " failed: " << text << '\n';
            endpoint.send(error_message(request, code, text));
            return false;
        } catch (const std::exception& e) { // std::length_error, ...: still an answer
            const std::string text = std::string("unexpected failure: ") + e.what();
            std::cerr << role << ": " << request.describe() << " failed: " << text << '\n';
            endpoint.send(error_message(request, code, text));
            return false;
        }
    };
    try {
        endpoint.send(make_hello(identity));
        const Message setup = endpoint.receive("the setup");
        if (setup.type() == MessageType::abort) {
            return acknowledge_abort(endpoint, setup, role);
        }
        if (setup.type() != MessageType::setup) {
            endpoint.send(error_message(setup, "protocol", "expected setup, got " + setup.describe()));
            return wait_for_end(endpoint, role);
        }
        Message ready;
        std::shared_ptr<SharedSegment> segment;
        if (!attempt(setup, "setup_failed", [&] {
                ready = participant.setup(without_transport_keys(setup));
                if (setup.has(shared_memory_key)) {
                    segment =
                        SharedSegment::open(setup.text(shared_memory_key), requested_segment_bytes(setup));
                    ready.set(std::string(shared_memory_key), setup.text(shared_memory_key));
                }
            })) {
            return wait_for_end(endpoint, role);
        }
        endpoint.send(ready);
        if (segment) {
            endpoint.share(std::move(segment));
        }
        std::int64_t expected_step = setup.has("start_step") ? setup.integer("start_step") : 0;
        while (true) {
            const Message request = endpoint.receive("the next request");
            switch (request.type()) {
            case MessageType::step: {
                if (request.step() != expected_step) {
                    endpoint.send(error_message(request, "out_of_order",
                                                "step " + std::to_string(request.step()) +
                                                    " requested, step " + std::to_string(expected_step) +
                                                    " expected"));
                    return wait_for_end(endpoint, role);
                }
                Message reply(MessageType::step_reply, request.step(), request.time());
                if (!attempt(request, "step_failed", [&] { participant.step(request, reply, endpoint); })) {
                    return wait_for_end(endpoint, role);
                }
                if (stop_requested()) { // the coupler stops after this step, with a checkpoint (§8)
                    reply.set("stop_signal", stop_signal());
                }
                endpoint.send(reply);
                ++expected_step;
                break;
            }
            case MessageType::output:
            case MessageType::checkpoint:
            case MessageType::restore: {
                Message ack(MessageType::ack, request.step(), request.time());
                if (!attempt(request, "control_failed",
                             [&] { participant.control(request, ack, endpoint); })) {
                    return wait_for_end(endpoint, role);
                }
                endpoint.send(ack);
                if (request.type() == MessageType::restore) {
                    expected_step = request.step();
                }
                break;
            }
            case MessageType::shutdown:
                endpoint.send(Message(MessageType::ack, request.step(), request.time()));
                endpoint.await_peer_gone(last_ack_wait);
                return stop_requested() ? 128 + stop_signal() : exit_shutdown;
            case MessageType::abort:
                return acknowledge_abort(endpoint, request, role);
            default:
                endpoint.send(error_message(request, "protocol", "unexpected " + request.describe()));
                return wait_for_end(endpoint, role);
            }
        }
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
