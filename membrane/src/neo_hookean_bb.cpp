// Neo-Hookean membrane in Barthes-Biesel's form (Barthes-Biesel, Diaz & Dhenin, J. Fluid Mech. 460, 2002),
// the thin-sheet limit of an incompressible neo-Hookean solid, the form of Barthes-Biesel's group (Lac, Morel
// & Barthes-Biesel 2007, whose crossing capsim compares with):
//   W = (G_s / 2) [I1 - 1 + 1 / (I2 + 1)] = (E/6) [l1^2 + l2^2 - 3 + 1 / J^2],  J = l1 l2,  E = 3 G_s,
//   dW/dl1 = (E/3) [l1 - 1 / (l1^3 l2^2)],  and symmetrically for l2.
// Linearised it is eq. 1's law: T1 = (4 e1 + 2 e2) E/3, G_s = E/3, K_s = E. The two part at large strain:
// under isotropic stretch this one's tension is (E/3)(1 - l^-6), eq. 1's E (l^2 - 1 + 4 log l) / (3 l^2),
// 0.264 E against 0.343 E at l = 1.3 (docs/membrane.md, "Laws").

#include "laws.hpp"

#include "capsim/core/error.hpp"

namespace capsim::membrane::detail {
namespace {

class NeoHookeanBB final : public MembraneLaw {
public:
    explicit NeoHookeanBB(const LawParameters& p)
        : MembraneLaw(p)
        , e_(p.E) {}
    std::string_view name() const override { return "neo-hookean-bb"; }
    // W and its slopes are differences of O(1) terms whose first orders cancel; written in u = l - 1 (exact
    // for l near 1) they keep their relative accuracy at small strain and vanish at the reference:
    //   W = (E/6) [p1 + p2 - s (2 + s) / J^2],  p = u (2 + u) = l^2 - 1,  s = J - 1 = u1 + u2 + u1 u2,
    //   dW/dl1 = (E/3) (l1^2 J^2 - 1) / (l1 J^2) = (E/3) t1 (2 + t1) / (l1 J^2),  t1 = l1 J - 1 = p1 + u2 +
    //   p1 u2.
    StrainEnergyDensity energy_density(double l1, double l2) const override {
        const double u1 = l1 - 1.0, u2 = l2 - 1.0;
        const double p1 = u1 * (2.0 + u1), p2 = u2 * (2.0 + u2);
        const double s = u1 + u2 + u1 * u2;
        const double inv_j2 = 1.0 / ((1.0 + s) * (1.0 + s));
        const double t1 = p1 + u2 + p1 * u2, t2 = p2 + u1 + p2 * u1;
        return {e_ / 6.0 * (p1 + p2 - s * (2.0 + s) * inv_j2), e_ / 3.0 * t1 * (2.0 + t1) * inv_j2 / l1,
                e_ / 3.0 * t2 * (2.0 + t2) * inv_j2 / l2};
    }
    void energy_densities(int n, const double* l1, const double* l2, double* W, double* dW1,
                          double* dW2) const override {
        store_densities(n, W, dW1, dW2, [&](int i) { return energy_density(l1[i], l2[i]); });
    }
    double shear_modulus() const override { return e_ / 3.0; }
    double area_modulus() const override { return e_; }

private:
    double e_;
};

} // namespace

std::unique_ptr<MembraneLaw> make_neo_hookean_bb(const LawParameters& parameters) {
    CAPSIM_VERIFY(parameters.C == 0.0, "membrane law 'neo-hookean-bb' has no area ratio: 'C' must be 0, got "
                                           << parameters.C << " (did you mean the law 'skalak'?)");
    return std::make_unique<NeoHookeanBB>(parameters);
}

} // namespace capsim::membrane::detail
