#pragma once
// The D3Q19 lattice of the seed paper (eq. 9), its weights (eq. 11) and the BGK equilibrium (eqs. 10-11), in
// the lattice units of one block: dx = dt = 1, c_s^2 = 1/3 (so nu = (tau - 1/2)/3, eq. 12).

#include <array>

namespace capsim::fluid::d3q19 {

/// Number of discrete velocities.
inline constexpr int Q = 19;

/// Speed of sound squared, c_s^2 = dx^2 / (3 dt^2).
inline constexpr double cs2 = 1.0 / 3.0;

/// Discrete velocities e_i in the order of eq. 9: rest, the 6 faces, then the 12 edges.
inline constexpr std::array<std::array<int, 3>, Q> e = {{{0, 0, 0},
                                                         {1, 0, 0},
                                                         {-1, 0, 0},
                                                         {0, 1, 0},
                                                         {0, -1, 0},
                                                         {0, 0, 1},
                                                         {0, 0, -1},
                                                         {1, 1, 0},
                                                         {1, -1, 0},
                                                         {-1, 1, 0},
                                                         {-1, -1, 0},
                                                         {1, 0, 1},
                                                         {-1, 0, 1},
                                                         {1, 0, -1},
                                                         {-1, 0, -1},
                                                         {0, 1, 1},
                                                         {0, 1, -1},
                                                         {0, -1, 1},
                                                         {0, -1, -1}}};

/// Weights omega_i of eq. 11: 1/3 for the rest velocity, 1/18 for the faces, 1/36 for the edges.
inline constexpr std::array<double, Q> w = {
    1.0 / 3,  1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 36, 1.0 / 36, 1.0 / 36,
    1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36};

/// opposite[i] is the index of -e_i (used by bounce-back).
inline constexpr std::array<int, Q> opposite = {0, 2,  1,  4,  3,  6,  5,  10, 9, 8,
                                                7, 14, 13, 12, 11, 18, 17, 16, 15};

/// E_i(rho, u) of eq. 11 for one velocity:
/// omega_i rho (1 + e.u / c_s^2 + u u : (e e - c_s^2 I) / (2 c_s^4)).
inline double equilibrium(int i, double rho, const std::array<double, 3>& u) {
    const double eu = e[i][0] * u[0] + e[i][1] * u[1] + e[i][2] * u[2];
    const double uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    return w[i] * rho * (1.0 + 3.0 * eu + 4.5 * eu * eu - 1.5 * uu);
}

/// The moving-wall term of halfway bounce-back for velocity i, 2 w_i rho0 (e_i . u_w) / c_s^2 with rho0 = 1
/// (Ladd 1994): the population that comes back from a wall moving at u_w is f*_opp(i) plus this.
inline double moving_wall_term(int i, const std::array<double, 3>& wall_velocity) {
    const auto& uw = wall_velocity;
    return 2.0 * w[i] * (e[i][0] * uw[0] + e[i][1] * uw[1] + e[i][2] * uw[2]) / cs2;
}

/// All 19 equilibrium populations.
inline std::array<double, Q> equilibrium(double rho, const std::array<double, 3>& u) {
    std::array<double, Q> feq{};
    for (int i = 0; i < Q; ++i) {
        feq[i] = equilibrium(i, rho, u);
    }
    return feq;
}

} // namespace capsim::fluid::d3q19
