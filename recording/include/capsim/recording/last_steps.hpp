#pragma once
// The bound on the recording's last steps (record.last, docs/case-file.md): they are kept in memory until
// the run ends and written then, also when it is stopped, so their size is checked before the run starts
// against a fixed budget (what the stop can write within its 5 s, docs/running.md) and the free disk.

#include <cstdint>
#include <filesystem>
#include <optional>

namespace capsim::recording {

struct RecordSchedule;

/// The most bytes the last steps may hold in memory: written at a stop, compressed, they must fit its 5 s
/// bound on a loaded machine (measured from Ctrl-C to the end of every process on two cores: 234 MiB 4 s
/// and 117 MiB 2.8 s alone, 117 MiB over 5 s beside the test suite; 64 MiB leaves room for that).
inline constexpr std::int64_t last_steps_budget_bytes = std::int64_t{64} << 20;

/// What one recorded step of a capsule of `node_count` nodes holds: the five N x 3 float64 arrays of the
/// exchange (the positions to the membrane, its forces, the positions and forces to the fluid, its
/// velocities), the most of them a step's messages carry but for the tensions of a surface step.
std::int64_t recorded_step_bytes(std::int64_t node_count);

/// Throws capsim::Error when `schedule.last` steps do not fit the budget or, given the run folder
/// `folder`, the free space of its disk; the message names record.last, the node count, the bytes per
/// step, the total, the budget or the free space, and the largest record.last that fits.
void verify_last_steps_fit(const RecordSchedule& schedule, std::int64_t node_count,
                           const std::optional<std::filesystem::path>& folder);

} // namespace capsim::recording
