#pragma once
// The run's own LinkFactory: one bound endpoint per role for participant processes that the launcher
// starts from the launch files (participant_endpoints.hpp), with the case's receive timeout.

#include "participant_endpoints.hpp"

#include "capsim/coupler/participant_links.hpp"

#include <deque>
#include <filesystem>
#include <memory>

namespace capsim::coupler::detail {

std::unique_ptr<LinkFactory> make_socket_links(const CaseConfig& config,
                                               const std::filesystem::path& run_dir);

} // namespace capsim::coupler::detail
