// The block sets (block_set.hpp): one block, and the two-level lattice.

#include "capsim/fluid/block_set.hpp"

#include <chrono>

namespace capsim::fluid {

SingleBlockSet::SingleBlockSet(const BlockGeometry& geometry, const BlockFaces& faces, double tau,
                               int threads, PopulationPrecision precision)
    : block_(geometry, faces, tau, threads, precision)
    , fills_(default_fills(faces)) {
    blocks_ = {&block_};
}

void SingleBlockSet::initialize(const std::function<FlowState(const std::array<double, 3>&)>& state) {
    initialize_flow(block_, state);
}

StepSummary SingleBlockSet::advance(const std::uint8_t* forced_rows, BlockSetTimes& times) {
    const auto start = std::chrono::steady_clock::now();
    // The faces wrap in the kernel's gather (PeriodicLayout::in_kernel) or are walls: the fills give the
    // step nothing to store or capture.
    const StepFill fill = fill_before_step(fills_, block_);
    const StepSummary summary =
        collide_stream(block_, true, forced_rows, fill.capture, fill.overlay, fill.overlay_set);
    fill_after_step(fills_, block_);
    times.lattice = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return summary;
}

TwoLevelBlockSet::TwoLevelBlockSet(const BlockGeometry& coarse, const BlockFaces& coarse_faces,
                                   double tau_fine, const RefinementBox& box, int threads,
                                   PopulationPrecision precision)
    : lattice_(coarse, coarse_faces, tau_fine, box, threads, precision) {
    blocks_ = {&lattice_.coarse(), &lattice_.fine()};
}

std::string TwoLevelBlockSet::finest_context() const {
    return " (the fine block of the refinement box " + describe(lattice_.box()) + ")";
}

void TwoLevelBlockSet::initialize(const std::function<FlowState(const std::array<double, 3>&)>& state) {
    lattice_.initialize(state);
}

StepSummary TwoLevelBlockSet::advance(const std::uint8_t* forced_rows, BlockSetTimes& times) {
    const InterfaceTimes before = lattice_.times();
    const StepSummary summary = lattice_.advance(true, false, forced_rows);
    const InterfaceTimes& after = lattice_.times();
    times.lattice = after.coarse_step - before.coarse_step + after.fine_step - before.fine_step;
    times.interface = after.interface - before.interface;
    times.ahead = after.ahead - ahead_counted_;
    ahead_counted_ = after.ahead;
    return summary;
}

} // namespace capsim::fluid
