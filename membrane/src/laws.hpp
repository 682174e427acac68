#pragma once
// Private: the factory functions of the laws, one source file each. A new law is one new file defining
// its factory, plus its line in the table of law.cpp.

#include "capsim/membrane/law.hpp"

namespace capsim::membrane::detail {

/// Neo-Hookean law of Ramanujan & Pozrikidis, eq. 1. Checks its own parameters.
std::unique_ptr<MembraneLaw> make_neo_hookean(const LawParameters& parameters);

/// Skalak law, eq. 2. Checks its own parameters.
std::unique_ptr<MembraneLaw> make_skalak(const LawParameters& parameters);

} // namespace capsim::membrane::detail
