// Neo-Hookean membrane of Ramanujan & Pozrikidis (paper eq. 1):
//   W = (E/6) [I1 - log(I2 + 1) + (1/2) log^2(I2 + 1)],  I1 = l1^2 + l2^2 - 2,  I2 + 1 = (l1 l2)^2.
// With J = l1 l2, log(I2 + 1) = 2 log J, so W = (E/6) [l1^2 + l2^2 - 2 - 2 log J + 2 log^2 J] and
//   dW/dl1 = (E/3) [l1 - (1 - 2 log J) / l1],  and symmetrically for l2.
// Linearised: T1 = (4 e1 + 2 e2) E/3, so G_s = E/3 and K_s = E = 3 G_s.

#include "laws.hpp"

#include "capsim/core/error.hpp"

#include <cmath>

namespace capsim::membrane::detail {
namespace {

class NeoHookean final : public MembraneLaw {
public:
    explicit NeoHookean(const LawParameters& p)
        : MembraneLaw(p)
        , e_(p.E) {}
    std::string_view name() const override { return "neo-hookean"; }
    StrainEnergyDensity energy_density(double l1, double l2) const override {
        return from_log_j(l1, l2, std::log(l1 * l2));
    }
    void energy_densities(int n, const double* l1, const double* l2, double* W, double* dW1,
                          double* dW2) const override {
        // The logarithms first, one call each (libm's log has no vector form without -ffast-math), then
        // the rest in a vectorised loop over the pairs.
        for (int i = 0; i < n; ++i) {
            W[i] = std::log(l1[i] * l2[i]);
        }
        store_densities(n, W, dW1, dW2, [&](int i) { return from_log_j(l1[i], l2[i], W[i]); });
    }
    double shear_modulus() const override { return e_ / 3.0; }
    double area_modulus() const override { return e_; }

private:
    StrainEnergyDensity from_log_j(double l1, double l2, double log_j) const {
        const double a = 1.0 - 2.0 * log_j;
        return {e_ / 6.0 * (l1 * l1 + l2 * l2 - 2.0 - 2.0 * log_j * (1.0 - log_j)), e_ / 3.0 * (l1 - a / l1),
                e_ / 3.0 * (l2 - a / l2)};
    }

    double e_;
};

} // namespace

std::unique_ptr<MembraneLaw> make_neo_hookean(const LawParameters& parameters) {
    CAPSIM_VERIFY(parameters.C == 0.0, "membrane law 'neo-hookean' has no area ratio: 'C' must be 0, got "
                                           << parameters.C << " (did you mean the law 'skalak'?)");
    return std::make_unique<NeoHookean>(parameters);
}

} // namespace capsim::membrane::detail
