// The handshake and the step loop of both sides, in one process: the participant runs serve() in a thread
// over real ZeroMQ sockets (loopback tcp); the test plays the coupler through CouplerLink.
#include "capsim/core/stop_signal.hpp"
#include "capsim/core/temporary_folder.hpp"
#include "capsim/protocol/role.hpp"
#include "capsim/protocol/session.hpp"
#include "capsim/protocol/shared_segment.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <future>
#include <new>
#include <thread>
#include <tuple>

using namespace capsim::protocol;
using namespace std::chrono_literals;

namespace {

EndpointOptions quick() {
    EndpointOptions options;
    options.receive_timeout = 3000ms;
    options.heartbeat_interval = 100ms;
    options.connection_timeout = 1000ms;
    options.stop_grace = 1500ms; // as capsim's processes: a stop signal lets the step under way finish
    return options;
}

/// A participant that doubles its input and can be told to misbehave.
class Doubler : public Participant {
public:
    Conventions conventions;
    std::int64_t reported_nodes = -1; // -1: echo the setup's node count
    std::string kernel_in_use;        // the ib_kernel ready reports; empty: none
    bool fail_at_step_2 = false;
    bool out_of_memory_at_step_1 = false;

    ParticipantIdentity identity() const override {
        return {"membrane", "doubler", "1.0", {"output"}, conventions};
    }
    Message setup(const Message& setup) override {
        Message ready(MessageType::ready);
        ready.set("node_count", reported_nodes < 0 ? setup.integer("node_count") : reported_nodes)
            .set("topology_hash", setup.text("topology_hash"));
        if (!kernel_in_use.empty()) {
            ready.set("ib_kernel", kernel_in_use);
        }
        return ready;
    }
    void step(const Message& request, Message& reply, StepContext&) override {
        if (fail_at_step_2 && request.step() == 2) {
            capsim::fail("inverted element 17 at step 2");
        }
        if (out_of_memory_at_step_1 && request.step() == 1) {
            throw std::bad_alloc();
        }
        const auto x = request.f64("positions", 2, 3);
        std::vector<double> f(x.begin(), x.end());
        for (double& v : f) {
            v *= 2.0;
        }
        reply.add_f64("forces", f, 3);
    }
    void control(const Message& request, Message& ack, StepContext& context) override {
        if (request.type() != MessageType::output) {
            Participant::control(request, ack, context); // refuses
        }
        ack.set("wrote", request.text("path"));
    }
};

Message setup_message() {
    Message setup(MessageType::setup);
    setup.set("node_count", 2).set("topology_hash", "abc123");
    return setup;
}

Message step_request(std::int64_t n) {
    Message m(MessageType::step, n, static_cast<double>(n));
    const std::vector<double> x{1, 2, 3, 4, 5, 6};
    m.add_f64("positions", x, 3);
    return m;
}

struct Session {
    CouplerLink link;
    std::future<int> participant_exit;

    explicit Session(Doubler& participant)
        : link(Endpoint::bind("tcp://127.0.0.1:*", "membrane", quick()), "membrane") {
        participant_exit =
            std::async(std::launch::async, [address = link.endpoint().address(), &participant] {
                Endpoint endpoint = Endpoint::connect(address, "coupler", quick());
                return serve(endpoint, participant);
            });
    }
    int exit_status() { return participant_exit.get(); }
};

} // namespace

TEST_CASE("handshake, steps, a control request and shutdown") {
    Doubler doubler;
    Session s(doubler);
    const auto& identity = s.link.await_hello(Conventions{});
    CHECK(identity.solver == "doubler");
    CHECK(identity.capabilities ==
          std::vector<std::string>{"output", "shared_memory", "doorbell"}); // serve() adds them
    s.link.setup(setup_message());
    for (int n = 0; n < 3; ++n) {
        const Message reply = s.link.step(step_request(n));
        CHECK(reply.f64("forces", 2, 3)[5] == 12.0);
    }
    Message output(MessageType::output, 3, 3.0);
    output.set("path", "vtk/");
    CHECK(s.link.control(output).text("wrote") == "vtk/");
    s.link.shutdown();
    CHECK(s.exit_status() == exit_shutdown);
}

