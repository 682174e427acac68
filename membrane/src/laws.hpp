#pragma once
// Private: the factory functions of the laws, one source file each. A new law is one new file defining
// its factory, plus its line in the table of law.cpp.

#include "capsim/membrane/law.hpp"

namespace capsim::membrane::detail {

/// Writes density(i), a StrainEnergyDensity, for i < n into W, dW_dlambda1 and dW_dlambda2, in a loop the
/// compiler vectorises when `density` inlines: the body of the laws' energy_densities.
template <class Density>
inline void store_densities(int n, double* W, double* dW_dlambda1, double* dW_dlambda2, Density density) {
#pragma omp simd
    for (int i = 0; i < n; ++i) {
        const StrainEnergyDensity w = density(i);
        W[i] = w.W;
        dW_dlambda1[i] = w.dW_dlambda1;
        dW_dlambda2[i] = w.dW_dlambda2;
    }
}

/// Neo-Hookean law of Ramanujan & Pozrikidis, eq. 1. Checks its own parameters.
std::unique_ptr<MembraneLaw> make_neo_hookean(const LawParameters& parameters);

/// Neo-Hookean law in Barthes-Biesel's form (same E, same small-strain moduli). Checks its own parameters.
std::unique_ptr<MembraneLaw> make_neo_hookean_bb(const LawParameters& parameters);

/// Skalak law, eq. 2. Checks its own parameters.
std::unique_ptr<MembraneLaw> make_skalak(const LawParameters& parameters);

} // namespace capsim::membrane::detail
