#pragma once
// The capsule's volume budget, step by step. The immersed boundary moves the nodes with the fluid
// velocity interpolated at them (seed eq. 4), and that velocity field need not be free of flux through the
// membrane: the enclosed volume V then drifts although both liquids are incompressible. This class keeps
// the two parts of the drift apart:
//   - flux: sum over steps of dV/dX . U^n (dt = 1), the volume change the interpolated velocities carry to
//     first order in dt (exactly the flux of U interpolated linearly over the flat triangles);
//   - correction: with keep_volume, the volume restored after each step by moving the nodes along the
//     volume gradient, X += c dV/dX with c from one Newton step on V(X) = V0. That is the smallest change of
//     the positions (in the sum of squares) that restores V; the gradients sum to zero and carry no moment
//     (diagnostics.hpp), so the mean of the nodes and the capsule's rigid motion are untouched, and the
//     fluid never sees the correction, so its momentum is untouched too.
// V/V0 - 1 - flux - correction is what the time integration adds (Euler's O(dt^2) per step).

#include "capsim/core/state_archive.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace capsim::coupler {

class VolumeBudget {
public:
    VolumeBudget(std::vector<std::int32_t> triangles, double reference_volume, bool keep_volume);

    /// Adds the step's flux dV/dX(X^n) . U^n to the budget; call with the positions and velocities of
    /// step n before the integrator moves the nodes.
    void add_flux(std::span<const double> positions, std::span<const double> velocities);

    /// The pressure jump across the membrane that the nodal forces F (on the fluid) hold up: the P of the
    /// force F = -P dV/dX closest to F (least squares), -sum F.g / sum g.g with g = dV/dX. A sphere of
    /// uniform tension T gives Laplace's 2T/R. The leak of the immersed boundary grows with it
    /// (docs/validation.md).
    double pressure_jump(std::span<const double> positions, std::span<const double> forces);

    /// With keep_volume, moves the nodes (X^{n+1}, in place) back to the reference volume and adds what it
    /// restored to the correction; without, does nothing.
    void restore(std::span<double> positions);

    /// Cumulative flux and correction, relative to the reference volume.
    double flux() const { return flux_ / reference_volume_; }
    double correction() const { return correction_ / reference_volume_; }
    bool keeps_volume() const { return keep_volume_; }
    /// Saves or restores the cumulative flux and correction (checkpoints) under `prefix`.
    void serialize(StateArchive& archive, const std::string& prefix = "volume") {
        archive.number(prefix + "/flux", flux_);
        archive.number(prefix + "/correction", correction_);
    }

private:
    std::vector<std::int32_t> triangles_;
    double reference_volume_;
    bool keep_volume_;
    std::vector<double> gradient_;
    double flux_ = 0.0;
    double correction_ = 0.0;
};

} // namespace capsim::coupler
