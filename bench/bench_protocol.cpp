// Round-trip cost of one coupling exchange over the real transports: a forked echo participant answers
// step requests carrying N x 3 positions and N x 3 forces with N x 3 velocities, as the fluid does.
// Prints the median round trip per node count and transport beside a bare ZeroMQ ping-pong of the same
// bytes between two processes (the floor set by the transport and the scheduler), and the budget the
// coupler needs: the two exchanges of a coupling step under 15% of the step (docs/performance.md).
#include "bare_zeromq.hpp"
#include "bench_util.hpp"

#include "capsim/core/process.hpp"
#include "capsim/protocol/session.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

using namespace capsim::protocol;

namespace {

using capsim::bench::median;

class Echo final : public Participant {
public:
    ParticipantIdentity identity() const override { return {"fluid", "echo", "1", {}, Conventions{}}; }
    Message setup(const Message& setup) override {
        nodes_ = static_cast<std::size_t>(setup.integer("node_count"));
        Message ready(MessageType::ready);
        ready.set("node_count", static_cast<std::int64_t>(nodes_))
            .set("topology_hash", setup.text("topology_hash"));
        return ready;
    }
    void step(const Message& request, Message& reply, StepContext&) override {
        reply.add_f64("velocities", request.f64("positions", nodes_, 3), 3);
    }

private:
    std::size_t nodes_ = 0;
};

const char* self = nullptr;

/// The echo participant runs in a new process image (ZeroMQ contexts do not survive fork()).
double round_trip(const std::string& address, std::size_t nodes) {
    CouplerLink link(Endpoint::bind(address, "fluid"), "fluid");
    const pid_t child = fork();
    if (child == 0) {
        execl(self, self, "--echo", link.endpoint().address().c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    link.await_hello(Conventions{});
    Message setup(MessageType::setup);
    setup.set("node_count", static_cast<std::int64_t>(nodes)).set("topology_hash", "0");
    link.setup(setup);
    const std::vector<double> x(3 * nodes, 1.0);
    std::vector<double> times;
    for (int n = 0; n < 2000; ++n) {
        Message request(MessageType::step, n, n);
        request.add_f64("positions", x, 3).add_f64("forces", x, 3);
        const auto start = std::chrono::steady_clock::now();
        (void)link.step(request);
        times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    link.shutdown();
    waitpid(child, nullptr, 0);
    return median(times);
}

} // namespace

int main(int argc, char** argv) {
    capsim::bench::goals().take_flag(argc, argv);
    self = argv[0];
    capsim::keep_freed_memory(); // as the capsim executables do
    if (argc == 3 && std::string(argv[1]) == "--echo") {
        Echo echo;
        Endpoint endpoint = Endpoint::connect(argv[2], "coupler");
        return serve(endpoint, echo);
    }
    if (argc == 3 && std::string(argv[1]) == "--bare-echo") {
        return capsim::bench::bare_echo(argv[2]);
    }
    char dir[] = "/tmp/capsim-bench-XXXXXX";
    const std::string folder = mkdtemp(dir);
    std::printf("coupling round trip (request: positions + forces, reply: velocities), median of 2000\n");
    std::fflush(stdout);
    double default_case_ipc = 0.0; // the round trip of the default case's 2562 nodes
    for (std::size_t nodes : {642u, 2562u, 4098u}) {
        const double ipc = round_trip("ipc://" + folder + "/bench.sock", nodes);
        const double tcp = round_trip("tcp://127.0.0.1:*", nodes);
        const double bare =
            median(capsim::bench::bare_round_trips(self, "ipc://" + folder + "/bare.sock", nodes, 2001));
        std::printf("  N = %5zu  ipc %6.1f us  tcp %6.1f us  bare ZeroMQ ipc %6.1f us  capsim/bare %.2f\n",
                    nodes, ipc * 1e6, tcp * 1e6, bare * 1e6, ipc / bare);
        default_case_ipc = nodes == 2562u ? ipc : default_case_ipc;
    }
    std::printf(
        "goal: a step's two round trips under 15%% of the step (the default case, 2562 nodes, takes about\n"
        "5.5 ms a step here: under 0.4 ms each); capsim/bare near 1 means the protocol adds little to the\n"
        "transport itself: %s (ipc, 2562 nodes, %.3f ms)\n",
        capsim::bench::goals().verdict(default_case_ipc < 0.4e-3), default_case_ipc * 1e3);
    std::filesystem::remove_all(folder);
    return capsim::bench::goals().finish();
}
