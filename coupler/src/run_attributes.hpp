#pragma once
// What diagnostics.h5 says of its run as attributes (docs/running.md, "The run folder"): the derived numbers,
// the capsules, the solvers of every participant, the fluid's ranks.

#include "capsim/coupler/capsule_set.hpp"
#include "capsim/coupler/case_config.hpp"
#include "capsim/coupler/derived_parameters.hpp"
#include "capsim/coupler/fluid_ranks.hpp"
#include "capsim/protocol/session.hpp"

#include <span>
#include <string>
#include <utility>
#include <vector>

namespace capsim::coupler::detail {

/// The numbers: the lattice's, the flow's, of several capsules the first one's law constants, and the
/// fluid's MPI ranks as it reported them.
std::vector<std::pair<std::string, double>> run_numbers(const CaseConfig& config,
                                                        const DerivedParameters& derived,
                                                        const CapsuleSet& capsules, const FluidRanks& ranks);

/// The texts: the case, the capsules' names, the numerics' choices and the solvers of the `membranes`
/// participants (in their order) and of the fluid `f`, and the rank grid and the storage `precision` the
/// fluid reported.
std::vector<std::pair<std::string, std::string>>
run_texts(const CaseConfig& config, const CapsuleSet& capsules,
          std::span<const protocol::ParticipantIdentity* const> membranes,
          const protocol::ParticipantIdentity& f, const FluidRanks& ranks, const std::string& precision);

} // namespace capsim::coupler::detail