TEST_CASE("a participant with other units is refused with both values, and stops too") {
    Doubler doubler;
    doubler.conventions.dx = 0.5;
    Session s(doubler);
    CHECK_THROWS_WITH(
        s.link.await_hello(Conventions{}),
        Catch::Contains("units mismatch with the membrane: the coupler expects units.dx = 1 (fine "
                        "lattice spacing), the membrane declares units.dx = 0.5"));
    CHECK(s.exit_status() == exit_failure);
}

TEST_CASE("another force convention or kernel is refused with both names") {
    Doubler doubler;
    doubler.conventions.force = "force_density_on_membrane";
    Session s(doubler);
    CHECK_THROWS_WITH(s.link.await_hello(Conventions{}),
                      Catch::Contains("expects 'nodal_force_on_fluid', the membrane declares "
                                      "'force_density_on_membrane'"));
    CHECK(s.exit_status() == exit_failure);
}

TEST_CASE("the kernel asked for must be one the participant offers, and the one ready reports") {
    Doubler doubler;
    doubler.conventions.kernel = "cosine4,peskin4"; // offered, the default first
    Conventions peskin;
    peskin.kernel = "peskin4";
    Message setup = setup_message();
    setup.set("ib_kernel", "peskin4");
    SECTION("offered and confirmed") {
        doubler.kernel_in_use = "peskin4";
        Session s(doubler);
        s.link.await_hello(peskin);
        CHECK(s.link.setup(setup).text("ib_kernel") == "peskin4");
        s.link.shutdown();
        CHECK(s.exit_status() == exit_shutdown);
    }
    SECTION("not offered") {
        Session s(doubler);
        Conventions gauss;
        gauss.kernel = "gauss";
        CHECK_THROWS_WITH(s.link.await_hello(gauss),
                          Catch::Contains("the coupler expects 'gauss', the membrane declares "
                                          "'cosine4,peskin4'"));
        CHECK(s.exit_status() == exit_failure);
    }
    SECTION("another kernel in use, or none reported by a participant that offers two") {
        doubler.kernel_in_use = GENERATE(std::string("cosine4"), std::string());
        Session s(doubler);
        s.link.await_hello(peskin);
        CHECK_THROWS_WITH(
            s.link.setup(setup),
            Catch::Contains("the coupler asked for ib_kernel = peskin4, the membrane reports "
                            "ib_kernel = " +
                            (doubler.kernel_in_use.empty() ? "(none)" : doubler.kernel_in_use)));
        CHECK(s.exit_status() == exit_failure);
    }
    SECTION("a participant with one kernel need not report it") {
        doubler.conventions.kernel = "peskin4";
        Session s(doubler);
        s.link.await_hello(peskin);
        REQUIRE_NOTHROW(s.link.setup(setup));
        s.link.shutdown();
        CHECK(s.exit_status() == exit_shutdown);
    }
}

TEST_CASE("a node count mismatch in ready is refused with both counts") {
    Doubler doubler;
    doubler.reported_nodes = 642;
    Session s(doubler);
    s.link.await_hello(Conventions{});
    CHECK_THROWS_WITH(
        s.link.setup(setup_message()),
        Catch::Contains("node count mismatch: the coupler has node_count = 2, the membrane reports "
                        "node_count = 642"));
    CHECK(s.exit_status() == exit_failure);
}

TEST_CASE("a step out of order is an error on both sides") {
    Doubler doubler;
    Session s(doubler);
    s.link.await_hello(Conventions{});
    s.link.setup(setup_message());
    s.link.step(step_request(0));
    CHECK_THROWS_WITH(s.link.step(step_request(5)),
                      Catch::Contains("membrane reported an error (out_of_order)") &&
                          Catch::Contains("step 5 requested, step 1 expected"));
    s.link.abort("test over");
    CHECK(s.exit_status() == exit_failure);
}

TEST_CASE("a participant's failure reaches the coupler as its code and text") {
    Doubler doubler;
    doubler.fail_at_step_2 = true;
    Session s(doubler);
    s.link.await_hello(Conventions{});
    s.link.setup(setup_message());
    s.link.step(step_request(0));
    s.link.step(step_request(1));
    CHECK_THROWS_WITH(s.link.step(step_request(2)),
                      Catch::Contains("membrane reported an error (step_failed) at "
                                      "step (step 2): inverted element 17 at step 2"));
    s.link.abort("membrane failed");
    CHECK(s.exit_status() == exit_failure);
}

