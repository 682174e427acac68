// Hermetic transport tests (after cppzmq's own): loopback tcp with a wildcard port read back, and ipc in a
// private temporary folder. Peers that must act while the test waits run in a thread with their own socket.
#include "endpoint_test_support.hpp"

#include "capsim/core/stop_signal.hpp"
#include "capsim/core/temporary_folder.hpp"
#include "capsim/protocol/codec.hpp"
#include "capsim/protocol/endpoint.hpp"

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
using namespace capsim::protocol::testing;
using namespace std::chrono_literals;

TEST_CASE("messages cross loopback tcp (wildcard port read back) and ipc both ways") {
    const capsim::TemporaryFolder dir("capsim-test-");
    const std::string transport = GENERATE(as<std::string>{}, "tcp", "ipc");
    const std::string address =
        transport == "tcp" ? std::string("tcp://127.0.0.1:*")
                           : "ipc://" + (std::filesystem::path(dir.path()) / "membrane.sock").string();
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
    const capsim::TemporaryFolder dir("capsim-test-");
    const std::string transport = GENERATE(as<std::string>{}, "tcp", "ipc");
    const std::string address = transport == "tcp"
                                    ? std::string("tcp://127.0.0.1:*")
                                    : "ipc://" + (std::filesystem::path(dir.path()) / "fluid.sock").string();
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
    const capsim::TemporaryFolder dir("capsim-test-");
    int delivered = 0;
    for (int t = 0; t < trials; ++t) {
        std::string name = "p"; // appended: GCC 12 reports a false -Wrestrict for "p" + ... + ".sock"
        name.append(std::to_string(t)).append(".sock");
        const std::string address = "ipc://" + (std::filesystem::path(dir.path()) / name).string();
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
