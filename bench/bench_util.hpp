#pragma once
// Small helpers the benchmarks share: a clock, the machine's load (printed beside every figure, since
// other work on a 2-core machine lowers them all) and the median of repeated timings.

#include <algorithm>
#include <chrono>
#include <fstream>
#include <string>
#include <vector>

namespace capsim::bench {

/// Seconds on the steady clock.
inline double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// The three load averages of /proc/loadavg, "1.02 0.87 0.60".
inline std::string load_average() {
    std::ifstream in("/proc/loadavg");
    std::string a, b, c;
    in >> a >> b >> c;
    return a + " " + b + " " + c;
}

inline double median(std::vector<double> values) {
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2),
                     values.end());
    return values[values.size() / 2];
}

} // namespace capsim::bench
