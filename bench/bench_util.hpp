#pragma once
// Small helpers the benchmarks share: a clock, the machine's load (printed beside every figure, since
// other work on a 2-core machine lowers them all) and the median of repeated timings.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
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

/// n points on the sphere of `radius` about `centre` (a Fibonacci lattice, node-major X) with small random
/// forces F, like a capsule's membrane in a coupling step.
inline void sphere_nodes(int n, double centre, double radius, std::vector<double>& X,
                         std::vector<double>& F) {
    X.assign(3 * static_cast<std::size_t>(n), 0.0);
    F.assign(X.size(), 0.0);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> f(-1e-6, 1e-6);
    for (int i = 0; i < n; ++i) {
        const double z = 1.0 - 2.0 * (i + 0.5) / n;
        const double r = std::sqrt(1.0 - z * z);
        const double phi = i * std::numbers::pi * (3.0 - std::sqrt(5.0));
        const double p[3] = {r * std::cos(phi), r * std::sin(phi), z};
        for (int a = 0; a < 3; ++a) {
            X[3 * i + a] = centre + radius * p[a];
            F[3 * i + a] = f(rng);
        }
    }
}

} // namespace capsim::bench
