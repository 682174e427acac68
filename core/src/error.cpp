#include "capsim/core/error.hpp"

namespace capsim::detail {

void throw_error(const std::string& message, const std::source_location& where) {
    std::string text = message;
    text += " [";
    text += where.file_name(); // relative: -fmacro-prefix-map strips the source root
    text += ':';
    text += std::to_string(where.line());
    text += ']';
    throw Error(text);
}

} // namespace capsim::detail
