#pragma once
// capsim-replay drive: plays the coupler towards one live participant from a recording, and compares every
// reply with the recorded one.

#include "capsim/replay/compare.hpp"

#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace capsim::replay {

struct DriveOptions {
    std::string recording; ///< exchange.h5
    std::string role;      ///< "membrane", "membrane-K" (protocol::role_of_instance) or "fluid"
    std::string command;   ///< the participant (gets --endpoint ADDRESS); empty: capsim's own, beside us
    std::string endpoint;  ///< bind here and wait for a participant started by someone else; empty: start one
    Tolerance tolerance;
    /// Setup attributes multiplied by a factor before sending (e.g. modulus_E by 1.01): a perturbed
    /// participant, which drive must catch.
    std::vector<std::pair<std::string, double>> perturb;
    /// Steps beyond the first gap in the recording are skipped for a participant with state (the fluid:
    /// the steps in between would have changed it); true: compare them anyway (a stateless participant).
    bool all_steps = false;
    double receive_timeout = 30.0;
};

/// Runs the drive; prints per step the largest differences to `out`. Returns 0 when every reply is within
/// the tolerance, 1 when one is beyond it (the first such step is named at the end), 2 on an error (a bad
/// recording, a participant that refuses the setup or fails), with the message on `err`.
int drive(const DriveOptions& options, std::ostream& out, std::ostream& err);

} // namespace capsim::replay
