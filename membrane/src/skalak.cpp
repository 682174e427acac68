// Skalak membrane (paper eq. 2):
//   W = (E/4) [(1/2) I1^2 + I1 - I2] + (C E / 8) I2^2,  I1 = l1^2 + l2^2 - 2,  I2 = (l1 l2)^2 - 1.
//   dW/dl1 = (E/2) l1 [I1 + 1 - l2^2 + C l2^2 I2],  and symmetrically for l2.
// With E = 2 G_s this is the usual G_s/4 (I1^2 + 2 I1 - 2 I2 + C I2^2): G_s = E/2, K_s = (1 + 2C) G_s.

#include "laws.hpp"

namespace capsim::membrane::detail {
namespace {

class Skalak final : public MembraneLaw {
public:
    explicit Skalak(const LawParameters& p)
        : MembraneLaw(p)
        , e_(p.E)
        , c_(p.C) {}
    std::string_view name() const override { return "skalak"; }
    StrainEnergyDensity energy_density(double l1, double l2) const override {
        const double s1 = l1 * l1;
        const double s2 = l2 * l2;
        const double i1 = s1 + s2 - 2.0;
        const double i2 = s1 * s2 - 1.0;
        const double w = e_ / 4.0 * (0.5 * i1 * i1 + i1 - i2) + c_ * e_ / 8.0 * i2 * i2;
        return {w, 0.5 * e_ * l1 * (i1 + 1.0 - s2 + c_ * s2 * i2),
                0.5 * e_ * l2 * (i1 + 1.0 - s1 + c_ * s1 * i2)};
    }
    void energy_densities(int n, const double* l1, const double* l2, double* W, double* dW1,
                          double* dW2) const override {
        store_densities(n, W, dW1, dW2, [&](int i) { return energy_density(l1[i], l2[i]); });
    }
    double shear_modulus() const override { return e_ / 2.0; }
    double area_modulus() const override { return (1.0 + 2.0 * c_) * e_ / 2.0; }

private:
    double e_;
    double c_;
};

} // namespace

std::unique_ptr<MembraneLaw> make_skalak(const LawParameters& parameters) {
    return std::make_unique<Skalak>(parameters);
}

} // namespace capsim::membrane::detail
