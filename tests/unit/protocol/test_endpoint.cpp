// Hermetic transport tests (after cppzmq's own): loopback tcp with a wildcard port read back, and ipc in a
// private temporary folder. Peers that must act while the test waits run in a thread with their own socket.
#include "capsim/core/stop_signal.hpp"
#include "capsim/protocol/codec.hpp"
#include "capsim/protocol/endpoint.hpp"
#include "capsim/protocol/shared_segment.hpp"

#include <catch2/catch.hpp>
#include <zmq.hpp>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <iostream>
#include <limits>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

using namespace capsim::protocol;
using namespace std::chrono_literals;

namespace {

struct TempDir {
    std::filesystem::path path;
    TempDir() {
        char pattern[] = "/tmp/capsim-test-XXXXXX";
        path = mkdtemp(pattern);
    }
    ~TempDir() { std::filesystem::remove_all(path); }
};

EndpointOptions quick(std::chrono::milliseconds timeout) {
    EndpointOptions options;
    options.receive_timeout = timeout;
    options.heartbeat_interval = 100ms;
    options.connection_timeout = 1000ms;
    return options;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Message positions_message(std::int64_t step) {
    Message m(MessageType::step, step, static_cast<double>(step));
    const std::vector<double> x{0.0, 1.0, 2.0};
    m.add_f64("positions", x, 3);
    return m;
}

} // namespace

TEST_CASE("messages cross loopback tcp (wildcard port read back) and ipc both ways") {
    TempDir dir;
    const std::string transport = GENERATE(as<std::string>{}, "tcp", "ipc");
    const std::string address = transport == "tcp" ? std::string("tcp://127.0.0.1:*")
                                                   : "ipc://" + (dir.path / "membrane.sock").string();
    Endpoint coupler = Endpoint::bind(address, "membrane", quick(5000ms));
    if (address.rfind("tcp", 0) == 0) {
        CHECK(coupler.address().find('*') == std::string::npos);
    }
    Endpoint membrane = Endpoint::connect(coupler.address(), "coupler", quick(5000ms));
    membrane.send(Message(MessageType::hello));
    CHECK(coupler.receive("its hello").type() == MessageType::hello);
    coupler.send(positions_message(7));
    const Message got = membrane.receive("step 7");
    CHECK(got.step() == 7);
    CHECK(got.f64("positions", 1, 3)[2] == 2.0);
}

TEST_CASE("an array lent to ZeroMQ outlives its message and is given back once sent") {
    // The array's storage poisons its values (NaN, from the end back) when it is let go. 32 MiB take
    // milliseconds to cross a socket: were the values let go when the message is gone, right after
    // send(), the end of what arrives would be NaN.
    TempDir dir;
    const std::string transport = GENERATE(as<std::string>{}, "tcp", "ipc");
    const std::string address =
        transport == "tcp" ? std::string("tcp://127.0.0.1:*") : "ipc://" + (dir.path / "fluid.sock").string();
    Endpoint coupler = Endpoint::bind(address, "fluid", quick(5000ms));
    Endpoint fluid = Endpoint::connect(coupler.address(), "coupler", quick(5000ms));
    fluid.send(Message(MessageType::hello));
    (void)coupler.receive("its hello");
    constexpr std::size_t count = std::size_t{1} << 22;
    std::weak_ptr<const void> lent;
    {
        std::shared_ptr<std::vector<double>> x(new std::vector<double>(count), [](std::vector<double>* v) {
            std::fill(v->rbegin(), v->rend(), std::numeric_limits<double>::quiet_NaN());
            delete v;
        });
        for (std::size_t i = 0; i < count; ++i) {
            (*x)[i] = 0.25 * static_cast<double>(i);
        }
        Message request(MessageType::step, 3, 3.0);
        request.add(Array("positions", Dtype::float64, x, std::as_bytes(std::span(*x)), count / 4, 4));
        lent = x;
        coupler.send(request);
    } // the message is gone; its array lives on while ZeroMQ sends it
    const Message got = fluid.receive("step 3");
    const auto values = got.f64("positions", count / 4, 4);
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < count; ++i) {
        wrong += values[i] != 0.25 * static_cast<double>(i) ? 1 : 0;
    }
    CHECK(wrong == 0);
    const auto deadline = std::chrono::steady_clock::now() + 2s;
    while (!lent.expired() && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(1ms);
    }
    CHECK(lent.expired()); // ZeroMQ gave the lent values back once they were sent
}

