#include "capsim/recording/last_steps.hpp"

#include "capsim/core/error.hpp"
#include "capsim/recording/schedule.hpp"

#include <cstdio>
#include <iterator>
#include <string>

namespace capsim::recording {

namespace {

std::string mib(double bytes) {
    const char* units[] = {"MiB", "GiB", "TiB"};
    double value = bytes / (1024.0 * 1024.0);
    std::size_t unit = 0;
    while (value >= 1024.0 && unit + 1 < std::size(units)) {
        value /= 1024.0;
        ++unit;
    }
    char text[32];
    std::snprintf(text, sizeof text, "%.4g %s", value, units[unit]);
    return text;
}

} // namespace

std::int64_t recorded_step_bytes(std::int64_t node_count) {
    constexpr std::int64_t arrays = 5;
    return arrays * node_count * 3 * static_cast<std::int64_t>(sizeof(double));
}

void verify_last_steps_fit(const RecordSchedule& schedule, std::int64_t node_count,
                           const std::optional<std::filesystem::path>& folder) {
    if (!schedule.enabled || schedule.last <= 0 || node_count <= 0) {
        return;
    }
    const std::int64_t per_step = recorded_step_bytes(node_count);
    const double total = static_cast<double>(per_step) * schedule.last;
    const auto refuse = [&](const std::string& limit, std::int64_t limit_bytes) {
        const std::int64_t fits = limit_bytes / per_step;
        fail("record.last = " + std::to_string(schedule.last) + " keeps the last " +
             std::to_string(schedule.last) + " steps of " + std::to_string(node_count) + " nodes (" +
             mib(static_cast<double>(per_step)) +
             " per step: five arrays of N x 3 float64) in memory until the "
             "run ends, " +
             mib(total) + ", more than " + limit + ": make record.last at most " + std::to_string(fits) +
             ", or record a window of steps (record.window), which is written as it goes");
    };
    if (total > static_cast<double>(last_steps_budget_bytes)) {
        refuse(
            mib(static_cast<double>(last_steps_budget_bytes)) +
                " (what a stop writes within its 5 s: the last steps are written at the end, also when the "
                "run is stopped)",
            last_steps_budget_bytes);
    }
    if (folder) {
        std::error_code error;
        const std::filesystem::space_info space = std::filesystem::space(*folder, error);
        if (!error && total > static_cast<double>(space.available)) {
            refuse("the " + mib(static_cast<double>(space.available)) + " free on the disk of " +
                       folder->string(),
                   static_cast<std::int64_t>(space.available));
        }
    }
}

} // namespace capsim::recording
