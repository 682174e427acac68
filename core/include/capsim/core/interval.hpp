#pragma once
// A closed interval of the case file ([lower, upper], or "none"): the fine block's extent in units of a, the
// steps a recording keeps.

namespace capsim {

struct Interval {
    bool enabled = false;
    double lower = 0.0;
    double upper = 0.0;
};

} // namespace capsim
