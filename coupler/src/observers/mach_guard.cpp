#include "observers.hpp"

#include "capsim/core/error.hpp"

namespace capsim::coupler::detail {

namespace {

class MachGuard final : public RunObserver {
public:
    explicit MachGuard(double wall_mach)
        : wall_mach_(wall_mach) {}
    bool due(std::int64_t /*n*/) const override { return true; }
    void after_step(const StepState& state) override {
        const auto& mach = state.fluid->max_mach;
        if (!mach) {
            return; // a fluid that reports no Mach number is not guarded
        }
        CAPSIM_VERIFY(*mach <= max_mach_allowed,
                      "the fluid's Mach number reached "
                          << *mach << " at step " << state.step << " (limit " << max_mach_allowed
                          << "): the lattice Boltzmann solution is no longer valid. The walls move at Mach "
                          << wall_mach_
                          << (*mach > 2 * wall_mach_
                                  ? ": a local speed far above theirs comes from an unstable "
                                    "membrane (one too stiff for the time step: raise "
                                    "capsule.G)"
                                  : ": lower flow.Re or numerics.tau, or raise "
                                    "numerics.radius"));
    }

private:
    double wall_mach_;
};

} // namespace

std::unique_ptr<RunObserver> make_mach_guard(double wall_mach) {
    return std::make_unique<MachGuard>(wall_mach);
}

} // namespace capsim::coupler::detail