TEST_CASE("a silent peer is named, with what was awaited, after the deadline") {
    Endpoint coupler = Endpoint::bind("tcp://127.0.0.1:*", "membrane", quick(300ms));
    Endpoint membrane = Endpoint::connect(coupler.address(), "coupler", quick(300ms));
    membrane.send(Message(MessageType::hello));
    (void)coupler.receive("its hello");
    const auto start = std::chrono::steady_clock::now();
    CHECK_THROWS_WITH(coupler.receive("step 1234"),
                      Catch::Contains("membrane sent nothing for step 1234 in 0.3 s"));
    const double waited = seconds_since(start);
    CHECK(waited >= 0.29);
    CHECK(waited < 2.0); // the deadline, plus scheduling slack on a loaded 2-core machine
}

TEST_CASE("a peer that never connected is reported as such") {
    Endpoint coupler = Endpoint::bind("tcp://127.0.0.1:*", "fluid", quick(200ms));
    CHECK_THROWS_WITH(coupler.receive("its hello"),
                      Catch::Contains("fluid sent nothing for its hello in 0.2 s "
                                      "(it never connected)"));
}

TEST_CASE("heartbeats from a busy peer extend the deadline") {
    Endpoint coupler = Endpoint::bind("tcp://127.0.0.1:*", "fluid", quick(300ms));
    auto busy = std::async(std::launch::async, [address = coupler.address()] {
        Endpoint fluid = Endpoint::connect(address, "coupler", quick(300ms));
        const auto start = std::chrono::steady_clock::now();
        while (seconds_since(start) < 1.0) { // three deadlines long
            fluid.keep_alive(5);
            std::this_thread::sleep_for(20ms);
        }
        fluid.send(Message(MessageType::step_reply, 5, 5.0));
        std::this_thread::sleep_for(200ms);
    });
    const Message reply = coupler.receive("step 5");
    busy.get(); // rethrows what the peer thread threw
    CHECK(reply.type() == MessageType::step_reply);
}

