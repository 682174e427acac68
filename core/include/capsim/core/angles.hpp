#pragma once
// Angles for people: the solvers work in radians, the summaries, logs and the roughness column print degrees.

#include <numbers>

namespace capsim {

/// radians * 180 / pi, in that order (the figures printed before this helper had the same bits).
constexpr double degrees(double radians) {
    return radians * 180.0 / std::numbers::pi;
}

} // namespace capsim
