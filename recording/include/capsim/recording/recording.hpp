#pragma once
// An exchange recording read back (protocol/RECORDING.md; its layout in layout.hpp, which the writer
// exchange_recording.hpp shares): the handshake messages and each recorded step's
// request and reply as protocol messages again, as the coupler sent and received them.

#include "capsim/protocol/message.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace capsim::io {
class Hdf5Reader;
}

namespace capsim::recording {

class Recording {
public:
    /// Opens `path` (a killed run's file too) and checks that it is a capsim exchange recording; every
    /// problem below names the file, and the step and the array where there is one.
    explicit Recording(const std::string& path);
    ~Recording();
    Recording(const Recording&) = delete;
    Recording& operator=(const Recording&) = delete;

    const std::string& path() const { return path_; }
    std::string case_name() const;
    /// "version (commit)" of the coupler that recorded.
    std::string coupler_build() const;
    /// The roles recorded ("membrane", "fluid").
    std::vector<std::string> roles() const;

    /// handshake/<role>/<name> ("hello", "setup", "ready") as the message it was.
    protocol::Message handshake(const std::string& role, const std::string& name) const;
    /// The recorded steps of `role` that are complete in every dataset, in order.
    const std::vector<std::int64_t>& steps(const std::string& role) const;
    /// The request or the reply of the i-th recorded step of `role`; arrays a step did not have (a row of
    /// NaN) are left out.
    protocol::Message request(const std::string& role, std::size_t i) const;
    protocol::Message reply(const std::string& role, std::size_t i) const;

private:
    protocol::Message step_message(const std::string& role, std::size_t i, const std::string& part,
                                   protocol::MessageType type) const;

    std::string path_;
    std::unique_ptr<io::Hdf5Reader> file_;
    mutable std::vector<std::string> roles_cache_;
    mutable std::vector<std::pair<std::string, std::vector<std::int64_t>>> steps_;
};

} // namespace capsim::recording
