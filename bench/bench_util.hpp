#pragma once
// Small helpers the benchmarks share: a clock, the machine's load (printed beside every figure, since
// other work on a 2-core machine lowers them all), the median of repeated timings, and the verdicts on the
// goals with the exit status they give under --require-goals.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <string_view>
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

/// The verdicts on a benchmark's goals. Each printed goal takes its "met" or "NOT MET" from verdict(); by
/// default a benchmark exits 0 whatever they say (a 2-core machine shared with other work cannot meet some
/// goals, and the figures are worth having all the same); with --require-goals on its command line it
/// exits 1 when any goal was not met, for CI. One per process: goals().
class Goals {
public:
    /// Takes --require-goals out of the command line (the benchmark parses the rest).
    void take_flag(int& argc, char** argv) {
        int kept = 1;
        for (int i = 1; i < argc; ++i) {
            if (std::string_view(argv[i]) == "--require-goals") {
                required_ = true;
            } else {
                argv[kept++] = argv[i];
            }
        }
        argc = kept;
    }

    const char* verdict(bool met) {
        ++count_;
        missed_ += met ? 0 : 1;
        return met ? "met" : "NOT MET";
    }

    /// Prints how many goals were met; returns the exit status.
    int finish() const {
        const bool fail = missed_ > 0 && required_;
        std::printf("goals: %d of %d met%s\n", count_ - missed_, count_,
                    fail ? " (--require-goals: exit 1)" : "");
        return fail ? 1 : 0;
    }

private:
    bool required_ = false;
    int count_ = 0;
    int missed_ = 0;
};

inline Goals& goals() {
    static Goals instance;
    return instance;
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
