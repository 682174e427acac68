#pragma once
// Which steps an exchange recording keeps (the case's [record] table, docs/case-file.md).

#include "capsim/core/interval.hpp"

#include <cstdint>

namespace capsim::recording {

/// A step is recorded when any rule takes it.
struct RecordSchedule {
    bool enabled = true;
    int first = 100;      ///< the steps 0 .. first - 1
    int every = 1000;     ///< every step n with n % every == 0; 0: none
    int last = 0;         ///< the last steps of the run (kept in memory, written at its end)
    Interval window;      ///< the steps in [lower, upper]; none
    int flush_every = 10; ///< recorded steps between flushes of exchange.h5
};

/// True when the schedule records `step` by its first, every or window rule (the last steps of a run are
/// ExchangeRecording's to keep).
bool recorded_step(const RecordSchedule& schedule, std::int64_t step);

} // namespace capsim::recording
