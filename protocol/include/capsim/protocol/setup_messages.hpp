#pragma once
// The setup and ready messages of both roles as types (PROTOCOL.md §6 and §7), like the step messages
// (step_messages.hpp): each key declared once, a writer for the coupler and a validating reader for the
// participant. A reader checks the required keys and the ranges a receiver can hold, gives the optional
// ones as std::optional, and lists the attributes it does not declare (PROTOCOL.md §10 lets a receiver
// ignore them; capsim's participants say each in their log, describe_unknown_attribute in message.hpp). The
// arrays a reader returns view the message, which must outlive them.

#include "capsim/protocol/message.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace capsim::protocol {

namespace setup_key {
inline constexpr std::string_view node_count = "node_count";
inline constexpr std::string_view topology_hash = "topology_hash";
inline constexpr std::string_view start_step = "start_step";
inline constexpr std::string_view threads = "threads";
// membrane
inline constexpr std::string_view law = "law";
inline constexpr std::string_view modulus_E = "modulus_E";
inline constexpr std::string_view area_ratio_C = "area_ratio_C";
inline constexpr std::string_view bending_modulus = "bending_modulus";
inline constexpr std::string_view spontaneous_curvature = "spontaneous_curvature";
inline constexpr std::string_view bending_reference = "bending_reference";
inline constexpr std::string_view global_area_modulus = "global_area_modulus";
inline constexpr std::string_view volume_modulus = "volume_modulus";
inline constexpr std::string_view spring_x0 = "spring_x0";
inline constexpr std::string_view reference_nodes = "reference_nodes";
inline constexpr std::string_view triangles = "triangles";
// membrane, several capsules (PROTOCOL.md §6): all three or none
inline constexpr std::string_view capsule_sizes = "capsule_sizes";
inline constexpr std::string_view capsule_laws = "capsule_laws";
inline constexpr std::string_view capsule_moduli = "capsule_moduli";
// fluid
inline constexpr std::string_view nx = "nx";
inline constexpr std::string_view ny = "ny";
inline constexpr std::string_view nz = "nz";
inline constexpr std::string_view tau = "tau";
inline constexpr std::string_view shear_rate = "shear_rate";
inline constexpr std::string_view ib_kernel = "ib_kernel";
inline constexpr std::string_view precision = "precision";
inline constexpr std::string_view work_ahead = "work_ahead";
inline constexpr std::string_view refinement_box = "refinement_box";
inline constexpr std::string_view blocks = "blocks";
// fluid, a viscosity contrast (PROTOCOL.md §7), K x 1: with capsule_sizes and triangles, all three or none
// (setup); the ratios the fluid holds (ready)
inline constexpr std::string_view viscosity_ratio = "viscosity_ratio";
// fluid on several MPI ranks (PROTOCOL.md §7): the rank grid asked for (setup) and used (ready), the ranks
inline constexpr std::string_view rank_grid = "rank_grid";
inline constexpr std::string_view ranks = "ranks";
} // namespace setup_key

/// What every setup carries: the mesh's node count and topology hash (echoed in ready), the step the run
/// starts at, and the threads the participant may use (0: its default).
struct SetupCommon {
    std::int64_t node_count = 0;
    std::string topology_hash;
    std::int64_t start_step = 0;
    std::int64_t threads = 0;
    /// Attribute keys of the setup that its type does not declare (transport keys are not among them).
    std::vector<std::string> unknown_keys;
};

/// One capsule of a membrane setup (PROTOCOL.md §6): its nodes are the rows [node_offset, node_offset +
/// node_count) of reference_nodes, its triangles the rows [triangle_offset, triangle_offset + triangle_count)
/// of triangles (indices global: rows of reference_nodes), and its law.
struct CapsuleSetup {
    std::int64_t node_offset = 0, node_count = 0;
    std::int64_t triangle_offset = 0, triangle_count = 0;
    std::string law;
    double modulus_E = 0;
    double area_ratio_C = 0;
};

struct MembraneSetup : SetupCommon {
    std::string law;         ///< a name of membrane::law_names(); capsule 0's where the setup has several
    double modulus_E = 0;    ///< E of the seed's eqs. 1-2, lattice units of force per length
    double area_ratio_C = 0; ///< Skalak's C; 0 for neo-Hookean
    /// The bending modulus kappa of both membranes, the spring network's other moduli, in lattice units
    /// (docs/membrane.md); none: no bending.
    std::optional<double> bending_modulus, global_area_modulus, volume_modulus, spring_x0;
    /// The finite elements' Helfrich bending: C0 (per lattice spacing) and its reference, "flat" or "rest"
    /// (membrane::bending_references); none: 0 and "rest".
    std::optional<double> spontaneous_curvature;
    std::optional<std::string> bending_reference;
    std::span<const double> reference_nodes; ///< N x 3, the unstressed shape
    std::span<const std::int32_t> triangles; ///< T x 3
    /// Several capsules (PROTOCOL.md §6), all three or none (empty: one capsule of the scalar keys): per
    /// capsule its node and triangle counts (K x 2), its law's name (K) and its modulus_E and area_ratio_C
    /// (K x 2), in capsule order. The writer writes those that are set; the reader refuses some without the
    /// others.
    std::span<const std::int32_t> capsule_sizes;
    std::vector<std::string> capsule_laws;
    std::span<const double> capsule_moduli;

