#pragma once
// The storage precisions of the fluid's populations that the protocol names (`precision`, PROTOCOL.md §7),
// declared once: the fluid's table, the case file's `numerics.precision` and the setup read this list.

#include <string_view>

namespace capsim::protocol {

/// Double precision and single-precision storage shifted by the rest equilibrium (docs/fluid.md,
/// "Single-precision populations").
inline constexpr std::string_view population_precision_names[] = {"double", "single"};
/// What a ready without `precision` reports: double, all that a fluid without the option stores.
inline constexpr std::string_view default_population_precision = population_precision_names[0];
/// Single-precision storage, half the bytes of the populations.
inline constexpr std::string_view single_population_precision = population_precision_names[1];
/// What capsim-fluid stores when its setup leaves the precision to it: single, 8% faster than double on the
/// paper's case (docs/performance.md) with the same steady D and theta within 0.1% and 0.05 deg in every kind
/// of validation case (docs/validation.md, "Single-precision populations against double").
inline constexpr std::string_view capsim_fluid_precision = single_population_precision;

} // namespace capsim::protocol