TEST_CASE("a peer whose process goes away is detected at once, not at the deadline") {
    Endpoint coupler = Endpoint::bind("tcp://127.0.0.1:*", "membrane", quick(20'000ms));
    {
        Endpoint membrane = Endpoint::connect(coupler.address(), "coupler", quick(20'000ms));
        membrane.send(Message(MessageType::hello));
        (void)coupler.receive("its hello");
    } // the membrane's socket closes, as when its process dies
    const auto start = std::chrono::steady_clock::now();
    CHECK_THROWS_WITH(coupler.receive("step 3"),
                      Catch::Contains("membrane disconnected while waiting for step 3"));
    CHECK(seconds_since(start) < 3.0); // far below the 20 s deadline
    CHECK_THROWS_WITH(coupler.send(positions_message(3)), Catch::Contains("cannot send step (step 3)"));
}

TEST_CASE("the coupler's disconnect is seen by a waiting participant") {
    auto coupler = std::make_unique<Endpoint>(Endpoint::bind("tcp://127.0.0.1:*", "fluid", quick(20'000ms)));
    Endpoint fluid = Endpoint::connect(coupler->address(), "coupler", quick(20'000ms));
    fluid.send(Message(MessageType::hello));
    (void)coupler->receive("its hello");
    coupler.reset();
    CHECK_THROWS_WITH(fluid.receive("the next request"), Catch::Contains("coupler disconnected"));
}

TEST_CASE("a second process connecting to a participant's endpoint is refused") {
    Endpoint coupler = Endpoint::bind("tcp://127.0.0.1:*", "membrane", quick(2000ms));
    Endpoint first = Endpoint::connect(coupler.address(), "coupler", quick(2000ms));
    Endpoint second = Endpoint::connect(coupler.address(), "coupler", quick(2000ms));
    first.send(Message(MessageType::hello));
    second.send(Message(MessageType::hello));
    std::this_thread::sleep_for(200ms);
    CHECK_THROWS_WITH(
        [&] {
            for (int i = 0; i < 3; ++i) {
                (void)coupler.receive("its hello");
            }
        }(),
        Catch::Contains("a second process connected to the membrane endpoint"));
}

TEST_CASE("an oversized message is refused by the transport") {
    EndpointOptions small = quick(3000ms);
    small.max_message_bytes = 1000;
    Endpoint coupler = Endpoint::bind("tcp://127.0.0.1:*", "fluid", small);
    Endpoint fluid = Endpoint::connect(coupler.address(), "coupler", quick(3000ms));
    fluid.send(Message(MessageType::hello));
    (void)coupler.receive("its hello");
    Message big(MessageType::step_reply, 0, 0.0);
    big.add_f64("velocities", std::vector<double>(3000, 1.0), 3);
    fluid.send(big);
    CHECK_THROWS_WITH(coupler.receive("step 0"), Catch::Contains("fluid disconnected"));
}

TEST_CASE("a raw ZeroMQ peer of another protocol version is refused with both versions") {
    Endpoint coupler = Endpoint::bind("tcp://127.0.0.1:*", "membrane", quick(3000ms));
    zmq::context_t context;
    zmq::socket_t raw(context, zmq::socket_type::dealer);
    raw.set(zmq::sockopt::linger, 0);
    raw.connect(coupler.address());
    auto frames = encode(Message(MessageType::hello));
    const std::uint16_t version = 2;
    std::memcpy(frames[0].written.data() + 4, &version, sizeof version);
    raw.send(zmq::buffer(frames[0].written), zmq::send_flags::sndmore);
    raw.send(zmq::buffer(frames[1].written), zmq::send_flags::none);
    CHECK_THROWS_WITH(coupler.receive("its hello"),
                      Catch::Contains("membrane sent a message this program cannot read") &&
                          Catch::Contains("version 2, this program speaks version 1"));
}

TEST_CASE("an ipc path longer than the system allows is refused before binding") {
    const std::string address = "ipc:///tmp/" + std::string(200, 'x') + ".sock";
    CHECK_THROWS_WITH(Endpoint::bind(address, "fluid"), Catch::Contains("the system allows at most 107"));
    CHECK_THROWS_WITH(Endpoint::bind("udp://127.0.0.1:5", "fluid"),
                      Catch::Contains("must start with ipc:// or tcp://"));
}

TEST_CASE("a stop request ends a wait at once") {
    Endpoint coupler = Endpoint::bind("tcp://127.0.0.1:*", "fluid", quick(10'000ms));
    capsim::request_stop(SIGINT);
    const auto start = std::chrono::steady_clock::now();
    CHECK_THROWS_AS(coupler.receive("its hello"), StopRequested);
    capsim::clear_stop_request();
    CHECK(seconds_since(start) < 1.0);
}

TEST_CASE("after a stop request an endpoint with a grace still takes what arrives within it, then stops") {
    // A Ctrl-C reaches every process at once; the coupler finishes its step and checkpoints, so the
    // participants answer on for their grace (PROTOCOL.md §8).
    EndpointOptions options = quick(10'000ms);
    options.stop_grace = 600ms;
    Endpoint coupler = Endpoint::bind("tcp://127.0.0.1:*", "fluid", options);
    Endpoint fluid = Endpoint::connect(coupler.address(), "coupler", options);
    capsim::request_stop(SIGINT);
    auto late = std::async(std::launch::async, [&] {
        std::this_thread::sleep_for(200ms);
        fluid.send(Message(MessageType::hello));
    });
    CHECK(coupler.receive("its hello").type() == MessageType::hello); // within the grace
    late.get();
    const auto start = std::chrono::steady_clock::now();
    CHECK_THROWS_AS(coupler.receive("step 1"), StopRequested); // nothing more: stops after the grace
    const double waited = seconds_since(start);
    capsim::clear_stop_request();
    CHECK(waited > 0.5);
    CHECK(waited < 1.5);
}

TEST_CASE("an end asleep on its doorbell still sees heartbeats, ZeroMQ's messages, its peer going away and "
          "a stop") {
    // With the doorbell (PROTOCOL.md §2.5) a receive sleeps on a futex, not on the sockets: what does not
    // ring (a heartbeat, a disconnect, a stop flag) must still reach it within one of its waits.
    TempDir dir;
    const auto path = dir.path / "fluid.shm";
    const std::size_t bytes = SharedSegment::size_for(1024, 2, true);
    Endpoint coupler = Endpoint::bind("tcp://127.0.0.1:*", "fluid", quick(3000ms));
    auto fluid = std::make_unique<Endpoint>(Endpoint::connect(coupler.address(), "coupler", quick(3000ms)));
    fluid->send(Message(MessageType::hello));
    (void)coupler.receive("its hello");
    coupler.share(SharedSegment::create(path, bytes), true);
    // A step and its reply through the mailboxes; a message over ZeroMQ after them. The coupler may post
    // its first step before the participant has called share() (it sends its ready first): that step is
    // still the participant's to read.
    coupler.send(positions_message(7));
    fluid->share(SharedSegment::open(path, bytes), true);
    const Message step = fluid->receive("step 7");
    CHECK(step.f64("positions", 1, 3)[2] == 2.0);
    Message reply(MessageType::step_reply, 7, 7.0);
    reply.add_f64("velocities", std::vector<double>{4.0, 5.0, 6.0}, 3);
    fluid->send(reply);
    CHECK(coupler.receive("step 7").f64("velocities", 1, 3)[1] == 5.0);
    fluid->send(Message(MessageType::ack, 7, 7.0));
    CHECK(coupler.receive("the ack").type() == MessageType::ack);

    // Heartbeats ring nothing, yet keep a busy peer alive past three deadlines of 0.4 s.
    auto busy = std::async(std::launch::async, [&] {
        const auto start = std::chrono::steady_clock::now();
        while (seconds_since(start) < 1.2) {
            fluid->keep_alive(8);
            std::this_thread::sleep_for(20ms);
        }
        fluid->send(Message(MessageType::step_reply, 8, 8.0));
    });
    CHECK(coupler.receive("step 8", 400ms).step() == 8);
    busy.get();

    // A stop flag set by another thread is seen within a wait.
    auto stopper = std::async(std::launch::async, [] {
        std::this_thread::sleep_for(100ms);
        capsim::request_stop(SIGTERM);
    });
    auto start = std::chrono::steady_clock::now();
    CHECK_THROWS_AS(coupler.receive("step 9"), StopRequested);
    stopper.get();
    capsim::clear_stop_request();
    CHECK(seconds_since(start) < 2.0); // before the 3 s deadline, with a loaded machine's slack

    // The peer's socket closes, as when its process dies: named at once, not at the deadline.
    fluid.reset();
    start = std::chrono::steady_clock::now();
    CHECK_THROWS_WITH(coupler.receive("step 9"),
                      Catch::Contains("fluid disconnected while waiting for step 9"));
    CHECK(seconds_since(start) < 2.0);
}

namespace {

/// Two ends of a doorbell (PROTOCOL.md §2.5) on loopback tcp, and a third view of their segment.
struct RungPair {
    TempDir dir;
    std::size_t bytes = SharedSegment::size_for(1024, 2, true);
    Endpoint coupler = Endpoint::bind("tcp://127.0.0.1:*", "fluid", quick(3000ms));
    Endpoint fluid = Endpoint::connect(coupler.address(), "coupler", quick(3000ms));
    std::shared_ptr<SharedSegment> seen;

    RungPair() {
        fluid.send(Message(MessageType::hello));
        (void)coupler.receive("its hello");
        coupler.share(SharedSegment::create(dir.path / "fluid.shm", bytes), true);
        fluid.share(SharedSegment::open(dir.path / "fluid.shm", bytes), true);
        seen = SharedSegment::open(dir.path / "fluid.shm", bytes);
    }
    /// The mailbox of the coupler's half, where its steps are posted.
    std::byte* steps_mailbox() {
        const auto half = seen->half(SharedDirection::to_participant);
        return half.data() + half.size() - doorbell_mailbox_bytes;
    }
    template <class T>
    T field(std::size_t offset) {
        T value{};
        std::memcpy(&value, steps_mailbox() + offset, sizeof value);
        return value;
    }
    template <class T>
    void set(std::size_t offset, T value) {
        std::memcpy(steps_mailbox() + offset, &value, sizeof value);
    }
    /// Steps n .. n + count - 1 and their replies, the fluid answering from a thread of its own and the
    /// coupler posting each step 1 ms after the last reply, so that the fluid is asleep on its bell when it
    /// comes; the seconds they took.
    double round_trips(std::int64_t n, int count) {
        auto answering = std::async(std::launch::async, [&] {
            for (std::int64_t k = n; k < n + count; ++k) {
                const Message step = fluid.receive("a step");
                fluid.send(Message(MessageType::step_reply, step.step(), step.time()));
            }
        });
        const auto start = std::chrono::steady_clock::now();
        std::int64_t last = -1;
        for (std::int64_t k = n; k < n + count; ++k) {
            std::this_thread::sleep_for(1ms);
            coupler.send(positions_message(k));
            last = coupler.receive("a reply").step();
        }
        const double seconds = seconds_since(start);
        answering.get();
        CHECK(last == n + count - 1);
        return seconds;
    }
};

} // namespace

TEST_CASE("a doorbell wakes its reader for every step: no round trip waits out a 200 ms wait") {
    RungPair pair;
    // Each end sleeps on its bell between messages; a lost wake-up would cost the 200 ms of a wait, 20 s
    // over these 100 round trips. 2 s is the slack of a loaded 2-core machine (1.1 ms each quiet: the 1 ms
    // pause and the passing).
    CHECK(pair.round_trips(0, 100) < 2.0);
    CHECK(pair.field<std::uint64_t>(16) == 100); // all posted, none over ZeroMQ
    CHECK(pair.field<std::uint64_t>(8) == 0);
}

TEST_CASE("a step too big for the mailbox goes over ZeroMQ, and a peer's wrong count costs one wait only") {
    RungPair pair;
    Message big = positions_message(0);
    big.set("note", std::string(doorbell_mailbox_bytes, 'x')); // its attributes alone overfill the mailbox
    pair.coupler.send(big);
    CHECK(pair.fluid.receive("step 0").text("note").size() == doorbell_mailbox_bytes);
    CHECK(pair.field<std::uint64_t>(16) == 0);
    CHECK(pair.field<std::uint64_t>(8) == 1);
    pair.fluid.send(Message(MessageType::step_reply, 0, 0.0));
    (void)pair.coupler.receive("step 0");
    // The coupler's count says 5 ZeroMQ messages more than it sent: the fluid waits for one on the socket
    // once (200 ms), then no more; waiting on the socket for each step would take 4 s.
    pair.set<std::uint64_t>(8, 6);
    CHECK(pair.round_trips(1, 20) < 1.5);
}

TEST_CASE("a mailbox that counts two posts at once or holds a malformed record is refused, named") {
    RungPair pair;
    const auto [what, corrupt] =
        GENERATE(table<std::string, int>({{"2 messages posted", 0}, {"67 frames", 1}}));
    pair.coupler.send(positions_message(0));
    if (corrupt == 0) {
        pair.set<std::uint64_t>(16, 2);
    } else {
        pair.set<std::uint32_t>(64, 67);
    }
    CHECK_THROWS_WITH(pair.fluid.receive("step 0"),
                      Catch::Contains("coupler posted a message this program cannot read") &&
                          Catch::Contains(what));
}

TEST_CASE("tcp with CURVE takes the participant's key and refuses any other, naming where it came from") {
    const CurveKeyPair server = make_curve_key_pair();
    const CurveKeyPair participant = make_curve_key_pair();
    EndpointOptions coupler_options = quick(3000ms);
    coupler_options.curve = CurveSettings{server, participant.public_key};
    Endpoint coupler = Endpoint::bind("tcp://127.0.0.1:*", "membrane", coupler_options);
    SECTION("the participant's key") {
        EndpointOptions options = quick(3000ms);
        options.curve = CurveSettings{participant, server.public_key};
        Endpoint membrane = Endpoint::connect(coupler.address(), "coupler", options);
        membrane.send(Message(MessageType::hello));
        CHECK(coupler.receive("its hello").type() == MessageType::hello);
    }
    SECTION("another key") {
        EndpointOptions options = quick(3000ms);
        options.curve = CurveSettings{make_curve_key_pair(), server.public_key};
        Endpoint intruder = Endpoint::connect(coupler.address(), "coupler", options);
        try {
            intruder.send(Message(MessageType::hello));
        } catch (const PeerError&) { // the refused handshake may reach the intruder first
        }
        CHECK_THROWS_WITH(coupler.receive("its hello"),
                          Catch::Contains("a process that is not the membrane") &&
                              Catch::Contains("offered the CURVE key") &&
                              Catch::Contains("its CURVE key is not the expected one"));
    }
    SECTION("no key at all") {
        Endpoint intruder = Endpoint::connect(coupler.address(), "coupler", quick(3000ms));
        try {
            intruder.send(Message(MessageType::hello));
        } catch (const PeerError&) {
        }
        CHECK_THROWS_WITH(coupler.receive("its hello"),
                          Catch::Contains("a process that is not the membrane"));
    }
}

namespace {

/// The participant of the test below, in a process of its own: this test binary run with the hidden test
/// case "[.ack-child]" and the address in CAPSIM_TEST_ACK_ADDRESS. It answers the shutdown with an ack and
/// exits at once with _Exit (as a process whose main returns: ZeroMQ's I/O thread dies with it), after
/// waiting for the coupler to hang up when CAPSIM_TEST_ACK_WAIT is 1.
int run_ack_child(const std::string& address, bool wait) {
    const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
    setenv("CAPSIM_TEST_ACK_ADDRESS", address.c_str(), 1); // before fork: the child only execs
    setenv("CAPSIM_TEST_ACK_WAIT", wait ? "1" : "0", 1);
    const pid_t pid = fork();
    if (pid == 0) {
        execl(self.c_str(), self.c_str(), "[.ack-child]", static_cast<char*>(nullptr));
        std::_Exit(127);
    }
    return pid;
}

/// Of `trials` participant processes that each send an ack and then exit, how many acks the coupler reads.
int acks_delivered(int trials, bool wait) {
    TempDir dir;
    int delivered = 0;
    for (int t = 0; t < trials; ++t) {
        std::string name = "p"; // appended: GCC 12 reports a false -Wrestrict for "p" + ... + ".sock"
        name.append(std::to_string(t)).append(".sock");
        const std::string address = "ipc://" + (dir.path / name).string();
        auto coupler = std::make_unique<Endpoint>(Endpoint::bind(address, "membrane", quick(5000ms)));
        const int pid = run_ack_child(address, wait);
        (void)coupler->receive("its hello");
        coupler->send(Message(MessageType::shutdown));
        try {
            delivered += coupler->receive("its ack", 1000ms).type() == MessageType::ack ? 1 : 0;
        } catch (const PeerError&) { // lost: the process exited with the ack still in its queue
        }
        coupler.reset(); // the coupler hangs up after reading the ack, as at its exit
        int status = 0;
        waitpid(pid, &status, 0);
    }
    return delivered;
}

} // namespace

TEST_CASE("ack child", "[.ack-child]") {
    const char* address = std::getenv("CAPSIM_TEST_ACK_ADDRESS");
    REQUIRE(address != nullptr);
    Endpoint endpoint = Endpoint::connect(address, "coupler", quick(5000ms));
    endpoint.send(Message(MessageType::hello));
    (void)endpoint.receive("the shutdown");
    endpoint.send(Message(MessageType::ack));
    if (std::string(std::getenv("CAPSIM_TEST_ACK_WAIT")) == "1") {
        endpoint.await_peer_gone(500ms);
    }
    std::_Exit(0);
}

TEST_CASE("a participant's last ack is never lost when it waits for the coupler to hang up") {
    // Exiting right after the send loses most acks (16 of 100 arrived on the 2-core machine, 2026-12-18): the
    // defect reproduced. Waiting for the coupler to hang up (serve() does, 0.5 s at
    // most) must deliver every one.
    const int trials = 60;
    const int without = acks_delivered(trials, false);
    const int with = acks_delivered(trials, true);
    std::cout << "acks delivered of " << trials << ": " << without << " exiting at once, " << with
              << " waiting for the hang-up\n";
    CHECK(with == trials);
}
