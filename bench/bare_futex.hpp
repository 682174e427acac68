#pragma once
// The floor of a wake-up between two processes without ZeroMQ: a ping-pong on one word of shared memory,
// each side sleeping in futex(FUTEX_WAIT) until the other stores its turn and wakes it. Beside the bare
// ZeroMQ round trip of a few bytes (bare_zeromq.hpp), whose message passes each way through an I/O thread
// of the sender and one of the receiver, it shows what a step's two exchanges pay for the passing alone
// (docs/performance.md, bench_coupled).

#include <atomic>
#include <chrono>
#include <linux/futex.h>
#include <sys/mman.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace capsim::bench {

/// Seconds per round trip of `count` futex ping-pongs between this process and a forked child (which only
/// waits and wakes: no ZeroMQ or OpenMP in it).
inline std::vector<double> bare_futex_round_trips(int count) {
    void* page = mmap(nullptr, 4096, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (page == MAP_FAILED) {
        return {};
    }
    auto* turn = new (page) std::atomic<int>(0);
    const auto wait_for = [turn](int value) {
        for (int seen = turn->load(); seen != value; seen = turn->load()) {
            syscall(SYS_futex, turn, FUTEX_WAIT, seen, nullptr, nullptr, 0);
        }
    };
    const auto pass = [turn](int value) {
        turn->store(value);
        syscall(SYS_futex, turn, FUTEX_WAKE, 1, nullptr, nullptr, 0);
    };
    const pid_t child = fork();
    if (child == 0) {
        for (int n = 0; n < count; ++n) {
            wait_for(2 * n + 1);
            pass(2 * n + 2);
        }
        _exit(0);
    }
    std::vector<double> times;
    for (int n = 0; n < count; ++n) {
        const auto start = std::chrono::steady_clock::now();
        pass(2 * n + 1);
        wait_for(2 * n + 2);
        times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    waitpid(child, nullptr, 0);
    munmap(page, 4096);
    return times;
}

} // namespace capsim::bench
