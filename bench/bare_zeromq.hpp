#pragma once
// The floor of one coupling exchange: a bare ZeroMQ ping-pong between two processes of the bytes a step
// carries, one frame out (positions and forces, 2 N x 3 doubles) and one back (velocities, N x 3), with no
// protocol around it. bench_protocol sets capsim's round trip beside it, bench_coupled the exchange wait of
// a coupled run. The echo runs in a new process image (ZeroMQ contexts do not survive fork()): the
// benchmark's main() answers `self --bare-echo ADDRESS` with bare_echo(ADDRESS).

#include <zmq.hpp>

#include <chrono>
#include <cstring>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace capsim::bench {

/// The echo side: answers each frame with its first half, until an empty frame.
inline int bare_echo(const char* address) {
    zmq::context_t context;
    zmq::socket_t socket(context, zmq::socket_type::dealer);
    socket.set(zmq::sockopt::linger, 0);
    socket.connect(address);
    while (true) {
        zmq::message_t request;
        (void)socket.recv(request);
        if (request.size() == 0) {
            return 0;
        }
        zmq::message_t reply(request.size() / 2);
        std::memcpy(reply.data(), request.data(), reply.size());
        socket.send(reply, zmq::send_flags::none);
    }
}

/// Seconds per round trip for N nodes (all of them, in order) against `self --bare-echo` over `address`.
inline std::vector<double> bare_round_trips(const char* self, const std::string& address, std::size_t nodes,
                                            int count) {
    zmq::context_t context;
    zmq::socket_t socket(context, zmq::socket_type::dealer);
    socket.set(zmq::sockopt::linger, 0);
    socket.bind(address);
    const std::string bound = socket.get(zmq::sockopt::last_endpoint);
    const pid_t child = fork();
    if (child == 0) {
        execl(self, self, "--bare-echo", bound.c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    const std::vector<double> x(6 * nodes, 1.0);
    std::vector<double> times;
    for (int n = 0; n < count; ++n) {
        const auto start = std::chrono::steady_clock::now();
        socket.send(zmq::buffer(x), zmq::send_flags::none);
        zmq::message_t reply;
        (void)socket.recv(reply);
        times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    socket.send(zmq::str_buffer(""), zmq::send_flags::none); // an empty frame ends the echo
    waitpid(child, nullptr, 0);
    return times;
}

} // namespace capsim::bench
