#pragma once
// The step messages of both roles as types (PROTOCOL.md §6 and §7): each key declared once, each message
// with a writer and a validating reader. A reader checks the arrays it needs (name, shape), gives the
// optional attributes as std::optional, and lists the attributes it does not know: PROTOCOL.md §10 lets a
// receiver ignore them, and the coupler says each one once in its log with the closest known key, so that a
// misspelled optional key (max_mac for max_mach) does not switch a feature off without a word
// (describe_unknown_attribute, message.hpp).

#include "capsim/protocol/message.hpp"

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace capsim::protocol {

/// The keys of the step messages.
namespace step_key {
inline constexpr std::string_view positions = "positions";
inline constexpr std::string_view forces = "forces";
inline constexpr std::string_view velocities = "velocities";
inline constexpr std::string_view tensions = "tensions";
inline constexpr std::string_view energy = "energy";
inline constexpr std::string_view energies = "energies";
inline constexpr std::string_view max_mach = "max_mach";
inline constexpr std::string_view mass_drift = "mass_drift";
inline constexpr std::string_view compute_seconds = "compute_seconds";
inline constexpr std::string_view ib_seconds = "ib_seconds";
inline constexpr std::string_view lattice_seconds = "lattice_seconds";
inline constexpr std::string_view interface_seconds = "interface_seconds";
inline constexpr std::string_view ahead_seconds = "ahead_seconds";
inline constexpr std::string_view stop_signal = "stop_signal";
} // namespace step_key

/// The membrane's step: the positions X^n, and whether the element tensions are wanted too.
struct MembraneStepRequest {
    std::span<const double> positions; ///< N x 3
    bool tensions = false;

    /// Adds the request's arrays and attributes to `message` (a step of n and t).
    void write(Message& message) const;
    static MembraneStepRequest read(const Message& message, std::size_t node_count);
};

/// The fluid's step: the positions X^n and the membrane's nodal forces F^n on the fluid.
struct FluidStepRequest {
    std::span<const double> positions; ///< N x 3
    std::span<const double> forces;    ///< N x 3

    void write(Message& message) const;
    static FluidStepRequest read(const Message& message, std::size_t node_count);
};

/// What every step reply may carry besides its role's own: the participant's own time for the step, and the
/// stop signal it got (PROTOCOL.md §8).
struct StepReplyCommon {
    std::optional<double> compute_seconds;
    std::optional<int> stop_signal;
    /// Attribute keys of the reply that its type does not declare (ignored, PROTOCOL.md §10).
    std::vector<std::string> unknown_keys;
};

struct MembraneStepReply : StepReplyCommon {
    std::span<const double> forces;   ///< N x 3, F^n = -dW/dX^n on the fluid
    std::span<const double> tensions; ///< T x 2 where the request asked for them (else empty)
    std::optional<double> energy;     ///< W of the whole membrane
    /// Each capsule's W, K x 1, where the membrane sends them (capsim's: for K > 1; PROTOCOL.md §6), else
    /// empty; `energy` is their sum.
    std::span<const double> energies;

    void write(Message& message) const;
    /// Refuses a reply without forces of N x 3, or, when `tensions_asked`, tensions that are not T x 2, or
    /// energies that are not K x 1 (`capsule_count` K; without it, any count of one column).
    static MembraneStepReply read(const Message& message, std::size_t node_count, std::size_t triangle_count,
                                  bool tensions_asked,
                                  std::optional<std::size_t> capsule_count = std::nullopt);
    /// The keys this type knows.
    static std::span<const std::string_view> keys();
};

struct FluidStepReply : StepReplyCommon {
    std::span<const double> velocities; ///< N x 3, U^n at X^n
    std::optional<double> max_mach;     ///< largest |u| / c_s in the box
    std::optional<double> mass_drift;   ///< relative change of the total mass since the start
    /// Parts of compute_seconds, where the fluid reports all three; and the work done ahead of the request.
    std::optional<double> ib_seconds, lattice_seconds, interface_seconds, ahead_seconds;

    void write(Message& message) const;
    static FluidStepReply read(const Message& message, std::size_t node_count);
    static std::span<const std::string_view> keys();
};

} // namespace capsim::protocol
