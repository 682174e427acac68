#pragma once
// Which build this is, for the handshake and the recordings (a recording made by one build and replayed
// with another says which made it): the project's version and the git commit it was built from, with
// "-modified" when the work tree had uncommitted changes, or "unknown" outside a git checkout.

#include <string_view>

namespace capsim {

std::string_view build_version();
std::string_view build_commit();

} // namespace capsim
