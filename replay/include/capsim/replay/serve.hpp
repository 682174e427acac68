#pragma once
// capsim-replay serve: stands in for one participant by answering from a recording, so that the
// coupler and the other participant run without it. The coupler's setup must be the recorded one (another
// case is refused, naming the attribute); each request is compared with the recorded request, and one that
// differs beyond the tolerance is reported on stderr with its step and array; the reply is the recorded
// reply. Every step the coupler asks for must be in the recording ([record] every = 1).

#include "capsim/protocol/session.hpp"
#include "capsim/recording/recording.hpp"
#include "capsim/replay/compare.hpp"

#include <map>
#include <string>

namespace capsim::replay {

class ReplayedParticipant final : public protocol::Participant {
public:
    ReplayedParticipant(const std::string& recording, std::string role, Tolerance tolerance);

    protocol::ParticipantIdentity identity() const override;
    protocol::Message setup(const protocol::Message& setup) override;
    void step(const protocol::Message& request, protocol::Message& reply,
              protocol::StepContext& context) override;

    /// Requests that differed beyond the tolerance so far.
    int differing_requests() const { return differing_; }

private:
    recording::Recording recording_;
    std::string role_;
    Tolerance tolerance_;
    std::map<std::int64_t, std::size_t> index_; // step -> recorded row
    int differing_ = 0;
};

} // namespace capsim::replay
