#include "handshake_report.hpp"

#include "capsim/protocol/session.hpp"

namespace capsim::coupler::detail {

namespace {

/// "the membrane and the fluid": the roles of the links for which `holds` is true; empty for none.
template <class Predicate>
std::string roles_where(const std::vector<protocol::ParticipantLink*>& links, Predicate holds) {
    std::string roles;
    for (const protocol::ParticipantLink* link : links) {
        if (holds(*link)) {
            roles.append(roles.empty() ? "the " : " and the ").append(link->role());
        }
    }
    return roles;
}

} // namespace

void report_handshake(std::ostream& out, const std::vector<protocol::ParticipantLink*>& links,
                      const LinkFactory& factory, const HandshakeOutcome& outcome) {
    if (outcome.fluid_ranks.ranks > 1) {
        out << "capsim-coupler: the fluid runs on " << outcome.fluid_ranks.ranks << " MPI ranks, rank grid "
            << rank_grid_text(outcome.fluid_ranks) << "\n";
    }
    for (const protocol::ParticipantLink* link : links) { // "membrane: ...; fluid: ..." with one membrane
        out << (link == links.front() ? "" : "; ") << link->role() << ": " << link->identity().solver << " "
            << link->identity().version;
    }
    out << ", its populations in " << outcome.fluid_precision << " precision"
        << (outcome.fluid_chose_precision ? " (the fluid's choice)\n" : "\n");
    const std::string shared = roles_where(links, [&](const auto& link) { return factory.sharing(link); });
    const std::string rung = roles_where(links, [&](const auto& link) { return factory.ringing(link); });
    if (!shared.empty()) {
        out << "capsim-coupler: the step arrays of " << shared << " go through shared memory\n";
    }
    if (!rung.empty()) {
        out << "capsim-coupler: the steps of " << rung
            << " go whole through their segments, each reader woken by a futex doorbell\n";
    }
    for (const protocol::ParticipantLink* link : links) {
        const auto& id = link->identity();
        if (!outcome.restart && !protocol::has_capability(id, protocol::capability_checkpoint) &&
            !protocol::has_capability(id, protocol::capability_stateless)) {
            out << "capsim-coupler: the " << link->role() << " (" << id.solver
                << ") neither keeps checkpoints nor says it is stateless: the checkpoints hold the "
                   "coupler's state and the other participant's, and a restart gives the "
                << link->role() << " its setup alone\n";
        }
    }
}

} // namespace capsim::coupler::detail
