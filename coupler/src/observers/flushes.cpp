// The observers that only flush and close what others write: the run's outputs and the exchange recording.
#include "observers.hpp"

namespace capsim::coupler::detail {

namespace {

class OutputFlushes final : public RunObserver {
public:
    OutputFlushes(RunOutputs& outputs, std::int64_t every)
        : outputs_(outputs)
        , every_(every) {}
    bool due(std::int64_t n) const override { return n % every_ == 0; }
    void after_step(const StepState& /*state*/) override { outputs_.flush(); }
    void flush() override { outputs_.flush(); }
    void close() override { outputs_.close(); }

private:
    RunOutputs& outputs_;
    std::int64_t every_;
};

class RecordingFlushes final : public RunObserver {
public:
    explicit RecordingFlushes(recording::ExchangeRecording& recording)
        : recording_(recording) {}
    bool due(std::int64_t /*n*/) const override { return false; } // the recorded links write the steps
    void after_step(const StepState& /*state*/) override {}
    void flush() override { recording_.flush(); }
    void close() override { recording_.close(); }

private:
    recording::ExchangeRecording& recording_;
};

class ProgressLine final : public RunObserver {
public:
    ProgressLine(Progress progress, const DiagnosticRows& rows)
        : progress_(std::move(progress))
        , rows_(rows) {}
    bool due(std::int64_t /*n*/) const override { return !rows_.last_rows().empty(); }
    void after_step(const StepState& state) override {
        const DiagnosticRow& row = rows_.last_rows().front(); // of several capsules, the first's
        progress_.update(state.step + 1, row.kt, row.taylor_D, row.inclination);
    }

private:
    Progress progress_;
    const DiagnosticRows& rows_;
};

} // namespace

std::unique_ptr<RunObserver> make_output_flushes(RunOutputs& outputs, std::int64_t every) {
    return std::make_unique<OutputFlushes>(outputs, every);
}

std::unique_ptr<RunObserver> make_recording_flushes(recording::ExchangeRecording& recording) {
    return std::make_unique<RecordingFlushes>(recording);
}

std::unique_ptr<RunObserver> make_progress(Progress progress, const DiagnosticRows& rows) {
    return std::make_unique<ProgressLine>(std::move(progress), rows);
}

} // namespace capsim::coupler::detail
