#include "capsim/protocol/session.hpp"

#include "message_fields.hpp"
#include "session_support.hpp"

#include "capsim/core/fingerprint.hpp"
#include "capsim/core/stop_signal.hpp"
#include "capsim/protocol/population_precisions.hpp"
#include "capsim/protocol/role.hpp"
#include "capsim/protocol/setup_messages.hpp"
#include "capsim/protocol/shared_segment.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <new>
#include <optional>
#include <sstream>

namespace capsim::protocol {

namespace {

constexpr std::chrono::milliseconds shutdown_wait{2'000};
// The coupler waits this long for the ack of an abort: sockets have linger 0, so a message still queued
// when the coupler exits would be lost, and the participant would not learn why the run stopped.
constexpr std::chrono::milliseconds abort_wait{1'000};
// The stop grace while a checkpoint is written: past any real checkpoint (the receive deadline bounds it).
constexpr std::chrono::milliseconds checkpoint_stop_grace{std::chrono::hours(24)};
bool same_number(double a, double b) {
    return std::abs(a - b) <= 1e-12 * std::max(std::abs(a), std::abs(b));
}

/// Setup keys that say how the fluid's work is done, not what it computes (the same bits either way): the
/// fluid's rank grid (a checkpoint of one grid restarts on another: fluid_ranks/rank_team.hpp) and whether it
/// works ahead. The fingerprint leaves them out, so that a checkpoint restarts with either changed.
bool says_how_work_is_done(std::string_view key) {
    return key == setup_key::rank_grid || key == setup_key::work_ahead;
}

} // namespace

bool has_capability(const ParticipantIdentity& identity, std::string_view capability) {
    return std::find(identity.capabilities.begin(), identity.capabilities.end(), capability) !=
           identity.capabilities.end();
}

bool is_transport_key(std::string_view key) {
    return key == shared_memory_key || key == shared_memory_bytes_key || key == shared_memory_doorbell_key;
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
        if (key != "start_step" && !says_how_work_is_done(key) && !is_transport_key(key)) {
            hash.add(key).add("=").add(value).add("\n");
        }
    }
    for (const Array& a : setup.arrays()) {
        if (says_how_work_is_done(a.name())) {
            continue;
        }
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
        .set("capabilities", detail::join_list(identity.capabilities))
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
    identity.capabilities = detail::split_list(hello.has("capabilities") ? hello.text("capabilities") : "");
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
    const std::vector<std::string> offered = detail::split_list(declared.kernel);
    CAPSIM_VERIFY(std::find(offered.begin(), offered.end(), expected.kernel) != offered.end(),
                  "immersed-boundary kernel mismatch with the " << peer_role << ": the coupler expects '"
                                                                << expected.kernel << "', the " << peer_role
                                                                << " declares '" << declared.kernel << "'");
}

void verify_identity(const ParticipantIdentity& identity, const std::string& role,
                     const Conventions& expected) {
    // At the endpoint of a membrane instance ("membrane-2") a membrane may say the role it plays or the
    // instance's name: a participant learns which capsules it computes from its setup alone (PROTOCOL.md §6).
    const bool plays = identity.role == role ||
                       (role_named(identity.role) && role_named(identity.role) == role_of_instance(role));
    CAPSIM_VERIFY(plays, "the process at the " << role << " endpoint says it is a '" << identity.role
                                               << "', not a '" << std::string(role.substr(0, role.find('-')))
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
    // So must the storage precision asked for: a fluid that leaves it out of ready stores double (all a
    // fluid without the option has). A setup without it leaves the choice to the fluid, whose ready must
    // still name a precision the protocol knows.
    verify_echo(setup, ready, role, std::string(setup_key::precision), "population precision",
                std::string(default_population_precision));
    ParticipantReady::read_precision(ready);
    // And the shared segment: the steps use it only when the participant has mapped it.
    verify_echo(setup, ready, role, std::string(shared_memory_key), "shared-memory data path", "(none)");
    verify_echo(setup, ready, role, std::string(shared_memory_doorbell_key), "shared-memory doorbell",
                "(none)");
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
        segment =
            SharedSegment::create(setup.text(shared_memory_key), detail::requested_segment_bytes(setup));
    }
    endpoint_.send(setup);
    Message ready = await_reply(setup, MessageType::ready);
    if (segment) { // before the checks: a participant that shared it hears its refusal ring
        endpoint_.share(std::move(segment), setup.has(shared_memory_doorbell_key));
    }
    try {
        verify_ready(setup, ready, identity_, role_);
    } catch (const capsim::Error& e) {
        refuse(e.what()); // a ready that does not confirm the setup: the participant's fault
    }
    return ready;
}

void CouplerLink::refuse(const std::string& reason) {
    abort(reason);
    throw PeerError(reason, role_);
}

Message CouplerLink::finish_step(const Message& request) {
    return await_reply(request, MessageType::step_reply);
}

Message CouplerLink::control(const Message& request) {
    endpoint_.send(request);
    if (request.type() != MessageType::checkpoint) {
        return await_reply(request, MessageType::ack);
    }
    // A checkpoint once asked for is waited for in full, also after a stop signal: it is what the stop
    // keeps, and a big state on a slow disk takes longer than the stop's grace (PROTOCOL.md §8). The
    // receive deadline, which the participant's heartbeats restart, still bounds it.
    const std::chrono::milliseconds grace = endpoint_.options().stop_grace;
    endpoint_.set_stop_grace(checkpoint_stop_grace);
    try {
        Message ack = await_reply(request, MessageType::ack);
        endpoint_.set_stop_grace(grace);
        return ack;
    } catch (...) {
        endpoint_.set_stop_grace(grace);
        throw;
    }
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
    if (!endpoint_.ever_connected()) {
        return; // nobody to tell: waiting for a connection would only delay the stop (PROTOCOL.md §8)
    }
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
    if (!endpoint_.ever_connected()) {
        return; // as for shutdown: a participant that never connected cannot read why
    }
    try {
        Message request(MessageType::abort);
        request.set("reason", reason);
        endpoint_.send(request, abort_wait);
        (void)endpoint_.receive("its ack of abort", abort_wait);
    } catch (...) { // best effort: the peer may be gone
    }
}

} // namespace capsim::protocol
