#include "capsim/fluid_ranks/rank_waits.hpp"

#include "capsim/core/error.hpp"

#include <algorithm>
#include <chrono>
#include <sstream>
#include <thread>
#include <vector>

namespace capsim::fluid::ranks {

void check_mpi(int code, const char* what) {
    if (code == MPI_SUCCESS) {
        return;
    }
    char text[MPI_MAX_ERROR_STRING];
    int length = 0;
    MPI_Error_string(code, text, &length);
    CAPSIM_VERIFY(false,
                  "MPI failed in " << what << ": " << std::string(text, static_cast<std::size_t>(length)));
}

void wait_for(std::span<MPI_Request> requests, std::span<const int> peers, const std::string& what,
              bool limited) {
    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    int polls = 0;
    while (true) {
        int done = 0;
        check_mpi(MPI_Testall(static_cast<int>(requests.size()), requests.data(), &done, MPI_STATUSES_IGNORE),
                  "a wait for other ranks");
        if (done) {
            return;
        }
        const double waited = std::chrono::duration<double>(Clock::now() - start).count();
        if (limited && waited > rank_silence_limit_s) {
            break;
        }
        // A few quick looks (the partner is usually a moment away), then naps that leave the core to it.
        if (++polls < 64) {
            std::this_thread::yield();
        } else {
            std::this_thread::sleep_for(std::chrono::microseconds(polls < 4096 ? 20 : 200));
        }
    }
    std::ostringstream silent;
    std::vector<int> named;
    for (std::size_t i = 0; i < requests.size(); ++i) {
        int done = 0;
        MPI_Test(&requests[i], &done, MPI_STATUS_IGNORE);
        if (!done && std::find(named.begin(), named.end(), peers[i]) == named.end()) {
            named.push_back(peers[i]);
            silent << (named.size() > 1 ? ", " : "") << peers[i];
        }
    }
    CAPSIM_VERIFY(false, "fluid rank"
                             << (named.size() > 1 ? "s " : " ") << silent.str() << " sent nothing for "
                             << rank_silence_limit_s << " s (" << what
                             << "): hung or dead; its lines in the fluid's log are tagged with its rank");
}

std::vector<unsigned char> receive_from(MPI_Comm comm, int from, int tag, const std::string& what,
                                        bool limited) {
    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    int polls = 0;
    MPI_Status status;
    while (true) {
        int arrived = 0;
        check_mpi(MPI_Iprobe(from, tag, comm, &arrived, &status), "a look for another rank's message");
        if (arrived) {
            break;
        }
        const double waited = std::chrono::duration<double>(Clock::now() - start).count();
        CAPSIM_VERIFY(
            !limited || waited <= rank_silence_limit_s,
            "fluid rank " << from << " sent nothing for " << rank_silence_limit_s << " s (" << what
                          << "): hung or dead; its lines in the fluid's log are tagged with its rank");
        if (++polls < 64) {
            std::this_thread::yield();
        } else {
            std::this_thread::sleep_for(std::chrono::microseconds(polls < 4096 ? 20 : 200));
        }
    }
    int bytes = 0;
    MPI_Get_count(&status, MPI_BYTE, &bytes);
    std::vector<unsigned char> message(static_cast<std::size_t>(bytes));
    check_mpi(MPI_Recv(message.data(), bytes, MPI_BYTE, from, tag, comm, MPI_STATUS_IGNORE),
              "a receive from another rank");
    return message;
}

} // namespace capsim::fluid::ranks
