#include "capsim/protocol/setup_messages.hpp"

#include "message_fields.hpp"

#include "capsim/core/error.hpp"
#include "capsim/protocol/session.hpp"

#include <algorithm>

namespace capsim::protocol {

namespace k = setup_key;
using detail::optional_number;
using detail::set_optional;

namespace {

// Ranges a receiver can hold; the solvers' own checks then judge the values.
constexpr std::int64_t max_nodes = std::int64_t{1} << 28;
constexpr std::int64_t max_extent = 1 << 16;
constexpr std::int64_t max_threads = 1024;

constexpr std::string_view membrane_keys[] = {
    k::node_count,   k::topology_hash,   k::start_step,          k::threads,        k::law,      k::modulus_E,
    k::area_ratio_C, k::bending_modulus, k::global_area_modulus, k::volume_modulus, k::spring_x0};
constexpr std::string_view fluid_keys[] = {
    k::node_count, k::topology_hash, k::start_step, k::threads,   k::nx,        k::ny,
    k::nz,         k::tau,           k::shear_rate, k::ib_kernel, k::precision, k::work_ahead};

std::string key(std::string_view name) {
    return std::string(name);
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

} // namespace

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
    m.add_f64(key(k::reference_nodes), reference_nodes, 3);
    m.add_i32(key(k::triangles), triangles, 3);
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
    const Array& nodes = m.array(k::reference_nodes);
    const Array& triangles = m.array(k::triangles);
    CAPSIM_VERIFY(nodes.cols() == 3 && triangles.cols() == 3,
                  "reference_nodes must be N x 3 and triangles T x 3, got "
                      << nodes.rows() << " x " << nodes.cols() << " and " << triangles.rows() << " x "
                      << triangles.cols());
    s.reference_nodes = nodes.f64();
    s.triangles = triangles.i32();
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
    return m;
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
    return m;
}

} // namespace capsim::protocol