TEST_CASE("any exception in a participant, an allocation failure too, is an error reply, not a crash") {
    Doubler doubler;
    doubler.out_of_memory_at_step_1 = true;
    Session s(doubler);
    s.link.await_hello(Conventions{});
    s.link.setup(setup_message());
    s.link.step(step_request(0));
    CHECK_THROWS_WITH(s.link.step(step_request(1)),
                      Catch::Contains("membrane reported an error (step_failed)") &&
                          Catch::Contains("std::bad_alloc"));
    s.link.abort("membrane failed");
    CHECK(s.exit_status() == exit_failure);
}

TEST_CASE("a control request the participant does not support is an error with the reason") {
    Doubler doubler;
    Session s(doubler);
    s.link.await_hello(Conventions{});
    s.link.setup(setup_message());
    Message checkpoint(MessageType::checkpoint, 0, 0.0);
    checkpoint.set("path", "checkpoint/");
    CHECK_THROWS_WITH(s.link.control(checkpoint), Catch::Contains("doubler does not support checkpoint"));
    s.link.abort("done");
    CHECK(s.exit_status() == exit_failure);
}

TEST_CASE("a participant with a stop signal says so in its replies and exits 128 + it after shutdown") {
    // The coupler then stops the run after the step, with a checkpoint (PROTOCOL.md §8). Both sides run in
    // this process and see the same stop flag; both have a grace, as capsim's processes do.
    Doubler participant;
    Session s(participant);
    s.link.await_hello(Conventions{});
    s.link.setup(setup_message());
    CHECK_FALSE(s.link.step(step_request(0)).has("stop_signal"));
    capsim::request_stop(SIGTERM);
    const Message reply = s.link.step(step_request(1)); // served within the grace
    CHECK(reply.integer("stop_signal") == SIGTERM);
    s.link.shutdown();
    const int status = s.exit_status();
    capsim::clear_stop_request();
    CHECK(status == 128 + SIGTERM);
}

TEST_CASE("the setup's fingerprint ignores its start step and work ahead, and sees any other change") {
    Message a = setup_message();
    a.set("law", "skalak").set("start_step", 0);
    const std::vector<double> nodes{0, 1, 2, 3, 4, 5};
    a.add_f64("reference_nodes", nodes, 3);
    Message b = setup_message();
    b.set("law", "skalak").set("start_step", 1200).set("work_ahead", 1);
    b.add_f64("reference_nodes", nodes, 3);
    CHECK(setup_fingerprint(a) == setup_fingerprint(b));
    CHECK(setup_fingerprint(a).size() == 16);
    Message c = setup_message();
    c.set("law", "neo-hookean").set("start_step", 0);
    c.add_f64("reference_nodes", nodes, 3);
    CHECK(setup_fingerprint(c) != setup_fingerprint(a));
    std::vector<double> moved = nodes;
    moved[4] = std::nextafter(moved[4], 10.0);
    Message d = setup_message();
    d.set("law", "skalak").set("start_step", 0);
    d.add_f64("reference_nodes", moved, 3);
    CHECK(setup_fingerprint(d) != setup_fingerprint(a));
}

TEST_CASE("an abort or a shutdown to a participant that never connected does not wait the receive timeout") {
    // The defect: the coupler refusing a process at its endpoint (a wrong CURVE key) then told the
    // participant that never came, and waited 30 s for a connection to take the message.
    EndpointOptions options = quick();
    options.receive_timeout = 10'000ms;
    CouplerLink link(Endpoint::bind("tcp://127.0.0.1:*", "membrane", options), "membrane");
    const auto start = std::chrono::steady_clock::now();
    link.abort("the run stops");
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    CHECK(waited < 2.5); // abort_wait (1 s) for the send and 1 s for the ack, not 10 s
    CouplerLink other(Endpoint::bind("tcp://127.0.0.1:*", "fluid", options), "fluid");
    const auto start2 = std::chrono::steady_clock::now();
    other.shutdown();
    CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - start2).count() < 4.5);
}

