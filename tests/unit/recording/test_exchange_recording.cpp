// The exchange recording's guarantees with its writer thread: what flush() returns from is on the disk, a
// failure of the writer reaches the caller, close() writes what is queued, and what the recording keeps is
// its own copy, taken before exchange() returns.

#include "../io/temp_dir.hpp"

#include "capsim/core/error.hpp"
#include "capsim/io/hdf5.hpp"
#include "capsim/protocol/step_messages.hpp"
#include "capsim/recording/exchange_recording.hpp"

#include <catch2/catch.hpp>

#include <csignal>
#include <filesystem>
#include <memory>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

using capsim::io::test::TempDir;
using capsim::protocol::Message;
using capsim::protocol::MessageType;
using capsim::recording::ExchangeRecording;
using capsim::recording::RecordSchedule;

namespace {

constexpr std::size_t nodes = 4098; // the paper's mesh: a step the writer takes milliseconds over
constexpr std::int64_t node_count = 4098;

std::vector<double> values_of(std::int64_t step, double offset) {
    std::vector<double> values(3 * nodes);
    for (std::size_t i = 0; i < values.size(); ++i) {
        values[i] = offset + static_cast<double>(step) + 1e-4 * static_cast<double>(i);
    }
    return values;
}

void handshake(ExchangeRecording& recording) {
    Message hello(MessageType::hello);
    hello.set("solver", "test");
    Message setup(MessageType::setup);
    const std::vector<std::int32_t> triangles{0, 1, 2, 1, 2, 3};
    setup.add_i32("triangles", triangles, 3);
    recording.handshake("membrane", "hello", hello);
    recording.handshake("membrane", "setup", setup);
    recording.handshake("membrane", "ready", Message(MessageType::ready));
}

void record(ExchangeRecording& recording, std::int64_t step) {
    const double t = static_cast<double>(step);
    Message request(MessageType::step, step, t);
    capsim::protocol::MembraneStepRequest{values_of(step, 0.0)}.write(request);
    Message reply(MessageType::step_reply, step, t);
    capsim::protocol::MembraneStepReply forces;
    const std::vector<double> f = values_of(step, 0.5);
    forces.forces = f;
    forces.energy = t;
    forces.write(reply);
    recording.exchange("membrane", request, reply);
}

RecordSchedule every_step(int flush_every) {
    RecordSchedule schedule;
    schedule.first = 1000000;
    schedule.flush_every = flush_every;
    return schedule;
}

const std::string positions = "steps/membrane/request/arrays/positions";

} // namespace

TEST_CASE("flush() returns when every step recorded before it is on the disk", "[recording]") {
    TempDir dir;
    const std::string path = dir.file("exchange.h5");
    // No flush of its own before flush(): the file appears at its first flush, so a flush() that returned
    // before the writer had written the queued steps would find no file or too few rows.
    ExchangeRecording recording(path, every_step(1000), {"test", "", 40, node_count});
    REQUIRE(recording.threaded()); // Debian's HDF5 is thread-safe; the test is about the thread
    handshake(recording);
    const std::int64_t steps = 40;
    for (std::int64_t n = 0; n < steps; ++n) {
        record(recording, n);
    }
    recording.flush();
    {
        const capsim::io::Hdf5Reader reader(path); // while the writer holds the file: a SWMR read
        REQUIRE(reader.shape("steps/membrane/step").front() == std::size_t{40});
        REQUIRE(reader.shape(positions).front() == std::size_t{40});
        REQUIRE(reader.read_row(positions, steps - 1) == values_of(steps - 1, 0.0));
    }
    for (std::int64_t n = steps; n < steps + 5; ++n) {
        record(recording, n);
    }
    recording.close();
    const capsim::io::Hdf5Reader reader(path);
    CHECK(reader.shape("steps/membrane/step").front() == std::size_t{45});
}

