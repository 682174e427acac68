#include "capsim/core/temporary_folder.hpp"

#include "capsim/core/error.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace capsim {

TemporaryFolder::TemporaryFolder(const std::string& prefix) {
    const std::filesystem::path base = std::filesystem::temp_directory_path();
    path_ = (base / (prefix + "XXXXXX")).string();
    CAPSIM_VERIFY(mkdtemp(path_.data()) != nullptr,
                  "cannot make a private folder in " << base.string() << ": " << std::strerror(errno));
}

TemporaryFolder::~TemporaryFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
}

} // namespace capsim
