#include "capsim/protocol/step_messages.hpp"

#include "message_fields.hpp"

namespace capsim::protocol {

namespace k = step_key;
using detail::optional_number;
using detail::set_optional;

namespace {

constexpr std::string_view membrane_reply_keys[] = {k::forces,   k::tensions,        k::energy,
                                                    k::energies, k::compute_seconds, k::stop_signal};
constexpr std::string_view fluid_reply_keys[] = {k::velocities,        k::max_mach,      k::mass_drift,
                                                 k::compute_seconds,   k::ib_seconds,    k::lattice_seconds,
                                                 k::interface_seconds, k::ahead_seconds, k::stop_signal};

/// The common attributes of a reply, and the keys of `message` outside `known`.
void read_common(StepReplyCommon& reply, const Message& message, std::span<const std::string_view> known) {
    reply.compute_seconds = optional_number(message, k::compute_seconds);
    if (message.has(k::stop_signal)) {
        reply.stop_signal = static_cast<int>(message.integer_in(k::stop_signal, 1, 64));
    }
    reply.unknown_keys = detail::unknown_attributes(message, known);
}

void write_common(const StepReplyCommon& reply, Message& message) {
    set_optional(message, k::compute_seconds, reply.compute_seconds);
    if (reply.stop_signal) {
        message.set(std::string(k::stop_signal), *reply.stop_signal);
    }
}

} // namespace

void MembraneStepRequest::write(Message& message) const {
    message.add_f64(std::string(k::positions), positions, 3);
    if (tensions) {
        message.set(std::string(k::tensions), 1);
    }
}

MembraneStepRequest MembraneStepRequest::read(const Message& message, std::size_t node_count) {
    MembraneStepRequest request;
    request.positions = message.f64(k::positions, node_count, 3);
    request.tensions = message.has(k::tensions) && message.integer(k::tensions) == 1;
    return request;
}

void FluidStepRequest::write(Message& message) const {
    message.add_f64(std::string(k::positions), positions, 3).add_f64(std::string(k::forces), forces, 3);
}

FluidStepRequest FluidStepRequest::read(const Message& message, std::size_t node_count) {
    return {message.f64(k::positions, node_count, 3), message.f64(k::forces, node_count, 3)};
}

void MembraneStepReply::write(Message& message) const {
    message.add_f64(std::string(k::forces), forces, 3);
    if (!tensions.empty()) {
        message.add_f64(std::string(k::tensions), tensions, 2);
    }
    if (!energies.empty()) {
        message.add_f64(std::string(k::energies), energies, 1);
    }
    set_optional(message, k::energy, energy);
    write_common(*this, message);
}

MembraneStepReply MembraneStepReply::read(const Message& message, std::size_t node_count,
                                          std::size_t triangle_count, bool tensions_asked,
                                          std::optional<std::size_t> capsule_count) {
    MembraneStepReply reply;
    reply.forces = message.f64(k::forces, node_count, 3);
    if (tensions_asked && message.has_array(k::tensions)) {
        reply.tensions = message.f64(k::tensions, triangle_count, 2);
    }
    if (message.has_array(k::energies)) {
        const Array& energies = message.array(k::energies);
        reply.energies = message.f64(k::energies, capsule_count.value_or(energies.rows()), 1);
    }
    reply.energy = optional_number(message, k::energy);
    read_common(reply, message, keys());
    return reply;
}

std::span<const std::string_view> MembraneStepReply::keys() {
    return membrane_reply_keys;
}

void FluidStepReply::write(Message& message) const {
    message.add_f64(std::string(k::velocities), velocities, 3);
    set_optional(message, k::max_mach, max_mach);
    set_optional(message, k::mass_drift, mass_drift);
    set_optional(message, k::ib_seconds, ib_seconds);
    set_optional(message, k::lattice_seconds, lattice_seconds);
    set_optional(message, k::interface_seconds, interface_seconds);
    set_optional(message, k::ahead_seconds, ahead_seconds);
    write_common(*this, message);
}

FluidStepReply FluidStepReply::read(const Message& message, std::size_t node_count) {
    FluidStepReply reply;
    reply.velocities = message.f64(k::velocities, node_count, 3);
    reply.max_mach = optional_number(message, k::max_mach);
    reply.mass_drift = optional_number(message, k::mass_drift);
    reply.ib_seconds = optional_number(message, k::ib_seconds);
    reply.lattice_seconds = optional_number(message, k::lattice_seconds);
    reply.interface_seconds = optional_number(message, k::interface_seconds);
    reply.ahead_seconds = optional_number(message, k::ahead_seconds);
    read_common(reply, message, keys());
    return reply;
}

std::span<const std::string_view> FluidStepReply::keys() {
    return fluid_reply_keys;
}

} // namespace capsim::protocol
