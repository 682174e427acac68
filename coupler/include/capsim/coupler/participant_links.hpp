#pragma once
// Where the coupling loop's participant links come from (docs/architecture.md, the coupling loop).
// CouplerRun asks a LinkFactory for one link per role and never learns how the participant is reached: the
// run's own factory binds sockets for participant processes (participant_endpoints.hpp), and a test can
// give it InProcessLinks, which serve Participant objects in the coupler's process, no socket between.

#include "capsim/coupler/case_config.hpp"
#include "capsim/protocol/in_process_link.hpp"
#include "capsim/protocol/role.hpp"
#include "capsim/protocol/session.hpp"

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <string>

namespace capsim::coupler {

class LinkFactory {
public:
    virtual ~LinkFactory() = default;
    /// The link to the participant called `role` in the run of `config` (a protocol::role_of_instance name:
    /// "membrane", "membrane-2", ..., "fluid"); called once per participant, the membrane participants
    /// first (membrane_participants.hpp), then the fluid. The link lives as long as the factory.
    virtual protocol::ParticipantLink& open(const std::string& role, const CaseConfig& config) = 0;
    /// `setup` as it goes to `link`: a transport may add its own keys (a shared segment over ipc).
    virtual protocol::Message transport_setup(protocol::Message setup,
                                              const protocol::ParticipantLink& /*link*/,
                                              std::size_t /*node_count*/) const {
        return setup;
    }
    /// Whether the step arrays of `link` go through shared memory.
    virtual bool sharing(const protocol::ParticipantLink& /*link*/) const { return false; }
    /// Whether the steps of `link` go whole through its shared segment, rung by its doorbell.
    virtual bool ringing(const protocol::ParticipantLink& /*link*/) const { return false; }
    /// From now on, while the coupler waits for one link, the others hear that it is alive at `*step`.
    virtual void keep_each_other_alive(const std::int64_t* /*step*/) {}
    /// Before the first step: from now on a stop signal lets the step under way finish and the stop's
    /// checkpoint be written (the links wait out the coupler's stop grace); before it, the run stops at once.
    virtual void steps_begin() {}
    /// At the end of the run, before the participants are told to stop. Never throws.
    virtual void release() noexcept {}
};

/// Participants in the coupler's own process: each participant, by its role's name ("membrane",
/// "membrane-2", "fluid"), served by a Participant object (which must outlive the factory) through a
/// protocol::InProcessLink.
class InProcessLinks final : public LinkFactory {
public:
    explicit InProcessLinks(std::map<std::string, protocol::Participant*> participants)
        : participants_(std::move(participants)) {}
    protocol::ParticipantLink& open(const std::string& role, const CaseConfig& config) override;

private:
    std::map<std::string, protocol::Participant*> participants_;
    std::deque<protocol::InProcessLink> links_;
};

} // namespace capsim::coupler
