#pragma once
// The protocol's lifecycle on both sides (PROTOCOL.md §4-§6):
//
//   participant                         coupler
//     hello(identity, conventions) ---->  checks version, role, conventions
//                                  <----  setup(parameters, arrays)
//     ready(node_count, hash)      ---->  checks what the participant understood
//     ... for each step n:         <----  step(n, t, arrays)
//     step_reply(n, t, arrays)     ---->  checks the echo of n and t
//     ... heartbeats whenever busy ---->
//                                  <----  output / checkpoint / restore   -> ack | error
//                                  <----  shutdown                        -> ack, exit 0
//                                  <----  abort(reason)                   -> ack, exit non-zero
//
// CouplerLink is the coupler's side of one participant; serve() runs a Participant's side.

#include "capsim/protocol/endpoint.hpp"
#include "capsim/protocol/ib_kernels.hpp"
#include "capsim/protocol/message.hpp"
#include "capsim/protocol/run_contract.hpp"

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace capsim::protocol {

/// The conventions in which node arrays travel (PROTOCOL.md §5): positions and velocities in units of
/// the fine lattice (dx, dt), forces as nodal forces F_n = -dW/dX_n exerted by the membrane on the fluid.
struct Conventions {
    double dx = 1.0;
    double dt = 1.0;
    double rho0 = 1.0;
    std::string force = "nodal_force_on_fluid";
    /// The immersed-boundary kernel: the one the coupler expects, or the ones a participant offers in its
    /// hello, comma-separated, its default first; "none" for roles without one.
    std::string kernel{paper_ib_kernel};
};

/// Who a participant is, as it says in its hello.
struct ParticipantIdentity {
    std::string role;                      ///< "membrane" or "fluid"
    std::string solver;                    ///< e.g. "capsim-fluid"
    std::string version;                   ///< the solver's version
    std::vector<std::string> capabilities; ///< e.g. "output", "checkpoint"
    Conventions conventions;
};

/// The capabilities a hello may list (PROTOCOL.md §5): the control requests a participant serves, and
/// "stateless": its replies depend on its setup and each request alone, so that a restart needs no state
/// of it (capsim's membrane).
inline constexpr std::string_view capability_output = "output";
inline constexpr std::string_view capability_checkpoint = "checkpoint";
inline constexpr std::string_view capability_stateless = "stateless";
/// "shared_memory": the participant can take the step arrays through a shared segment (shared_segment.hpp);
/// serve() offers it for every participant it runs.
inline constexpr std::string_view capability_shared_memory = "shared_memory";
/// "doorbell": with a shared segment, the participant can take each step whole through the segment's
/// mailboxes and a futex bell (PROTOCOL.md §2.5); serve() offers it for every participant it runs.
inline constexpr std::string_view capability_doorbell = "doorbell";
/// "capsules": a membrane that computes several capsules from one setup (PROTOCOL.md §6: capsule_sizes,
/// capsule_laws, capsule_moduli). A membrane without it would read such a setup as one capsule of capsule 0's
/// law over the whole mesh, so a run of several capsules needs a membrane that lists it.
inline constexpr std::string_view capability_capsules = "capsules";
bool has_capability(const ParticipantIdentity& identity, std::string_view capability);

/// The setup keys that agree on the shared-memory data path (PROTOCOL.md §2.4, §2.5): the segment's file, its
/// size in bytes and its doorbell. They say how the arrays travel, not what they are: setup_fingerprint and
/// the exchange recording leave them out, and serve() hands the participant its setup without them.
inline constexpr std::string_view shared_memory_key = "shared_memory";
inline constexpr std::string_view shared_memory_bytes_key = "shared_memory_bytes";
/// The setup key that agrees on the doorbell (PROTOCOL.md §2.5): the bytes of each half's mailbox, which must
/// be doorbell_mailbox_bytes.
inline constexpr std::string_view shared_memory_doorbell_key = "shared_memory_doorbell";
bool is_transport_key(std::string_view key);
/// `setup` without its transport keys.
Message without_transport_keys(const Message& setup);

/// The run's first step a setup names (`start_step`, 0 without it). A participant's setup() reads it, so
/// that a value that is not a step (not an integer, or negative) is refused before `ready`, with an error
/// reply (setup_failed) naming the key and the value. Steps travel with their time, a double equal to the
/// step: at most 2^50, well inside the integers a double holds exactly.
inline std::int64_t setup_start_step(const Message& setup) {
    constexpr std::int64_t last_step = std::int64_t{1} << 50;
    return setup.has("start_step") ? setup.integer_in("start_step", 0, last_step) : 0;
}

/// FNV-1a 64 (16 hex digits) of a setup message without its start_step and its transport keys: its attributes
/// sorted by key, then each array's name, dtype, shape and bytes. A participant's checkpoint names the setup
/// it belongs to, and a restore under another setup is refused.
std::string setup_fingerprint(const Message& setup);

Message make_hello(const ParticipantIdentity& identity);
ParticipantIdentity read_hello(const Message& hello);

/// Throws capsim::Error naming the first convention that differs, with both values; the expected kernel
/// must be one of those declared.
void verify_conventions(const Conventions& expected, const Conventions& declared,
                        const std::string& peer_role);

/// Throws capsim::Error when a participant that says it is `identity` cannot play `role` under the
/// `expected` conventions: another role, or a convention that differs (verify_conventions).
void verify_identity(const ParticipantIdentity& identity, const std::string& role,
                     const Conventions& expected);

/// Throws capsim::Error naming the first thing the participant's `ready` does not confirm of `setup`: the
/// node count and topology hash, and the ib_kernel, precision, shared segment and doorbell where the setup
/// asks for them, with both values.
void verify_ready(const Message& setup, const Message& ready, const ParticipantIdentity& identity,
                  const std::string& role);

/// The coupler's side of one participant, as the time loop sees it. CouplerLink talks to the process; a
/// layer around a link (the coupler's recording, coupler/exchange_recording.hpp) implements the same
/// interface and forwards to it.
class ParticipantLink {
public:
    virtual ~ParticipantLink() = default;
    virtual const std::string& role() const = 0;
    virtual const ParticipantIdentity& identity() const = 0;
    /// The hello as it arrived (after await_hello()).
    virtual const Message& hello() const = 0;

    /// Waits for the hello and checks role and conventions; a mismatch aborts the participant with the
    /// same message and throws it.
    virtual const ParticipantIdentity& await_hello(const Conventions& expected) = 0;
    /// Sends setup (which must carry node_count and topology_hash) and waits for ready, which must echo
    /// both, and the ib_kernel, the precision and the shared segment the setup asked for; returns ready.
    /// A setup with shared_memory creates that segment first, and the steps use it once ready confirms it.
    virtual Message setup(const Message& setup) = 0;
    /// Sends a step request and returns the participant's step_reply, checked to echo step and time.
    /// An error reply throws PeerError with the participant's code and text.
    Message step(const Message& request) {
        begin_step(request);
        return finish_step(request);
    }
    /// The two halves of step(), so that several participants compute one step at once (the membrane
    /// participants of several capsules, docs/architecture.md): the request is sent, and later its reply is
    /// awaited and checked with the same request.
    virtual void begin_step(const Message& request) = 0;
    virtual Message finish_step(const Message& request) = 0;
    /// Sends a control request (output, checkpoint, restore) and waits for its ack.
    virtual Message control(const Message& request) = 0;
    /// Tells the endpoint that the coupler is alive at `step` (heartbeats, Endpoint::keep_alive).
    virtual void keep_alive(std::int64_t step) = 0;
    /// Asks the participant to finish; waits up to 2 s for its ack. Never throws. After shutdown() or
    /// abort(), both do nothing.
    virtual void shutdown() noexcept = 0;
    /// Tells the participant to stop now with `reason`; waits up to 1 s for its ack (the sockets have
    /// linger 0: the wait is what makes sure the reason is delivered). Never throws.
    virtual void abort(const std::string& reason) noexcept = 0;
};

/// The coupler's connection to one participant process.
class CouplerLink final : public ParticipantLink {
public:
    CouplerLink(Endpoint endpoint, std::string role);

    const std::string& role() const override { return role_; }
    const ParticipantIdentity& identity() const override { return identity_; }
    const Message& hello() const override { return hello_; }
    Endpoint& endpoint() { return endpoint_; }

    const ParticipantIdentity& await_hello(const Conventions& expected) override;
    Message setup(const Message& setup) override;
    void begin_step(const Message& request) override { endpoint_.send(request); }
    Message finish_step(const Message& request) override;
    Message control(const Message& request) override;
    void keep_alive(std::int64_t step) override { endpoint_.keep_alive(step); }
    void shutdown() noexcept override;
    void abort(const std::string& reason) noexcept override;

private:
    Message await_reply(const Message& request, MessageType expected);
    /// Aborts the participant with `reason` and throws PeerError blaming it.
    [[noreturn]] void refuse(const std::string& reason);

    Endpoint endpoint_;
    std::string role_;
    ParticipantIdentity identity_;
    Message hello_;
    bool ended_ = false;
};

/// What a solver process implements to take part; serve() calls it.
class Participant {
public:
    virtual ~Participant() = default;
    virtual ParticipantIdentity identity() const = 0;
    /// Builds the solver from setup; returns the ready message (serve() adds node_count/topology_hash
    /// checks only through what this returns).
    virtual Message setup(const Message& setup) = 0;
    /// Computes one step; `reply` is a step_reply with the request's step and time, to be filled.
    virtual void step(const Message& request, Message& reply, StepContext& context) = 0;
    /// Control requests; the default refuses them (the coupler then stops with the reason).
    virtual void control(const Message& request, Message& ack, StepContext& context);
};

/// Exit statuses of serve(). exit_coupler_failed tells the launcher that the participant stopped because
/// its coupler failed (gone, silent past the deadline, unreadable), so that it names the coupler.
inline constexpr int exit_shutdown = run_contract::exit_done;
inline constexpr int exit_failure = run_contract::exit_failure;
inline constexpr int exit_coupler_failed = run_contract::exit_coupler_failed;

/// Runs the participant's side of the protocol on `endpoint` until shutdown (returns 0), abort, a lost
/// coupler (returns exit_coupler_failed), an error (returns exit_failure after reporting), or a stop signal
/// (returns 128 + signal).
/// Messages for the log go to std::cerr.
int serve(Endpoint& endpoint, Participant& participant);

} // namespace capsim::protocol
