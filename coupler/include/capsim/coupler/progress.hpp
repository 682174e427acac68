#pragma once
// The live progress line of a run, printed at most once per interval:
//   step 1234/30720  kt 0.162  D 0.0312  theta 44.1 deg  312 steps/s  9.8 MLUPS  ETA 1m32s

#include <chrono>
#include <cstdint>
#include <string>

namespace capsim::coupler {

class Progress {
public:
    /// A run of `total_steps` that starts (or, restarted, goes on) at `first_step`.
    Progress(std::int64_t total_steps, double lattice_nodes, double interval_seconds,
             std::int64_t first_step = 0);
    /// Prints the line when the interval has passed since the last one (and at the last step).
    void update(std::int64_t steps_done, double kt, double taylor_D, double inclination);
    /// The line for the given state, as update() would print it.
    std::string line(std::int64_t steps_done, double kt, double taylor_D, double inclination) const;

private:
    using Clock = std::chrono::steady_clock;
    std::int64_t total_;
    std::int64_t first_;
    double lattice_nodes_;
    double interval_;
    Clock::time_point start_;
    Clock::time_point last_print_;
};

/// "1h02m", "3m12s", "45s".
std::string format_duration(double seconds);

} // namespace capsim::coupler
