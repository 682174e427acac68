#include "capsim/recording/recording.hpp"

#include "capsim/core/error.hpp"
#include "capsim/io/hdf5.hpp"
#include "capsim/recording/layout.hpp"

#include <algorithm>
#include <cmath>

namespace capsim::recording {

namespace {

protocol::MessageType type_named(const std::string& name, const std::string& where) {
    for (std::uint16_t t = 0; t < 32; ++t) {
        if (protocol::is_known_message_type(t) &&
            protocol::to_string(static_cast<protocol::MessageType>(t)) == name) {
            return static_cast<protocol::MessageType>(t);
        }
    }
    fail(where + " has the message type '" + name + "', which the protocol does not know");
}

/// A recorded number as the attribute text the coupler would have sent: integers as integers, the rest
/// with 17 significant digits (Message::set), which reads back to the same double.
void set_number(protocol::Message& message, const std::string& key, double value) {
    if (value == std::round(value) && std::abs(value) < 1e15) {
        message.set(key, static_cast<std::int64_t>(value));
    } else {
        message.set(key, value);
    }
}

} // namespace

Recording::Recording(const std::string& path)
    : path_(path) {
    try {
        file_ = std::make_unique<io::Hdf5Reader>(path);
    } catch (const std::exception& e) {
        fail("cannot read the recording " + path + ": " + e.what());
    }
    const auto strings = file_->string_attributes("/");
    const auto format = strings.find(std::string(layout::root::format));
    CAPSIM_VERIFY(format != strings.end() && format->second == layout::format,
                  path << " is not a capsim exchange recording (no format = capsim-exchange at its root; "
                       << "protocol/RECORDING.md)");
    CAPSIM_VERIFY(file_->contains(std::string(layout::handshake_root)),
                  "the recording " << path << " has no handshake");
}

Recording::~Recording() = default;

std::string Recording::case_name() const {
    return file_->string_attribute(std::string(layout::root::case_name));
}

std::string Recording::coupler_build() const {
    return file_->string_attribute(std::string(layout::root::coupler_version)) + " (" +
           file_->string_attribute(std::string(layout::root::coupler_commit)) + ")";
}

std::vector<std::string> Recording::roles() const {
    if (roles_cache_.empty()) {
        roles_cache_ = file_->members(std::string(layout::handshake_root));
    }
    return roles_cache_;
}

protocol::Message Recording::handshake(const std::string& role, const std::string& name) const {
    const std::string group = layout::handshake_group(role, name);
    CAPSIM_VERIFY(file_->contains(group), "the recording " << path_ << " has no " << name << " of the "
                                                           << role << " (" << group << ")");
    const auto envelope = file_->string_attributes(group);
    const auto numbers = file_->number_attributes(group);
    const std::string step_key(layout::envelope::step);
    const std::string time_key(layout::envelope::time);
    const auto type = envelope.find(std::string(layout::envelope::type));
    CAPSIM_VERIFY(type != envelope.end() && numbers.contains(step_key) && numbers.contains(time_key),
                  path_ << ": " << group << " lacks its type, step or time");
    protocol::Message message(type_named(type->second, path_ + ": " + group),
                              static_cast<std::int64_t>(numbers.at(step_key)), numbers.at(time_key));
    // The attributes were recorded as the text they travelled as, in the order of the message.
    for (const auto& [key, value] : file_->string_attributes(layout::attributes_of(group))) {
        message.set(key, value);
    }
    for (const std::string& name_of_array : file_->members(layout::arrays_of(group))) {
        const std::string dataset = layout::arrays_of(group) + "/" + name_of_array;
        const auto shape = file_->shape(dataset);
        CAPSIM_VERIFY(shape.size() == 2, path_ << ": " << dataset << " has " << shape.size()
                                               << " dimensions, not 2 (rows, cols)");
        const auto cols = static_cast<std::uint32_t>(shape[1]);
        if (file_->holds_integers(dataset)) { // int32 on the wire (triangles), float64 otherwise
            message.add_i32(name_of_array, file_->read_int32(dataset), cols);
        } else {
            message.add_f64(name_of_array, file_->read(dataset).values, cols);
        }
    }
    return message;
}

const std::vector<std::int64_t>& Recording::steps(const std::string& role) const {
    for (const auto& [r, s] : steps_) {
        if (r == role) {
            return s;
        }
    }
    const std::string dataset = layout::step_dataset(role);
    CAPSIM_VERIFY(file_->contains(dataset), "the recording " << path_ << " has no steps of the " << role);
    const io::Hdf5Array rows = file_->read(dataset);
    std::vector<std::int64_t> steps;
    for (const double v : rows.values) {
        if (!std::isfinite(v)) {
            break; // a flush cut short by a crash: the rows after it are not complete
        }
        steps.push_back(static_cast<std::int64_t>(v));
    }
    steps_.emplace_back(role, std::move(steps));
    return steps_.back().second;
}

protocol::Message Recording::request(const std::string& role, std::size_t i) const {
    return step_message(role, i, std::string(layout::request), protocol::MessageType::step);
}

protocol::Message Recording::reply(const std::string& role, std::size_t i) const {
    return step_message(role, i, std::string(layout::reply), protocol::MessageType::step_reply);
}

protocol::Message Recording::step_message(const std::string& role, std::size_t i, const std::string& part,
                                          protocol::MessageType type) const {
    const auto& all = steps(role);
    CAPSIM_VERIFY(i < all.size(), "the recording " << path_ << " has " << all.size()
                                                   << " complete steps of the " << role << ", not " << i + 1);
    const double time = file_->read_row(layout::time_dataset(role), i).at(0);
    protocol::Message message(type, all[i], time);
    const std::string arrays = layout::arrays_of(layout::part_of(role, part));
    if (file_->contains(arrays)) {
        for (const std::string& name : file_->members(arrays)) {
            const std::string dataset = arrays + "/" + name;
            const auto shape = file_->shape(dataset);
            CAPSIM_VERIFY(shape.size() == 3, path_ << ": " << dataset << " has " << shape.size()
                                                   << " dimensions, not 3 (steps, rows, cols)");
            const std::vector<double> row = file_->read_row(dataset, i);
            if (std::any_of(row.begin(), row.end(), [](double v) { return std::isnan(v); }) &&
                std::all_of(row.begin(), row.end(), [](double v) { return std::isnan(v); })) {
                continue; // this step did not have the array
            }
            message.add_f64(name, row, static_cast<std::uint32_t>(shape[2]));
        }
    }
    const std::string attributes = layout::attributes_of(layout::part_of(role, part));
    if (file_->contains(attributes)) {
        for (const std::string& key : file_->members(attributes)) {
            const double value = file_->read_row(attributes + "/" + key, i).at(0);
            if (!std::isnan(value)) {
                set_number(message, key, value);
            }
        }
    }
    return message;
}

} // namespace capsim::recording
