#pragma once
// How a message differs from its recorded counterpart, array by array and numeric attribute by attribute.

#include "capsim/protocol/message.hpp"

#include <string>
#include <vector>

namespace capsim::replay {

struct Tolerance {
    double rtol = 0.0; ///< an element differs when |got - recorded| > atol + rtol |recorded|
    double atol = 0.0;
};

struct Difference {
    std::string name;     ///< the array, or "@" and the attribute
    double max_abs = 0.0; ///< largest |got - recorded|
    double max_rel = 0.0; ///< max_abs over the largest |recorded| of the array (0 when both are 0)
    bool beyond = false;  ///< some element differs beyond the tolerance
    std::string problem;  ///< missing, another shape, not a number: the difference is not a number
};

/// Every array and numeric attribute of `recorded`, compared with the same in `got`; attributes whose key
/// ends in "_seconds" (timings) are left out.
std::vector<Difference> compare(const protocol::Message& got, const protocol::Message& recorded,
                                Tolerance tol);

/// "forces abs 1.2e-17 rel 3e-16; @energy abs 0 rel 0", with "BEYOND" marks.
std::string describe(const std::vector<Difference>& differences);

bool any_beyond(const std::vector<Difference>& differences);

} // namespace capsim::replay
