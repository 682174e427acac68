#pragma once
// Membrane constitutive laws (paper Sect. II A), behind one interface and chosen by name.
//
// A law is an isotropic two-dimensional hyperelastic strain energy W(lambda1, lambda2) per unit
// REFERENCE (undeformed) area, a function of the principal stretches of the membrane. From it:
//  - the principal Cauchy tensions (force per unit DEFORMED length, the membrane's "T1, T2") are
//        T1 = (1 / lambda2) dW/dlambda1,   T2 = (1 / lambda1) dW/dlambda2;
//  - the principal second Piola-Kirchhoff tensions (per unit reference length, reference frame) are
//        S1 = (1 / lambda1) dW/dlambda1,   S2 = (1 / lambda2) dW/dlambda2,
//    which is what the finite elements use (fem.hpp).
// Units: W and the tensions are in the units of E (force per length); stretches are dimensionless.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace capsim::membrane {

struct LawParameters {
    double E;       ///< the modulus of eqs. 1-2 (G = mu k a / E); E = 3 G_s (neo-Hookean), E = 2 G_s (Skalak)
    double C = 0.0; ///< Skalak area-dilation ratio of eq. 2 (area modulus (1 + 2C) G_s); 0 for neo-Hookean
};

/// Strain energy per unit reference area and its partial derivatives at (lambda1, lambda2).
struct StrainEnergyDensity {
    double W;
    double dW_dlambda1;
    double dW_dlambda2;
};

class MembraneLaw {
public:
    virtual ~MembraneLaw() = default;
    /// The name make_law() knows the law by ("neo-hookean", "neo-hookean-bb", "skalak").
    virtual std::string_view name() const = 0;
    /// W and its partial derivatives; W is symmetric in its arguments and W(1, 1) = 0.
    /// Requires lambda1 > 0 and lambda2 > 0 (not checked here: the callers guard degenerate elements).
    virtual StrainEnergyDensity energy_density(double lambda1, double lambda2) const = 0;
    /// energy_density at n pairs of stretches at once, into the arrays W, dW_dlambda1 and dW_dlambda2: the
    /// finite elements call it once per block of elements. The laws override it with a loop the compiler
    /// vectorises. Pairs with a stretch <= 0 or not finite give values nobody uses; they must not trap.
    virtual void energy_densities(int n, const double* lambda1, const double* lambda2, double* W,
                                  double* dW_dlambda1, double* dW_dlambda2) const;
    /// Surface shear modulus G_s of the linearised law (small strain).
    virtual double shear_modulus() const = 0;
    /// Surface area-dilation modulus K_s of the linearised law: isotropic tension = K_s * (relative area
    /// change) at small strain.
    virtual double area_modulus() const = 0;
    const LawParameters& parameters() const { return parameters_; }

protected:
    explicit MembraneLaw(const LawParameters& parameters)
        : parameters_(parameters) {}

private:
    LawParameters parameters_;
};

/// The law called `name` (see law_names()). Refuses an unknown name with the closest known one, E <= 0,
/// C < 0, non-finite values, and a non-zero C for a law that has no C; the message names the key.
std::unique_ptr<MembraneLaw> make_law(std::string_view name, const LawParameters& parameters);

/// The names make_law() accepts, in a fixed order.
std::vector<std::string> law_names();

} // namespace capsim::membrane
