#include "socket_links.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/names.hpp"
#include "capsim/coupler/membrane_participants.hpp"
#include "capsim/protocol/run_contract.hpp"

#include <chrono>
#include <cmath>

namespace capsim::coupler {

protocol::ParticipantLink& InProcessLinks::open(const std::string& role, const CaseConfig& /*config*/) {
    const auto found = participants_.find(role);
    CAPSIM_VERIFY(found != participants_.end() && found->second != nullptr,
                  "no in-process participant for the role " << role);
    return links_.emplace_back(*found->second, role);
}

namespace detail {

namespace {

class SocketLinks final : public LinkFactory {
public:
    SocketLinks(const CaseConfig& config, const std::filesystem::path& run_dir)
        : endpoints_(config.transport, run_dir, membrane_parts(config).back().role) {
        options_.receive_timeout =
            std::chrono::milliseconds(std::llround(config.transport.receive_timeout * 1000));
        // Until the first step a stop signal stops the run at once: there is no step to finish and nothing
        // to checkpoint (steps_begin).
        options_.stop_grace = std::chrono::milliseconds(0);
    }

    void steps_begin() override {
        // After a stop signal the step under way is finished and a checkpoint written before the run stops.
        for (protocol::CouplerLink& link : links_) {
            link.endpoint().set_stop_grace(protocol::run_contract::coupler_stop_grace);
        }
    }

    protocol::ParticipantLink& open(const std::string& role, const CaseConfig& config) override {
        if (protocol::role_of_instance(role) == protocol::Role::membrane) {
            // Each membrane participant runs its capsules' solver; a case's own program plays every one.
            const auto& solver =
                entry_named(membrane_solvers, "membrane solver", membrane_part(config, role).solver);
            return links_.emplace_back(
                endpoints_.bind(role, options_, config.membrane.command, solver.program));
        }
        return links_.emplace_back(
            endpoints_.bind(role, options_, config.fluid.command, "capsim-fluid", config.fluid_ranks.ranks));
    }

    protocol::Message transport_setup(protocol::Message setup, const protocol::ParticipantLink& link,
                                      std::size_t node_count) const override {
        return endpoints_.offer_shared_memory(std::move(setup), link, node_count);
    }

    bool sharing(const protocol::ParticipantLink& link) const override { return endpoints_.sharing(link); }
    bool ringing(const protocol::ParticipantLink& link) const override { return endpoints_.ringing(link); }

    void keep_each_other_alive(const std::int64_t* step) override {
        for (protocol::CouplerLink& waiting : links_) {
            waiting.endpoint().set_idle_task([this, &waiting, step] {
                for (protocol::CouplerLink& other : links_) {
                    if (&other != &waiting) {
                        other.keep_alive(*step);
                    }
                }
            });
        }
    }

    void release() noexcept override { endpoints_.remove_keys(); }

private:
    ParticipantEndpoints endpoints_;
    protocol::EndpointOptions options_;
    std::deque<protocol::CouplerLink> links_;
};

} // namespace

std::unique_ptr<LinkFactory> make_socket_links(const CaseConfig& config,
                                               const std::filesystem::path& run_dir) {
    return std::make_unique<SocketLinks>(config, run_dir);
}

} // namespace detail

} // namespace capsim::coupler
