#pragma once
// Which membrane participant computes which capsules (docs/architecture.md, "Several membrane
// participants"; PROTOCOL.md §6). Each capsule's solver is its own `solver` key or [membrane] solver; the
// capsules are grouped by solver, the solvers in the order in which the case's capsules first name them,
// and each solver's capsules are split into [membrane] processes parts, contiguously in the case's order (at
// most one part per capsule). The parts are the membrane participants, named by
// protocol::membrane_instance_name in that order: a case of one solver and one process has the single
// participant "membrane" computing every capsule, as before there were several.

#include "capsim/coupler/case_config.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace capsim::coupler {

struct MembranePart {
    std::string role;                  ///< "membrane", "membrane-2", ...
    std::string solver;                ///< a name of membrane_solvers
    std::vector<std::size_t> capsules; ///< indices into the case's capsule_list(), ascending
};

/// The solver that computes `capsule` of `config`.
const std::string& capsule_solver(const CaseConfig& config, const CapsuleConfig& capsule);

/// The membrane participants of `config`, never empty.
std::vector<MembranePart> membrane_parts(const CaseConfig& config);

/// The membrane part named `role` of `config`; throws capsim::Error for a role the case has not.
MembranePart membrane_part(const CaseConfig& config, const std::string& role);

} // namespace capsim::coupler