TEST_CASE("with a shared segment agreed, the step arrays go through it and the participant's setup has no "
          "trace of it") {
    const capsim::TemporaryFolder folder("capsim-test-shm");
    const auto path = std::filesystem::path(folder.path()) / "membrane.shm";
    class Recorder : public Doubler {
    public:
        std::vector<std::string> setup_keys;
        Message setup(const Message& setup) override {
            for (const auto& attribute : setup.attributes()) {
                setup_keys.push_back(attribute.first);
            }
            return Doubler::setup(setup);
        }
    } participant;
    {
        Session s(participant);
        s.link.await_hello(Conventions{});
        Message setup = setup_message();
        const std::size_t bytes = SharedSegment::size_for(1024, 2);
        setup.set(std::string(shared_memory_key), path.string())
            .set(std::string(shared_memory_bytes_key), static_cast<std::int64_t>(bytes));
        const Message ready = s.link.setup(setup);
        CHECK(ready.text(std::string(shared_memory_key)) == path.string());
        CHECK(participant.setup_keys == std::vector<std::string>{"node_count", "topology_hash"});
        CHECK(setup_fingerprint(setup) == setup_fingerprint(setup_message()));
        const auto seen = SharedSegment::open(path, bytes); // a third view of the same file
        for (int n = 0; n < 3; ++n) {
            const Message reply = s.link.step(step_request(n));
            CHECK(reply.f64("forces", 2, 3)[5] == 12.0);
            // The request's positions and the reply's forces lie in their halves, at offset 0.
            const auto* positions =
                reinterpret_cast<const double*>(seen->half(SharedDirection::to_participant).data());
            const auto* forces =
                reinterpret_cast<const double*>(seen->half(SharedDirection::to_coupler).data());
            CHECK(positions[5] == 6.0);
            CHECK(forces[5] == 12.0);
        }
        s.link.shutdown();
        CHECK(s.exit_status() == exit_shutdown);
        CHECK(std::filesystem::exists(path));
    }
    CHECK_FALSE(std::filesystem::exists(path)); // the coupler's link made it and removes it
}

namespace {

/// A field of the doorbell's mailbox at the end of `direction`'s half, at its offset in PROTOCOL.md §2.5.
template <class T>
T mailbox_field(SharedSegment& segment, SharedDirection direction, std::size_t offset) {
    const auto half = segment.half(direction);
    T value{};
    std::memcpy(&value, half.data() + half.size() - doorbell_mailbox_bytes + offset, sizeof value);
    return value;
}

} // namespace

TEST_CASE("with the doorbell agreed, steps and replies go whole through the mailboxes and ZeroMQ's messages "
          "ring too") {
    const capsim::TemporaryFolder folder("capsim-test-doorbell");
    const auto path = std::filesystem::path(folder.path()) / "membrane.shm";
    Doubler participant;
    {
        Session s(participant);
        s.link.await_hello(Conventions{});
        Message setup = setup_message();
        const std::size_t bytes = SharedSegment::size_for(1024, 2, true);
        setup.set(std::string(shared_memory_key), path.string())
            .set(std::string(shared_memory_bytes_key), static_cast<std::int64_t>(bytes))
            .set(std::string(shared_memory_doorbell_key), static_cast<std::int64_t>(doorbell_mailbox_bytes));
        const Message ready = s.link.setup(setup);
        CHECK(ready.integer(std::string(shared_memory_doorbell_key)) ==
              static_cast<std::int64_t>(doorbell_mailbox_bytes));
        CHECK(setup_fingerprint(setup) == setup_fingerprint(setup_message()));
        const auto seen = SharedSegment::open(path, bytes); // a third view of the same file
        for (int n = 0; n < 3; ++n) {
            const Message reply = s.link.step(step_request(n));
            CHECK(reply.step() == n);
            CHECK(reply.f64("forces", 2, 3)[5] == 12.0);
        }
        using Direction = SharedDirection;
        // Three steps and three replies posted, none of them over ZeroMQ; each rang its reader's bell.
        CHECK(mailbox_field<std::uint64_t>(*seen, Direction::to_participant, 16) == 3);
        CHECK(mailbox_field<std::uint64_t>(*seen, Direction::to_coupler, 16) == 3);
        CHECK(mailbox_field<std::uint64_t>(*seen, Direction::to_participant, 8) == 0);
        CHECK(mailbox_field<std::uint32_t>(*seen, Direction::to_participant, 0) == 3);
        // A control request and its ack go over ZeroMQ, and each rings as well.
        Message output(MessageType::output, 3, 3.0);
        output.set("path", "images/3");
        CHECK(s.link.control(output).text("wrote") == "images/3");
        CHECK(mailbox_field<std::uint64_t>(*seen, Direction::to_participant, 8) == 1);
        CHECK(mailbox_field<std::uint64_t>(*seen, Direction::to_coupler, 8) == 1);
        CHECK(mailbox_field<std::uint32_t>(*seen, Direction::to_coupler, 0) == 4);
        // The arrays still lie at the start of their halves, before the mailbox.
        CHECK(reinterpret_cast<const double*>(seen->half(Direction::to_coupler).data())[5] == 12.0);
        CHECK(s.link.step(step_request(3)).f64("forces", 2, 3)[0] == 2.0);
        s.link.shutdown();
        CHECK(s.exit_status() == exit_shutdown);
    }
    CHECK_FALSE(std::filesystem::exists(path));
}

