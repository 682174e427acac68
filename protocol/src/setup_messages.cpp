#include "capsim/protocol/setup_messages.hpp"

#include "message_fields.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/names.hpp"
#include "capsim/protocol/population_precisions.hpp"
#include "capsim/protocol/session.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <utility>

namespace capsim::protocol {

namespace k = setup_key;
using detail::optional_number;
using detail::set_optional;

namespace {

// Ranges a receiver can hold; the solvers' own checks then judge the values.
constexpr std::int64_t max_nodes = std::int64_t{1} << 28;
constexpr std::int64_t max_extent = 1 << 16;
constexpr std::int64_t max_threads = 1024;
constexpr std::int64_t max_ranks = 1 << 20;

constexpr std::string_view membrane_keys[] = {k::node_count,
                                              k::topology_hash,
                                              k::start_step,
                                              k::threads,
                                              k::law,
                                              k::modulus_E,
                                              k::area_ratio_C,
                                              k::bending_modulus,
                                              k::spontaneous_curvature,
                                              k::bending_reference,
                                              k::global_area_modulus,
                                              k::volume_modulus,
                                              k::spring_x0,
                                              k::capsule_laws};
constexpr std::string_view fluid_keys[] = {
    k::node_count, k::topology_hash, k::start_step, k::threads,   k::nx,         k::ny,       k::nz,
    k::tau,        k::shear_rate,    k::ib_kernel,  k::precision, k::work_ahead, k::rank_grid};

std::string key(std::string_view name) {
    return std::string(name);
}

void write_rank_grid(const std::array<std::int64_t, 3>& grid, Message& m) {
    const std::array<double, 3> values{static_cast<double>(grid[0]), static_cast<double>(grid[1]),
                                       static_cast<double>(grid[2])};
    m.add_f64(key(k::rank_grid), values, 3);
}

void write_common(const SetupCommon& s, Message& m) {
    m.set(key(k::node_count), s.node_count).set(key(k::topology_hash), s.topology_hash);
}

void read_common(SetupCommon& s, const Message& m, std::span<const std::string_view> known) {
    s.node_count = m.integer_in(k::node_count, 1, max_nodes);
    s.topology_hash = m.text(k::topology_hash);
    s.start_step = setup_start_step(m);
    s.threads = m.has(k::threads) ? m.integer_in(k::threads, 0, max_threads) : 0;
    s.unknown_keys = detail::unknown_attributes(m, known);
}

/// The array `name` of `m`, refused unless it has `cols` columns.
const Array& array_of_columns(const Message& m, std::string_view name, std::uint32_t cols) {
    const Array& array = m.array(name);
    CAPSIM_VERIFY(array.cols() == cols, "array '" << name << "' of " << m.describe() << " must have " << cols
                                                  << " columns, got " << array.rows() << " x "
                                                  << array.cols());
    return array;
}

/// The setup's capsule keys come all three or none (PROTOCOL.md §6): a membrane that read some of them
/// would compute capsules nobody described.
void verify_all_capsule_keys(const MembraneSetup& s) {
    const std::pair<std::string_view, bool> present[] = {{k::capsule_sizes, !s.capsule_sizes.empty()},
                                                         {k::capsule_laws, !s.capsule_laws.empty()},
                                                         {k::capsule_moduli, !s.capsule_moduli.empty()}};
    std::vector<std::string> has, lacks;
    for (const auto& [name, there] : present) {
        (there ? has : lacks).emplace_back(name);
    }
    CAPSIM_VERIFY(lacks.empty(),
                  "a membrane setup of several capsules carries capsule_sizes, capsule_laws and "
                  "capsule_moduli together (PROTOCOL.md §6); this one has "
                      << detail::join_list(has) << " but not " << detail::join_list(lacks));
}

/// K from capsule_sizes, checked against the other two keys.
std::size_t verified_capsule_count(const MembraneSetup& s) {
    CAPSIM_VERIFY(s.capsule_sizes.size() % 2 == 0 && s.capsule_moduli.size() % 2 == 0,
                  "capsule_sizes and capsule_moduli must be K x 2, got "
                      << s.capsule_sizes.size() << " and " << s.capsule_moduli.size() << " values");
    const std::size_t count = s.capsule_sizes.size() / 2;
    CAPSIM_VERIFY(s.capsule_laws.size() == count && s.capsule_moduli.size() == 2 * count,
                  "capsule_sizes describes "
                      << count << " capsules, capsule_laws names " << s.capsule_laws.size() << " ('"
                      << detail::join_list(s.capsule_laws) << "') and capsule_moduli has "
                      << s.capsule_moduli.size() / 2 << " rows");
    return count;
}

/// The capsules of capsule_sizes (K x 2), their counts positive and adding up to the setup's node_count and
/// rows of triangles; their laws and moduli are the caller's to fill.
std::vector<CapsuleSetup> sized_capsules(const SetupCommon& s, std::span<const std::int32_t> sizes,
                                         std::span<const std::int32_t> triangle_values) {
    std::vector<CapsuleSetup> capsules(sizes.size() / 2);
    std::int64_t nodes = 0, triangles = 0;
    for (std::size_t c = 0; c < capsules.size(); ++c) {
        CapsuleSetup& capsule = capsules[c];
        capsule.node_offset = nodes;
        capsule.node_count = sizes[2 * c];
        capsule.triangle_offset = triangles;
        capsule.triangle_count = sizes[2 * c + 1];
        CAPSIM_VERIFY(capsule.node_count > 0 && capsule.triangle_count > 0,
                      "capsule_sizes: capsule " << c << " has " << capsule.node_count << " nodes and "
                                                << capsule.triangle_count << " triangles; both must be > 0");
        nodes += capsule.node_count;
        triangles += capsule.triangle_count;
    }
    const auto triangle_rows = static_cast<std::int64_t>(triangle_values.size() / 3);
    CAPSIM_VERIFY(nodes == s.node_count && triangles == triangle_rows,
                  "capsule_sizes adds up to " << nodes << " nodes and " << triangles
                                              << " triangles, the setup has node_count " << s.node_count
                                              << " and " << triangle_rows << " rows of triangles");
    return capsules;
}

/// The capsules of a membrane setup's capsule_sizes with their laws and moduli.
std::vector<CapsuleSetup> sized_capsules(const MembraneSetup& s, std::size_t count) {
    std::vector<CapsuleSetup> capsules = sized_capsules(s, s.capsule_sizes.first(2 * count), s.triangles);
    for (std::size_t c = 0; c < count; ++c) {
        capsules[c].law = s.capsule_laws[c];
        capsules[c].modulus_E = s.capsule_moduli[2 * c];
        capsules[c].area_ratio_C = s.capsule_moduli[2 * c + 1];
    }
    return capsules;
}

/// Each capsule's triangles index its own nodes only: a triangle across two capsules would tie them into
/// one surface that neither capsule's solver holds (nor any one inner liquid fills).
void verify_capsule_triangles(std::span<const std::int32_t> triangles,
                              const std::vector<CapsuleSetup>& capsules) {
    for (std::size_t c = 0; c < capsules.size(); ++c) {
        const CapsuleSetup& capsule = capsules[c];
        const std::int64_t first = capsule.node_offset, end = capsule.node_offset + capsule.node_count;
        for (std::int64_t t = capsule.triangle_offset; t < capsule.triangle_offset + capsule.triangle_count;
             ++t) {
            for (std::int64_t corner = 0; corner < 3; ++corner) {
                const std::int64_t node = triangles[static_cast<std::size_t>(3 * t + corner)];
                CAPSIM_VERIFY(node >= first && node < end,
                              "capsule " << c << "'s triangle " << t - capsule.triangle_offset << " (row "
                                         << t << " of triangles) indexes node " << node
                                         << ", outside the capsule's nodes [" << first << ", " << end << ")");
            }
        }
    }
}

/// The scalar law of a setup of several capsules is capsule 0's (PROTOCOL.md §6), so that a reader of one
/// capsule sees a valid setup; a difference means a writer that got one of them wrong.
void verify_first_capsule_scalars(const MembraneSetup& s, const CapsuleSetup& first) {
    CAPSIM_VERIFY(s.law == first.law && s.modulus_E == first.modulus_E &&
                      s.area_ratio_C == first.area_ratio_C,
                  "the setup's law, modulus_E and area_ratio_C ("
                      << s.law << ", " << s.modulus_E << ", " << s.area_ratio_C
                      << ") must be capsule 0's of capsule_laws "
                         "and capsule_moduli ("
                      << first.law << ", " << first.modulus_E << ", " << first.area_ratio_C << ")");
}

} // namespace

std::vector<CapsuleSetup> MembraneSetup::capsules() const {
    if (capsule_sizes.empty() && capsule_laws.empty() && capsule_moduli.empty()) {
        return {CapsuleSetup{0, node_count, 0, static_cast<std::int64_t>(triangles.size() / 3), law,
                             modulus_E, area_ratio_C}};
    }
    verify_all_capsule_keys(*this);
    std::vector<CapsuleSetup> capsules = sized_capsules(*this, verified_capsule_count(*this));
    verify_capsule_triangles(triangles, capsules);
    verify_first_capsule_scalars(*this, capsules.front());
    return capsules;
}

Message MembraneSetup::write() const {
    Message m(MessageType::setup, start_step, static_cast<double>(start_step));
    write_common(*this, m);
    m.set(key(k::law), law)
        .set(key(k::modulus_E), modulus_E)
        .set(key(k::area_ratio_C), area_ratio_C)
        .set(key(k::start_step), start_step)
        .set(key(k::threads), threads);
    set_optional(m, k::bending_modulus, bending_modulus);
    set_optional(m, k::global_area_modulus, global_area_modulus);
    set_optional(m, k::volume_modulus, volume_modulus);
    set_optional(m, k::spring_x0, spring_x0);
    set_optional(m, k::spontaneous_curvature, spontaneous_curvature);
    if (bending_reference) {
        m.set(key(k::bending_reference), *bending_reference);
    }
    m.add_f64(key(k::reference_nodes), reference_nodes, 3);
    m.add_i32(key(k::triangles), triangles, 3);
    // Several capsules only: a setup of one capsule stays as it was on the wire.
    if (!capsule_sizes.empty()) {
        m.add_i32(key(k::capsule_sizes), capsule_sizes, 2);
    }
    if (!capsule_laws.empty()) {
        m.set(key(k::capsule_laws), detail::join_list(capsule_laws));
    }
    if (!capsule_moduli.empty()) {
        m.add_f64(key(k::capsule_moduli), capsule_moduli, 2);
    }
    return m;
}

MembraneSetup MembraneSetup::read(const Message& m) {
    MembraneSetup s;
    read_common(s, m, keys());
    s.law = m.text(k::law);
    s.modulus_E = m.number(k::modulus_E);
    s.area_ratio_C = m.has(k::area_ratio_C) ? m.number(k::area_ratio_C) : 0.0;
    s.bending_modulus = optional_number(m, k::bending_modulus);
    s.global_area_modulus = optional_number(m, k::global_area_modulus);
    s.volume_modulus = optional_number(m, k::volume_modulus);
    s.spring_x0 = optional_number(m, k::spring_x0);
    s.spontaneous_curvature = optional_number(m, k::spontaneous_curvature);
    if (m.has(k::bending_reference)) {
        s.bending_reference = m.text(k::bending_reference);
    }
    const Array& nodes = m.array(k::reference_nodes);
    const Array& triangles = m.array(k::triangles);
    CAPSIM_VERIFY(nodes.cols() == 3 && triangles.cols() == 3,
                  "reference_nodes must be N x 3 and triangles T x 3, got "
                      << nodes.rows() << " x " << nodes.cols() << " and " << triangles.rows() << " x "
                      << triangles.cols());
    s.reference_nodes = nodes.f64();
    s.triangles = triangles.i32();
    if (m.has_array(k::capsule_sizes)) {
        s.capsule_sizes = array_of_columns(m, k::capsule_sizes, 2).i32();
    }
    if (m.has(k::capsule_laws)) {
        s.capsule_laws = detail::split_list(m.text(k::capsule_laws));
    }
    if (m.has_array(k::capsule_moduli)) {
        s.capsule_moduli = array_of_columns(m, k::capsule_moduli, 2).f64();
    }
    s.capsules(); // refuses capsule keys that do not describe the mesh before anyone builds from them
    return s;
}

std::span<const std::string_view> MembraneSetup::keys() {
    return membrane_keys;
}

Message FluidSetup::write() const {
    Message m(MessageType::setup, start_step, static_cast<double>(start_step));
    write_common(*this, m);
    m.set(key(k::nx), nx).set(key(k::ny), ny).set(key(k::nz), nz).set(key(k::tau), tau);
    m.set(key(k::shear_rate), shear_rate);
    if (ib_kernel) {
        m.set(key(k::ib_kernel), *ib_kernel);
    }
    m.set(key(k::start_step), start_step).set(key(k::threads), threads);
    if (work_ahead) {
        m.set(key(k::work_ahead), 1); // optional: a setup without it asks the fluid not to work ahead
    }
    if (precision) {
        m.set(key(k::precision), *precision); // optional: a setup without it means double
    }
    if (refinement_box) {
        m.add_f64(key(k::refinement_box), *refinement_box, 3);
    }
    if (rank_grid) {
        write_rank_grid(*rank_grid, m);
    }
    // A viscosity contrast only: a setup of one liquid stays as it was on the wire.
    if (!capsule_sizes.empty()) {
        m.add_i32(key(k::capsule_sizes), capsule_sizes, 2);
    }
    if (!triangles.empty()) {
        m.add_i32(key(k::triangles), triangles, 3);
    }
    if (!viscosity_ratios.empty()) {
        m.add_f64(key(k::viscosity_ratio), viscosity_ratios, 1);
    }
    return m;
}

std::vector<CapsuleSetup> FluidSetup::capsules() const {
    if (capsule_sizes.empty() && triangles.empty() && viscosity_ratios.empty()) {
        return {};
    }
    const std::size_t count = capsule_sizes.size() / 2;
    CAPSIM_VERIFY(capsule_sizes.empty() == triangles.empty() && triangles.empty() == viscosity_ratios.empty(),
                  "a fluid setup with inner liquids carries capsule_sizes, triangles and viscosity_ratio "
                  "together (PROTOCOL.md §7); this one has "
                      << capsule_sizes.size() / 2 << " rows of capsule_sizes, " << triangles.size() / 3
                      << " of triangles and " << viscosity_ratios.size() << " viscosity ratios");
    CAPSIM_VERIFY(capsule_sizes.size() % 2 == 0 && viscosity_ratios.size() == count,
                  "capsule_sizes describes " << count << " capsules, viscosity_ratio has "
                                             << viscosity_ratios.size() << " values");
    std::vector<CapsuleSetup> capsules = sized_capsules(*this, capsule_sizes, triangles);
    verify_capsule_triangles(triangles, capsules);
    return capsules;
}

FluidSetup FluidSetup::read(const Message& m) {
    FluidSetup s;
    read_common(s, m, keys());
    s.nx = m.integer_in(k::nx, 1, max_extent);
    s.ny = m.integer_in(k::ny, 1, max_extent);
    s.nz = m.integer_in(k::nz, 1, max_extent);
    s.tau = m.number(k::tau);
    s.shear_rate = m.number(k::shear_rate);
    if (m.has(k::ib_kernel)) {
        s.ib_kernel = m.text(k::ib_kernel);
    }
    if (m.has(k::precision)) {
        s.precision = m.text(k::precision);
    }
    s.work_ahead = m.has(k::work_ahead) && m.integer_in(k::work_ahead, 0, 1) == 1;
    if (m.has_array(k::refinement_box)) {
        const auto box = m.f64(k::refinement_box, 2, 3);
        std::array<double, 6> corners{};
        std::copy(box.begin(), box.end(), corners.begin());
        s.refinement_box = corners;
    }
    s.rank_grid = ParticipantReady::read_rank_grid(m);
    if (m.has_array(k::capsule_sizes)) {
        s.capsule_sizes = array_of_columns(m, k::capsule_sizes, 2).i32();
    }
    if (m.has_array(k::triangles)) {
        s.triangles = array_of_columns(m, k::triangles, 3).i32();
    }
    s.viscosity_ratios = ParticipantReady::read_viscosity_ratios(m);
    s.capsules(); // refuses inner liquids that do not describe the nodes before the solver is built
    return s;
}

std::span<const std::string_view> FluidSetup::keys() {
    return fluid_keys;
}

Message ParticipantReady::write(const Message& setup) const {
    Message m(MessageType::ready, setup.step(), setup.time());
    m.set(key(k::node_count), node_count).set(key(k::topology_hash), topology_hash);
    if (ib_kernel) {
        m.set(key(k::ib_kernel), *ib_kernel);
    }
    if (precision) {
        m.set(key(k::precision), *precision);
    }
    if (!blocks.empty()) {
        m.add_f64(key(k::blocks), blocks, 7);
    }
    if (ranks) {
        m.set(key(k::ranks), *ranks);
    }
    if (rank_grid) {
        write_rank_grid(*rank_grid, m);
    }
    if (!viscosity_ratios.empty()) {
        m.add_f64(key(k::viscosity_ratio), viscosity_ratios, 1);
    }
    return m;
}

std::span<const double> ParticipantReady::read_viscosity_ratios(const Message& m) {
    if (!m.has_array(k::viscosity_ratio)) {
        return {};
    }
    const std::span<const double> ratios = array_of_columns(m, k::viscosity_ratio, 1).f64();
    for (const double ratio : ratios) {
        CAPSIM_VERIFY(std::isfinite(ratio) && ratio > 0.0, "array '" << k::viscosity_ratio << "' of "
                                                                     << m.describe() << " has " << ratio
                                                                     << "; a viscosity ratio is > 0");
    }
    return ratios;
}

std::string ParticipantReady::read_precision(const Message& m) {
    if (!m.has(k::precision)) {
        return std::string(default_population_precision);
    }
    const std::string& precision = m.text(k::precision);
    const std::vector<std::string> allowed(std::begin(population_precision_names),
                                           std::end(population_precision_names));
    CAPSIM_VERIFY(std::find(allowed.begin(), allowed.end(), precision) != allowed.end(),
                  m.describe() << ": " << unknown_name_message("population precision", precision, allowed));
    return precision;
}

std::optional<std::array<std::int64_t, 3>> ParticipantReady::read_rank_grid(const Message& m) {
    if (!m.has_array(k::rank_grid)) {
        return std::nullopt;
    }
    const auto values = m.f64(k::rank_grid, 1, 3);
    std::array<std::int64_t, 3> grid{};
    for (std::size_t a = 0; a < 3; ++a) {
        CAPSIM_VERIFY(values[a] == std::round(values[a]) && values[a] >= 1 && values[a] <= max_ranks,
                      "array '" << k::rank_grid << "' of " << m.describe() << " has " << values[a]
                                << "; ranks along an axis are whole numbers from 1 to " << max_ranks);
        grid[a] = static_cast<std::int64_t>(values[a]);
    }
    return grid;
}

} // namespace capsim::protocol
