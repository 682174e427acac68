#include "observers.hpp"

#include "capsim/membrane/diagnostics.hpp"

namespace capsim::coupler::detail {

namespace {

class Surfaces final : public RunObserver {
public:
    Surfaces(RunOutputs& outputs, const CapsuleSet& capsules, std::int64_t every, std::int64_t steps)
        : outputs_(outputs)
        , reference_(capsules.combined())
        , every_(every)
        , steps_(steps)
        , area_change_(reference_.triangle_count(), 0.0) {
        // Several capsules in one data set: each element says whose it is (ParaView's Threshold parts them).
        for (std::size_t c = 0; c < capsules.size() && capsules.size() > 1; ++c) {
            capsule_of_triangle_.resize(capsules.triangle_offset(c + 1), static_cast<double>(c));
        }
    }

    bool due(std::int64_t n) const override { return every_ > 0 && (n % every_ == 0 || n + 1 == steps_); }
    bool wants_tensions(std::int64_t n) const override { return due(n); }
    void after_step(const StepState& state) override {
        membrane::element_area_changes(reference_.nodes, state.positions, reference_.triangles, area_change_);
        outputs_.write_surface(state.step, state.kt, state.positions, reference_.triangles,
                               state.fluid->velocities, state.membrane->forces, state.membrane->tensions,
                               area_change_, capsule_of_triangle_);
    }

private:
    RunOutputs& outputs_;
    const membrane::TriangleMesh& reference_;
    std::int64_t every_;
    std::int64_t steps_;
    std::vector<double> area_change_;
    std::vector<double> capsule_of_triangle_; ///< empty for one capsule
};

} // namespace

std::unique_ptr<RunObserver> make_surfaces(RunOutputs& outputs, const CapsuleSet& capsules,
                                           std::int64_t every, std::int64_t steps) {
    return std::make_unique<Surfaces>(outputs, capsules, every, steps);
}

} // namespace capsim::coupler::detail