TEST_CASE("a doorbell of another mailbox size, or without room for it, is refused before ready") {
    const capsim::TemporaryFolder folder("capsim-test-doorbell");
    const auto path = std::filesystem::path(folder.path()) / "membrane.shm";
    const auto [bytes, mailbox, expected] = GENERATE(
        std::make_tuple(SharedSegment::size_for(1024, 2, true), std::int64_t{4096},
                        "asks for mailboxes of 4096"),
        std::make_tuple(SharedSegment::size_for(1024, 2), static_cast<std::int64_t>(doorbell_mailbox_bytes),
                        "has no room for the doorbell's mailboxes"));
    Doubler participant;
    Session s(participant);
    s.link.await_hello(Conventions{});
    Message setup = setup_message();
    setup.set(std::string(shared_memory_key), path.string())
        .set(std::string(shared_memory_bytes_key), static_cast<std::int64_t>(bytes))
        .set(std::string(shared_memory_doorbell_key), mailbox);
    CHECK_THROWS_WITH(s.link.setup(setup), Catch::Contains(expected) && Catch::Contains("setup_failed"));
    s.link.abort("setup refused");
    CHECK(s.exit_status() == exit_failure);
}

TEST_CASE("a shared segment that cannot be made or mapped is refused with the file and the reason") {
    const capsim::TemporaryFolder folder("capsim-test-shm");
    const std::filesystem::path base(folder.path());
    CHECK_THROWS_WITH(SharedSegment::create(base / "no" / "such.shm", 256),
                      Catch::Contains("cannot create the shared segment") && Catch::Contains("such.shm") &&
                          Catch::Contains("No such file or directory"));
    CHECK_THROWS_WITH(SharedSegment::open(base / "absent.shm", 256),
                      Catch::Contains("cannot open the shared segment") && Catch::Contains("absent.shm"));
    const auto made = SharedSegment::create(base / "made.shm", 256);
    CHECK(made->half(SharedDirection::to_coupler).size() == 128);
    CHECK_THROWS_WITH(SharedSegment::open(base / "made.shm", 512),
                      Catch::Contains("has 256 bytes, the setup says 512"));
    CHECK_THROWS_WITH(SharedSegment::create(base / "odd.shm", 100),
                      Catch::Contains("a positive multiple of 128"));
}

TEST_CASE("the membrane role has the instances membrane and membrane-k and a membrane may say either") {
    CHECK(membrane_instance_name(0) == "membrane");
    CHECK(membrane_instance_name(1) == "membrane-2");
    CHECK(membrane_instance_name(11) == "membrane-12");
    for (const char* name : {"membrane", "membrane-2", "membrane-12"}) {
        CHECK(role_of_instance(name) == Role::membrane);
    }
    CHECK(role_of_instance("fluid") == Role::fluid);
    for (const char* name : {"membrane-1", "membrane-0", "membrane-02", "membrane-", "membrane-x", "fluid-2",
                             "coupler", "membrane-2a"}) {
        INFO(name);
        CHECK_FALSE(role_of_instance(name));
    }
    ParticipantIdentity membrane;
    membrane.role = "membrane";
    membrane.conventions.kernel = "none";
    Conventions expected;
    expected.kernel = "none";
    CHECK_NOTHROW(verify_identity(membrane, "membrane-2", expected));
    membrane.role = "membrane-2";
    CHECK_NOTHROW(verify_identity(membrane, "membrane-2", expected));
    CHECK_THROWS_WITH(verify_identity(membrane, "membrane-3", expected),
                      Catch::Contains("says it is a 'membrane-2', not a 'membrane'"));
    membrane.role = "fluid";
    CHECK_THROWS_WITH(verify_identity(membrane, "membrane-2", expected), Catch::Contains("not a 'membrane'"));
}
