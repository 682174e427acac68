#include "capsim/core/fingerprint.hpp"

#include <cstdio>

namespace capsim {

std::string Fingerprint::hex() const {
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash_));
    return text;
}

} // namespace capsim
