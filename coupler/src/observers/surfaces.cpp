#include "observers.hpp"

#include "capsim/membrane/diagnostics.hpp"

namespace capsim::coupler::detail {

namespace {

class Surfaces final : public RunObserver {
public:
    Surfaces(RunOutputs& outputs, const membrane::TriangleMesh& reference, std::int64_t every,
             std::int64_t steps)
        : outputs_(outputs)
        , reference_(reference)
        , every_(every)
        , steps_(steps)
        , area_change_(reference.triangle_count(), 0.0) {}

    bool due(std::int64_t n) const override { return every_ > 0 && (n % every_ == 0 || n + 1 == steps_); }
    bool wants_tensions(std::int64_t n) const override { return due(n); }
    void after_step(const StepState& state) override {
        membrane::element_area_changes(reference_.nodes, state.positions, reference_.triangles, area_change_);
        outputs_.write_surface(state.step, state.kt, state.positions, reference_.triangles,
                               state.fluid->velocities, state.membrane->forces, state.membrane->tensions,
                               area_change_);
    }

private:
    RunOutputs& outputs_;
    const membrane::TriangleMesh& reference_;
    std::int64_t every_;
    std::int64_t steps_;
    std::vector<double> area_change_;
};

} // namespace

std::unique_ptr<RunObserver> make_surfaces(RunOutputs& outputs, const membrane::TriangleMesh& reference,
                                           std::int64_t every, std::int64_t steps) {
    return std::make_unique<Surfaces>(outputs, reference, every, steps);
}

} // namespace capsim::coupler::detail
