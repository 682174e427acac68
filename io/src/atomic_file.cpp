#include "atomic_file.hpp"

#include "capsim/core/error.hpp"
#include "capsim/io/text_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <unistd.h>

namespace capsim::io::detail {

namespace {

std::string system_reason(int error) {
    return std::strerror(error);
}

/// Writes all of `content` to `fd`, retrying short writes and interrupted calls.
bool write_all(int fd, std::string_view content) {
    while (!content.empty()) {
        const ssize_t written = ::write(fd, content.data(), content.size());
        if (written < 0) {
            if (errno == EINTR) {
                continue;
            }
            return false;
        }
        content.remove_prefix(static_cast<std::size_t>(written));
    }
    return true;
}

} // namespace

std::string temporary_path(const std::string& path) {
    return path + ".tmp";
}

void write_file_atomically(const std::string& path, std::string_view content) {
    const std::string temporary = temporary_path(path);
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const int open_error = errno;
    CAPSIM_VERIFY(fd >= 0, "cannot write '" << path << "' (opening '" << temporary
                                            << "' failed: " << system_reason(open_error) << ")");
    const bool written = write_all(fd, content);
    const int write_error = errno;
    const bool closed = ::close(fd) == 0;
    if (!written || !closed) {
        const int error = written ? errno : write_error;
        ::unlink(temporary.c_str());
        fail("cannot write '" + path + "' (writing '" + temporary + "' failed: " + system_reason(error) +
             ")");
    }
    rename_file(temporary, path);
}

void rename_file(const std::string& from, const std::string& to) {
    const bool renamed = std::rename(from.c_str(), to.c_str()) == 0;
    const int error = errno;
    CAPSIM_VERIFY(renamed, "cannot rename '" << from << "' to '" << to << "': " << system_reason(error));
}

std::string read_file(const std::string& path, const std::string& what) {
    verify_file_exists(path, what);
    std::FILE* file = std::fopen(path.c_str(), "rb");
    const int open_error = errno;
    CAPSIM_VERIFY(file != nullptr,
                  "cannot read " << what << " '" << path << "': " << system_reason(open_error));
    std::string content;
    char block[1 << 16];
    std::size_t got = 0;
    while ((got = std::fread(block, 1, sizeof block, file)) > 0) {
        content.append(block, got);
    }
    const bool failed = std::ferror(file) != 0;
    std::fclose(file);
    CAPSIM_VERIFY(!failed, "cannot read " << what << " '" << path << "': read error");
    return content;
}

void verify_file_exists(const std::string& path, const std::string& what) {
    std::error_code error;
    const auto status = std::filesystem::status(path, error);
    CAPSIM_VERIFY(std::filesystem::exists(status), what << " '" << path << "' does not exist");
    CAPSIM_VERIFY(std::filesystem::is_regular_file(status),
                  what << " '" << path << "' is not a regular file");
}

} // namespace capsim::io::detail

namespace capsim::io {

void write_text_file(const std::string& path, std::string_view content) {
    detail::write_file_atomically(path, content);
}

} // namespace capsim::io
