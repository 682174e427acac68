#pragma once
// The storage precisions of the fluid's populations that the protocol names (`precision`, PROTOCOL.md §7),
// declared once: the fluid's table, the case file's `numerics.precision` and the setup read this list.

#include <string_view>

namespace capsim::protocol {

/// Double precision (the default, and what a fluid without the option has) and single precision storage
/// shifted by the rest equilibrium (docs/fluid.md, "Single-precision populations").
inline constexpr std::string_view population_precision_names[] = {"double", "single"};
/// The default: what a setup without `precision` means.
inline constexpr std::string_view default_population_precision = population_precision_names[0];
/// Single-precision storage, half the bytes of the populations.
inline constexpr std::string_view single_population_precision = population_precision_names[1];

} // namespace capsim::protocol
