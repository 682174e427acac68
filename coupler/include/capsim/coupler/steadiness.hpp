#pragma once
// Whether a run has reached a steady state, judged in one place for the run's summary, the sweep tables and
// the validation tools (they read summary.json's "steadiness", never judge again). A shape that looks steady
// (D and theta constant, motion_mode.hpp) can hide a membrane that is not: on the paper's sphere at
// G = 0.025 the elastic energy rose 17% from kt 2 to 7 while D moved by 0.7% and the whole membrane's area
// by 0.0004, the energy going into modes of the mesh (docs/validation.md, "Steady, and
// how it is judged"). So a run is steady only when its elastic energy no longer rises and its mesh does not
// distort (mesh_drift.hpp), whatever D and theta do. Nor do wrinkles show in the energy: without bending the
// sphere at a/dx_f = 24 wrinkled from kt 2, its node-scale roughness (membrane/roughness.hpp) growing from
// 0.44 to 1.0 degrees by kt 4, while the energy fell 0.3% per kt and no element distorted
// (docs/validation.md, "The grid study with bending"). So the roughness must hold still too.
//
// A trend (of the energy, of the roughness): the mean over the first half of a window against the mean over
// its second half, relative to their mean and per unit kt between the halves' centres. For a swinging or
// tumbling capsule the window is a whole, even number of the motion's periods ending at the run's end, so
// the oscillation itself cancels from both means; for any other motion it is the last half of the
// classifier's window (the last quarter of the run), away from the start-up's approach.

#include "capsim/coupler/mesh_drift.hpp"
#include "capsim/coupler/motion_mode.hpp"

#include <span>
#include <string>

namespace capsim::coupler {

struct TrendSettings {
    double rate_limit = 0.005; ///< |relative change per unit kt| above this: not steady
    int min_rows = 4;          ///< finite rows needed in each half of the window
    double negligible = 0.0;   ///< a mean of both halves at or below this does not change (rate 0)
};

/// The elastic energy's limit. Measured on the paper's sphere at its resolution (two grids, a/dx_f = 12,
/// 4098 nodes; docs/validation.md, "Steady, and how it is judged"), over kt 6 to 8: +0.056% per unit kt at
/// G = 0.1, flat; +4.4% at G = 0.025, whose largest element area change grew from 0.075 to 0.135 over kt 2
/// to 8 while D moved by 1%; +0.55% at G = 0.05, whose D held to 0.02%. The limit lies between, near the
/// flat run: a membrane still gaining energy is not steady, however still the shape. It is a verdict on a
/// run, not an accuracy bound: a run just inside it still changes its energy by 8% over kt 4 to 20.
inline constexpr TrendSettings energy_trend_settings{0.005, 4, 0.0};

/// The roughness's limit. Measured over the energy's windows (docs/validation.md, "Steady, and how it is
/// judged"): runs whose membrane stays smooth change it by -4.3% to +3.8% per unit kt (the paper's sphere
/// at G = 0.05 and 0.1, -4.3% and +3.0%, from roughnesses that wander by 4% to 5% about 1.1 and 1.6
/// degrees; the sphere at a/dx_f = 8 on the paper's mesh +3.8%, creeping); the sphere without bending at
/// a/dx_f = 24, whose membrane wrinkles, +63% over kt 3 to 4. The limit lies between, 2.3 times above the
/// first and 6 times below the second. A roughness of 0.001 degrees or less is round-off on a shape that
/// moves rigidly, not a shape.
inline constexpr TrendSettings roughness_trend_settings{0.10, 4, 0.001};

struct Trend {
    bool judged = false;
    bool changing = false;             ///< judged and |rate| above the limit
    double kt_from = 0.0, kt_to = 0.0; ///< the window; its halves meet at the middle
    int periods = 0;                   ///< whole periods of the motion in the window (0: not periodic)
    double early = 0.0, late = 0.0;    ///< the means over the first and the second half
    double rate = 0.0;                 ///< (late - early) / (mean of both) per unit kt between the centres
    double limit = 0.0;                ///< the settings' rate_limit
    std::string note;                  ///< why not judged
};

/// The trend of `values` (rows of kt, ascending; rows whose value is not finite are left out, as the energy
/// of the last row of a run that was stopped) over the window chosen from the motion's evidence. Never
/// throws.
Trend measure_trend(std::span<const double> kt, std::span<const double> values, const MotionEvidence& motion,
                    const TrendSettings& settings);

/// The verdict of a run: steady when the energy's trend was judged and is within its limit, the roughness's
/// trend is within its limit (where the run has a roughness: diagnostics written before it had none) and
/// the mesh does not distort.
struct Steadiness {
    Trend energy;
    Trend roughness;
    MeshDrift mesh;
    bool judged = false; ///< the energy's trend was judged
    bool steady = false;
};

/// `roughness` empty: a run without the column, judged by its energy and mesh alone.
Steadiness judge_steadiness(std::span<const double> kt, std::span<const double> energy,
                            std::span<const double> max_area_change, std::span<const double> roughness,
                            const MotionEvidence& motion);

/// The motion's evidence with the verdict applied: a shape that looks steady (steady tank-treading) on a
/// run that is not becomes "tank-treading, not steady", with the figure in the note. Other modes are kept:
/// they describe the motion, and the verdict stands beside them.
MotionEvidence with_steadiness(MotionEvidence motion, const Steadiness& steadiness);

/// One line for the summary: "steadiness: steady (...)" or "steadiness: not steady: ...", with the figures.
std::string describe(const Steadiness& steadiness);

} // namespace capsim::coupler
