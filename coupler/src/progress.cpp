#include "capsim/coupler/progress.hpp"

#include "capsim/core/angles.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>

namespace capsim::coupler {

std::string format_duration(double seconds) {
    const auto s = static_cast<long long>(std::llround(std::max(0.0, seconds)));
    char text[32];
    if (s >= 3600) {
        std::snprintf(text, sizeof text, "%lldh%02lldm", s / 3600, (s / 60) % 60);
    } else if (s >= 60) {
        std::snprintf(text, sizeof text, "%lldm%02llds", s / 60, s % 60);
    } else {
        std::snprintf(text, sizeof text, "%llds", s);
    }
    return text;
}

Progress::Progress(std::int64_t total_steps, double lattice_nodes, double interval_seconds,
                   std::int64_t first_step)
    : total_(total_steps)
    , first_(first_step)
    , lattice_nodes_(lattice_nodes)
    , interval_(interval_seconds)
    , start_(Clock::now())
    , last_print_(start_) {}

std::string Progress::line(std::int64_t steps_done, double kt, double taylor_D, double inclination) const {
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    const double rate = elapsed > 0 ? static_cast<double>(steps_done - first_) / elapsed : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total_ - steps_done) / rate : 0.0;
    char text[256];
    std::snprintf(text, sizeof text,
                  "step %lld/%lld  kt %.3f  D %.4f  theta %.1f deg  %.0f steps/s  %.1f MLUPS  ETA %s",
                  static_cast<long long>(steps_done), static_cast<long long>(total_), kt, taylor_D,
                  degrees(inclination), rate, rate * lattice_nodes_ / 1e6, format_duration(eta).c_str());
    return text;
}

void Progress::update(std::int64_t steps_done, double kt, double taylor_D, double inclination) {
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_print_).count() < interval_ && steps_done < total_) {
        return;
    }
    last_print_ = now;
    std::cout << line(steps_done, kt, taylor_D, inclination) << std::endl;
}

} // namespace capsim::coupler
