#pragma once
// A private folder in the system's temporary folder (mkdtemp: mode 0700), removed with everything in it
// when the object goes: for the ipc sockets of a run whose own folder's path is too long for a Unix socket,
// and of a replay.

#include <string>

namespace capsim {

class TemporaryFolder {
public:
    /// Makes <temporary folder>/<prefix>XXXXXX; throws capsim::Error with the reason when it cannot.
    explicit TemporaryFolder(const std::string& prefix);
    ~TemporaryFolder();
    TemporaryFolder(const TemporaryFolder&) = delete;
    TemporaryFolder& operator=(const TemporaryFolder&) = delete;

    const std::string& path() const { return path_; }

private:
    std::string path_;
};

} // namespace capsim