TEST_CASE("close() writes every queued step, also through a queue smaller than one step", "[recording]") {
    TempDir dir;
    const std::string path = dir.file("exchange.h5");
    {
        ExchangeRecording recording(path, every_step(7), {"test", "", 30, node_count}, 1024);
        handshake(recording);
        for (int n = 0; n < 30; ++n) {
            record(recording, n);
        }
    } // the destructor closes
    const capsim::io::Hdf5Reader reader(path);
    REQUIRE(reader.shape("steps/membrane/step").front() == std::size_t{30});
    for (const std::size_t n : {std::size_t{0}, std::size_t{13}, std::size_t{29}}) {
        CHECK(reader.read_row(positions, n) == values_of(static_cast<std::int64_t>(n), 0.0));
        CHECK(reader.read_row("steps/membrane/reply/arrays/forces", n) ==
              values_of(static_cast<std::int64_t>(n), 0.5));
        CHECK(reader.read_row("steps/membrane/reply/attributes/energy", n) ==
              std::vector<double>{static_cast<double>(n)});
    }
    CHECK(reader.read_int32("handshake/membrane/setup/arrays/triangles") ==
          std::vector<std::int32_t>{0, 1, 2, 1, 2, 3});
}

TEST_CASE("the recording keeps its own copy of an array lent to the step", "[recording]") {
    TempDir dir;
    const std::string path = dir.file("exchange.h5");
    auto lent = std::make_shared<std::vector<double>>(values_of(3, 0.0));
    {
        ExchangeRecording recording(path, every_step(10), {"test", "", 1, node_count});
        handshake(recording);
        Message request(MessageType::step, 0, 0.0);
        const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(lent->data()),
                                               lent->size() * sizeof(double));
        request.add(capsim::protocol::Array("positions", capsim::protocol::Dtype::float64, lent, bytes,
                                            static_cast<std::uint32_t>(nodes), 3));
        recording.exchange("membrane", request, Message(MessageType::step_reply, 0, 0.0));
        // The lender writes its memory again once the step is done, as a shared segment's sender does.
        std::fill(lent->begin(), lent->end(), -1.0);
    }
    const capsim::io::Hdf5Reader reader(path);
    CHECK(reader.read_row(positions, 0) == values_of(3, 0.0));
}

namespace {

/// The child: records and flushes 20 steps, then limits the size of the files it writes to a little more
/// than the recording has (RLIMIT_FSIZE, SIGXFSZ ignored: a write past it fails with EFBIG, as on a full
/// disk) and goes on recording, flushing every step. Exits 0 when exchange() or flush() threw the writer's
/// failure and close() threw it again, 1 when no call threw within 200 steps (the failure was lost), 2 on
/// anything else.
[[noreturn]] void record_until_full(const std::string& path) {
    try {
        std::signal(SIGXFSZ, SIG_IGN);
        ExchangeRecording recording(path, every_step(1), {"test", "", 1000, node_count});
        handshake(recording);
        for (int n = 0; n < 20; ++n) {
            record(recording, n);
        }
        recording.flush();
        const rlimit limit{static_cast<rlim_t>(std::filesystem::file_size(path) + 4096), RLIM_INFINITY};
        if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) {
            ::_exit(2);
        }
        std::string caught;
        for (int n = 20; n < 220 && caught.empty(); ++n) {
            try {
                record(recording, n);
                if (n % 50 == 0) {
                    recording.flush();
                }
            } catch (const capsim::Error& e) {
                caught = e.what();
            }
        }
        if (caught.empty()) {
            try {
                recording.close();
            } catch (const capsim::Error&) {
            }
            ::_exit(1);
        }
        const bool named =
            caught.find(path) != std::string::npos &&
            caught.find("the exchange recording's writer, at the recorded step") != std::string::npos;
        try {
            recording.close();
        } catch (const capsim::Error& e) {
            ::_exit(named && std::string(e.what()) == caught ? 0 : 2);
        }
        ::_exit(2);
    } catch (...) {
        ::_exit(2);
    }
}

} // namespace

TEST_CASE("a failure of the writer thread is thrown by the next call, and the file keeps its flushed steps",
          "[recording]") {
    TempDir dir;
    const std::string path = dir.file("exchange.h5");
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
        record_until_full(path);
    }
    int status = 0;
    REQUIRE(::waitpid(child, &status, 0) == child);
    REQUIRE(WIFEXITED(status));
    INFO("the child's exit status: 0 the failure was thrown, 1 it was lost, 2 another error");
    REQUIRE(WEXITSTATUS(status) == 0);
    const capsim::io::Hdf5Reader reader(path);
    const std::size_t rows = reader.shape("steps/membrane/step").front();
    CHECK(rows >= std::size_t{20});
    CHECK(reader.shape(positions).front() >= rows);
    CHECK(reader.read_row(positions, rows - 1) == values_of(static_cast<std::int64_t>(rows - 1), 0.0));
}
