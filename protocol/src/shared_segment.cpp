#include "capsim/protocol/shared_segment.hpp"

#include "capsim/core/error.hpp"
#include "capsim/protocol/codec.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace capsim::protocol {

namespace {

/// Closes the descriptor on every path out of create() and open(); the mapping outlives it.
struct FileDescriptor {
    int fd;
    ~FileDescriptor() {
        if (fd >= 0) {
            ::close(fd);
        }
    }
};

void* map(int fd, std::size_t bytes, const std::filesystem::path& path) {
    void* base = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    const int error = errno;
    CAPSIM_VERIFY(base != MAP_FAILED,
                  "cannot map the shared segment '" << path.string() << "': " << std::strerror(error));
    return base;
}

} // namespace

std::shared_ptr<SharedSegment> SharedSegment::create(const std::filesystem::path& path, std::size_t bytes) {
    CAPSIM_VERIFY(bytes > 0 && bytes % (2 * shared_array_alignment) == 0,
                  "a shared segment of " << bytes << " bytes: a positive multiple of "
                                         << 2 * shared_array_alignment << " is needed");
    const FileDescriptor file{::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0600)};
    int error = errno;
    CAPSIM_VERIFY(file.fd >= 0,
                  "cannot create the shared segment '" << path.string() << "': " << std::strerror(error));
    // Reserve the blocks now: a page of a mapped file that the disk cannot hold kills the writer with
    // SIGBUS in the middle of a step, where a failed posix_fallocate is one clear sentence here.
    error = ::posix_fallocate(file.fd, 0, static_cast<off_t>(bytes));
    if (error == EOPNOTSUPP || error == EINVAL) { // a file system without fallocate: size it instead
        error = ::ftruncate(file.fd, static_cast<off_t>(bytes)) == 0 ? 0 : errno;
    }
    if (error != 0) {
        ::unlink(path.c_str());
        fail("cannot reserve " + std::to_string(bytes) + " bytes for the shared segment '" + path.string() +
             "': " + std::strerror(error));
    }
    void* base = nullptr;
    try {
        base = map(file.fd, bytes, path);
    } catch (const capsim::Error&) {
        ::unlink(path.c_str());
        throw;
    }
    return std::shared_ptr<SharedSegment>(new SharedSegment(path, bytes, base, true));
}

std::shared_ptr<SharedSegment> SharedSegment::open(const std::filesystem::path& path, std::size_t bytes) {
    const FileDescriptor file{::open(path.c_str(), O_RDWR | O_CLOEXEC)};
    const int error = errno;
    CAPSIM_VERIFY(file.fd >= 0,
                  "cannot open the shared segment '" << path.string() << "': " << std::strerror(error));
    struct stat status {};
    CAPSIM_VERIFY(::fstat(file.fd, &status) == 0 && S_ISREG(status.st_mode),
                  "the shared segment '" << path.string() << "' is not a regular file");
    CAPSIM_VERIFY(static_cast<std::size_t>(status.st_size) == bytes &&
                      bytes % (2 * shared_array_alignment) == 0,
                  "the shared segment '" << path.string() << "' has " << status.st_size
                                         << " bytes, the setup says " << bytes);
    return std::shared_ptr<SharedSegment>(new SharedSegment(path, bytes, map(file.fd, bytes, path), false));
}

SharedSegment::SharedSegment(std::filesystem::path path, std::size_t bytes, void* base, bool owner)
    : path_(std::move(path))
    , bytes_(bytes)
    , base_(base)
    , owner_(owner) {}

SharedSegment::~SharedSegment() {
    ::munmap(base_, bytes_);
    if (owner_) {
        ::unlink(path_.c_str());
    }
}

std::span<std::byte> SharedSegment::half(SharedDirection direction) {
    const std::size_t half = bytes_ / 2;
    return {static_cast<std::byte*>(base_) + half * static_cast<std::size_t>(direction), half};
}

std::size_t SharedSegment::size_for(std::size_t payload_bytes, std::size_t arrays, bool doorbell) {
    return 2 *
           round_up(payload_bytes + arrays * shared_array_alignment + (doorbell ? doorbell_mailbox_bytes : 0),
                    shared_array_alignment);
}

} // namespace capsim::protocol
