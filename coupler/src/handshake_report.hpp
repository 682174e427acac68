#pragma once
// What the coupler's log says the handshake agreed (coupler_run.cpp calls it once, after every setup): the
// fluid's ranks, each participant's solver, the fluid's storage precision, the data path and doorbell of
// each link, and a participant that keeps no state of its own.

#include "capsim/coupler/fluid_ranks.hpp"
#include "capsim/coupler/participant_links.hpp"

#include <ostream>
#include <string>
#include <vector>

namespace capsim::coupler::detail {

struct HandshakeOutcome {
    FluidRanks fluid_ranks;             ///< as the fluid's ready reports them
    std::string fluid_precision;        ///< the populations' storage, as the fluid's ready reports it
    bool fluid_chose_precision = false; ///< the case left it to the fluid (numerics.precision = "fluid")
    bool restart = false;
};

/// Writes the lines to `out`; `links` in the coupler's order, the fluid's last.
void report_handshake(std::ostream& out, const std::vector<protocol::ParticipantLink*>& links,
                      const LinkFactory& factory, const HandshakeOutcome& outcome);

} // namespace capsim::coupler::detail