    Message write() const;
    /// Refuses, besides the required keys, capsule keys that do not describe the mesh (capsules()).
    static MembraneSetup read(const Message& setup);
    static std::span<const std::string_view> keys();
    /// The capsules in capsule order: one per row of capsule_sizes, or the whole mesh with the scalar law
    /// when the setup has no capsule keys. Throws capsim::Error naming the key, the capsule and the values
    /// when the keys are partial, disagree on K, do not add up to node_count and the triangle rows, when the
    /// scalar law is not capsule 0's, or when a capsule's triangle indexes a node outside that capsule.
    std::vector<CapsuleSetup> capsules() const;
};

struct FluidSetup : SetupCommon {
    std::int64_t nx = 0, ny = 0, nz = 0; ///< lattice nodes of the box (fine spacing)
    double tau = 0;                      ///< BGK relaxation time of the fine grid
    double shear_rate = 0;               ///< k per fine step
    std::optional<std::string> ib_kernel;
    std::optional<std::string> precision; ///< none: double
    bool work_ahead = false;
    /// The fine block's box, lower corner then upper corner (fine units); none: one grid.
    std::optional<std::array<double, 6>> refinement_box;
    /// The ranks along x, y and z the lattice is split over (their product the fluid's MPI ranks); none:
    /// the fluid chooses.
    std::optional<std::array<std::int64_t, 3>> rank_grid;
    /// The capsules' inner liquids (PROTOCOL.md §7), all three or none, sent only where a capsule's liquid
    /// is not the outer one: per capsule its node and triangle counts (K x 2) and its viscosity ratio (K),
    /// in node order, and the triangles (T x 3, indices rows of the step's positions). Empty: one liquid.
    std::span<const std::int32_t> capsule_sizes;
    std::span<const std::int32_t> triangles;
    std::span<const double> viscosity_ratios;

    Message write() const;
    /// Refuses, besides the required keys, inner-liquid keys that do not describe the nodes (capsules()).
    static FluidSetup read(const Message& setup);
    static std::span<const std::string_view> keys();
    /// The capsules of the inner liquids in node order (laws and moduli empty; empty without them).
    /// Throws capsim::Error naming the key and the values when the keys are partial, disagree on K, do not
    /// add up to node_count and the triangle rows, or when a capsule's triangle indexes another's node.
    std::vector<CapsuleSetup> capsules() const;
};

/// A participant's answer to its setup: what it understood (the node count and topology hash, echoed), and
/// what it uses where the setup asked (the kernel, the precision; the shared segment is serve()'s to add).
struct ParticipantReady {
    std::int64_t node_count = 0;
    std::string topology_hash;
    std::optional<std::string> ib_kernel;
    std::optional<std::string> precision;
    /// The fluid's blocks, coarsest first, one row of 7 each: the lower corner of the box (3), the node
    /// counts (3) and the spacing (PROTOCOL.md §7).
    std::vector<double> blocks;
    /// The fluid's MPI ranks and the rank grid its lattice is split over (none: one process).
    std::optional<std::int64_t> ranks;
    std::optional<std::array<std::int64_t, 3>> rank_grid;
    /// The viscosity ratios of the inner liquids the fluid holds, one per capsule of the setup's
    /// viscosity_ratio (empty: none; the coupler refuses that answer to a setup that had them).
    std::vector<double> viscosity_ratios;

    /// The viscosity ratios of a ready or setup message (empty without the key; each finite and > 0, else
    /// refused), viewing the message.
    static std::span<const double> read_viscosity_ratios(const Message& message);

    /// The rank grid of a ready message, if it has one.
    static std::optional<std::array<std::int64_t, 3>> read_rank_grid(const Message& ready);

    /// The storage precision a ready reports (without the key: default_population_precision); one not in
    /// population_precision_names is refused, naming the allowed ones.
    static std::string read_precision(const Message& ready);

    /// A ready answering `setup` (its step and time).
    Message write(const Message& setup) const;
};

} // namespace capsim::protocol
