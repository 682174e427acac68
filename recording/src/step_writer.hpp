#pragma once
// The part of the exchange recording that touches exchange.h5: the root's attributes, the handshake
// groups and the step datasets laid out by the first step recorded (protocol/RECORDING.md). One thread
// at a time uses it: the recording's writer thread, or the coupler's own where HDF5 is not thread-safe
// (writer_queue.hpp).

#include "capsim/io/hdf5.hpp"
#include "capsim/protocol/message.hpp"
#include "capsim/recording/exchange_recording.hpp"

#include <cstddef>
#include <map>
#include <set>
#include <span>
#include <string>
#include <vector>

namespace capsim::recording::detail {

/// The bytes of the arrays of `step` (what a queue of them holds in memory, attributes aside).
std::size_t bytes_of(const RecordedStep& step);
std::size_t bytes_of(const protocol::Message& message);

class CopyBuffers;

/// A copy of `message` whose arrays own their values: a received array may view memory that its
/// transport lends only until the next step, so what the recording keeps past the step is copied, into
/// buffers of `buffers` (copy_buffers.hpp).
protocol::Message owned_copy(const protocol::Message& message, CopyBuffers& buffers);

class StepWriter {
public:
    /// Creates the file (under its temporary name, io/hdf5.hpp) and writes the root's attributes.
    StepWriter(const std::string& path, const RecordSchedule& schedule, const RecordingInfo& info);

    void handshake(const std::string& role, const std::string& name, const protocol::Message& message);
    /// Appends one recorded step and flushes every schedule.flush_every of them.
    void write(const RecordedStep& exchange);
    void flush();
    void close();

private:
    struct RoleLayout {
        std::map<std::string, std::vector<std::size_t>> datasets; // path -> row shape
        std::size_t rows = 0;
    };

    /// Appends the arrays and numeric attributes of `message` under `prefix`; `seen` collects the paths.
    void append_message(RoleLayout& layout, const std::string& prefix, const protocol::Message& message,
                        std::set<std::string>& seen);
    void append(RoleLayout& layout, const std::string& dataset, std::vector<std::size_t> row_shape,
                std::span<const double> row, std::set<std::string>& seen);

    io::Hdf5Recorder file_;
    std::string path_;
    int flush_every_;
    std::vector<std::string> roles_;
    std::map<std::string, RoleLayout> layouts_;
    std::set<std::string> warned_;
    bool flushed_ = false;
    bool closed_ = false;
};

} // namespace capsim::recording::detail
