// The doorbell of the shared segment (PROTOCOL.md §2.5) through two real endpoints on loopback tcp: a
// reader asleep on its bell still sees what does not ring, every step wakes it, a step too big for the
// mailbox and a peer's wrong count, and malformed mailboxes refused.
#include "endpoint_test_support.hpp"

#include "capsim/core/stop_signal.hpp"
#include "capsim/core/temporary_folder.hpp"
#include "capsim/protocol/endpoint.hpp"
#include "capsim/protocol/shared_segment.hpp"

#include <catch2/catch.hpp>

#include <csignal>
#include <cstring>
#include <filesystem>
#include <future>
#include <memory>
#include <string>
#include <thread>

using namespace capsim::protocol;
using namespace capsim::protocol::testing;
using namespace std::chrono_literals;

TEST_CASE("an end asleep on its doorbell still sees heartbeats, ZeroMQ's messages, its peer going away and "
          "a stop") {
    // With the doorbell (PROTOCOL.md §2.5) a receive sleeps on a futex, not on the sockets: what does not
    // ring (a heartbeat, a disconnect, a stop flag) must still reach it within one of its waits.
    const capsim::TemporaryFolder dir("capsim-test-");
    const auto path = std::filesystem::path(dir.path()) / "fluid.shm";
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
    const capsim::TemporaryFolder dir{"capsim-test-"};
    const std::filesystem::path path = std::filesystem::path(dir.path()) / "fluid.shm";
    std::size_t bytes = SharedSegment::size_for(1024, 2, true);
    Endpoint coupler = Endpoint::bind("tcp://127.0.0.1:*", "fluid", quick(3000ms));
    Endpoint fluid = Endpoint::connect(coupler.address(), "coupler", quick(3000ms));
    std::shared_ptr<SharedSegment> seen;

    RungPair() {
        fluid.send(Message(MessageType::hello));
        (void)coupler.receive("its hello");
        coupler.share(SharedSegment::create(path, bytes), true);
        fluid.share(SharedSegment::open(path, bytes), true);
        seen = SharedSegment::open(path, bytes);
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
