#include "observers.hpp"

#include "capsim/protocol/control_messages.hpp"

#include <filesystem>
#include <vector>

namespace capsim::coupler::detail {

namespace {

class FluidFields final : public RunObserver {
public:
    FluidFields(RunOutputs& outputs, protocol::ParticipantLink& fluid, std::int64_t every, std::int64_t steps,
                double shear_rate)
        : outputs_(outputs)
        , fluid_(fluid)
        , every_(every)
        , steps_(steps)
        , shear_rate_(shear_rate) {}

    bool due(std::int64_t n) const override { return (n + 1) % every_ == 0 || n + 1 == steps_; }
    void after_step(const StepState& state) override {
        // The fluid's state after step n belongs to time n + 1.
        const std::int64_t n = state.step + 1;
        const auto file = outputs_.fluid_file(n);
        const protocol::Message ack = fluid_.control(
            protocol::ControlRequest{protocol::MessageType::output, n, file.string(), {}}.write());
        // The fluid names the files it wrote, coarsest block first.
        const std::vector<std::filesystem::path> files = protocol::OutputAck::read(ack, file).files;
        for (std::size_t b = 0; b < files.size(); ++b) {
            outputs_.add_fluid_file(static_cast<double>(n) * shear_rate_, files[b], b);
        }
    }

private:
    RunOutputs& outputs_;
    protocol::ParticipantLink& fluid_;
    std::int64_t every_;
    std::int64_t steps_;
    double shear_rate_;
};

} // namespace

std::unique_ptr<RunObserver> make_fluid_fields(RunOutputs& outputs, protocol::ParticipantLink& fluid,
                                               std::int64_t every, std::int64_t steps, double shear_rate) {
    return std::make_unique<FluidFields>(outputs, fluid, every, steps, shear_rate);
}

} // namespace capsim::coupler::detail
