#include "capsim/coupler/membrane_participants.hpp"

#include "capsim/core/error.hpp"
#include "capsim/protocol/role.hpp"

#include <algorithm>

namespace capsim::coupler {

const std::string& capsule_solver(const CaseConfig& config, const CapsuleConfig& capsule) {
    return capsule.solver.empty() ? config.membrane_solver.solver : capsule.solver;
}

std::vector<MembranePart> membrane_parts(const CaseConfig& config) {
    const auto list = config.capsule_list();
    std::vector<std::string> solvers; // in the order of first appearance
    for (const CapsuleConfig& capsule : list) {
        const std::string& solver = capsule_solver(config, capsule);
        if (std::find(solvers.begin(), solvers.end(), solver) == solvers.end()) {
            solvers.push_back(solver);
        }
    }
    std::vector<MembranePart> parts;
    for (const std::string& solver : solvers) {
        std::vector<std::size_t> of_solver;
        for (std::size_t c = 0; c < list.size(); ++c) {
            if (capsule_solver(config, list[c]) == solver) {
                of_solver.push_back(c);
            }
        }
        // K parts as even as can be, the first ones the larger: part j holds [j n / K, (j + 1) n / K).
        const std::size_t n = of_solver.size();
        const std::size_t k =
            std::min<std::size_t>(n, static_cast<std::size_t>(config.membrane_solver.processes));
        for (std::size_t j = 0; j < k; ++j) {
            MembranePart part;
            part.role = protocol::membrane_instance_name(parts.size());
            part.solver = solver;
            part.capsules.assign(of_solver.begin() + static_cast<std::ptrdiff_t>(j * n / k),
                                 of_solver.begin() + static_cast<std::ptrdiff_t>((j + 1) * n / k));
            parts.push_back(std::move(part));
        }
    }
    return parts;
}

MembranePart membrane_part(const CaseConfig& config, const std::string& role) {
    for (MembranePart& part : membrane_parts(config)) {
        if (part.role == role) {
            return part;
        }
    }
    fail("the case has no membrane participant '" + role + "'");
}

} // namespace capsim::coupler
