#include "capsim/replay/serve.hpp"

#include "capsim/core/error.hpp"

#include <algorithm>
#include <iostream>

namespace capsim::replay {

ReplayedParticipant::ReplayedParticipant(const std::string& recording, std::string role, Tolerance tolerance)
    : recording_(recording)
    , role_(std::move(role))
    , tolerance_(tolerance) {
    const auto roles = recording_.roles();
    CAPSIM_VERIFY(std::find(roles.begin(), roles.end(), role_) != roles.end(),
                  "the recording " << recording << " has no " << role_);
    const auto& steps = recording_.steps(role_);
    for (std::size_t i = 0; i < steps.size(); ++i) {
        index_.emplace(steps[i], i);
    }
}

protocol::ParticipantIdentity ReplayedParticipant::identity() const {
    protocol::ParticipantIdentity identity = protocol::read_hello(recording_.handshake(role_, "hello"));
    identity.version += ", replayed from " + recording_.path();
    identity.capabilities.clear(); // a stand-in writes no output and keeps no checkpoints
    return identity;
}

protocol::Message ReplayedParticipant::setup(const protocol::Message& setup) {
    const protocol::Message recorded = recording_.handshake(role_, "setup");
    // The same case as recorded, or nothing: a text that differs (the law, the topology hash) or a number
    // or array beyond the tolerance names itself.
    for (const auto& [key, value] : recorded.attributes()) {
        CAPSIM_VERIFY(setup.has(key), "the coupler's setup has no '" << key << "', which the recording "
                                                                     << recording_.path() << " has");
    }
    const auto differences = compare(setup, recorded, tolerance_);
    for (const auto& d : differences) {
        CAPSIM_VERIFY(!d.beyond, "the coupler's setup differs from the one recorded in "
                                     << recording_.path() << " (another case?): " << describe({d}));
    }
    for (const auto& [key, value] : recorded.attributes()) {
        CAPSIM_VERIFY(protocol::parse_number(value).has_value() || setup.text(key) == value,
                      "the coupler's setup has " << key << " = '" << setup.text(key) << "', the recording "
                                                 << recording_.path() << " has '" << value
                                                 << "' (another case?)");
    }
    protocol::Message ready = recording_.handshake(role_, "ready");
    return ready;
}

void ReplayedParticipant::step(const protocol::Message& request, protocol::Message& reply,
                               protocol::StepContext&) {
    const auto found = index_.find(request.step());
    CAPSIM_VERIFY(found != index_.end(),
                  "step " << request.step() << " is not in the recording " << recording_.path()
                          << " (it holds " << index_.size() << " steps of the " << role_
                          << "; to stand in for a whole run, record it with [record] every = 1)");
    const auto differences = compare(request, recording_.request(role_, found->second), tolerance_);
    if (any_beyond(differences)) {
        ++differing_;
        std::cerr << "capsim-replay serve: the request of step " << request.step()
                  << " differs from the recorded one: " << describe(differences) << "\n";
    }
    const protocol::Message recorded = recording_.reply(role_, found->second);
    for (const auto& [key, value] : recorded.attributes()) {
        reply.set(key, value);
    }
    for (const protocol::Array& a : recorded.arrays()) {
        reply.add(a);
    }
}

} // namespace capsim::replay
