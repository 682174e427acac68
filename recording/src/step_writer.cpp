#include "step_writer.hpp"

#include "copy_buffers.hpp"

#include "capsim/core/build_info.hpp"
#include "capsim/core/error.hpp"
#include "capsim/recording/layout.hpp"

#include <algorithm>
#include <iostream>
#include <limits>
#include <optional>

namespace capsim::recording::detail {

namespace {

std::string schedule_text(const RecordSchedule& s) {
    std::string text = "first " + std::to_string(s.first) + ", every " + std::to_string(s.every) + ", last " +
                       std::to_string(s.last);
    if (s.window.enabled) {
        text += ", window [" + std::to_string(static_cast<long long>(s.window.lower)) + ", " +
                std::to_string(static_cast<long long>(s.window.upper)) + "]";
    }
    return text;
}

std::size_t values_in(const std::vector<std::size_t>& shape) {
    std::size_t size = 1;
    for (const std::size_t extent : shape) {
        size *= extent;
    }
    return size;
}

} // namespace

std::size_t bytes_of(const protocol::Message& message) {
    std::size_t bytes = 0;
    for (const protocol::Array& array : message.arrays()) {
        bytes += array.byte_size();
    }
    return bytes;
}

std::size_t bytes_of(const RecordedStep& exchange) {
    return bytes_of(exchange.request) + bytes_of(exchange.reply);
}

protocol::Message owned_copy(const protocol::Message& message, CopyBuffers& buffers) {
    protocol::Message copy(message.type(), message.step(), message.time());
    for (const auto& [key, value] : message.attributes()) {
        copy.set(key, value);
    }
    for (const protocol::Array& a : message.arrays()) {
        const std::span<const std::byte> bytes = a.bytes();
        std::shared_ptr<std::vector<std::byte>> buffer = buffers.take(bytes.size());
        std::copy(bytes.begin(), bytes.end(), buffer->begin());
        const std::span<const std::byte> kept(buffer->data(), buffer->size());
        copy.add(protocol::Array(a.name(), a.dtype(), std::move(buffer), kept, a.rows(), a.cols()));
    }
    return copy;
}

StepWriter::StepWriter(const std::string& path, const RecordSchedule& schedule, const RecordingInfo& info)
    : file_(path)
    , path_(path)
    , flush_every_(schedule.flush_every) {
    namespace root = layout::root;
    file_.set_attribute("/", std::string(root::format), std::string(layout::format));
    file_.set_attribute("/", std::string(root::format_version), static_cast<double>(layout::format_version));
    file_.set_attribute("/", std::string(root::coupler_version), std::string(build_version()));
    file_.set_attribute("/", std::string(root::coupler_commit), std::string(build_commit()));
    file_.set_attribute("/", std::string(root::case_name), info.case_name);
    file_.set_attribute("/", std::string(root::case_text), info.case_text);
    file_.set_attribute("/", std::string(root::steps), static_cast<double>(info.steps));
    file_.set_attribute("/", std::string(root::node_count), static_cast<double>(info.node_count));
    file_.set_attribute("/", std::string(root::schedule), schedule_text(schedule));
}

void StepWriter::handshake(const std::string& role, const std::string& name,
                           const protocol::Message& message) {
    if (std::find(roles_.begin(), roles_.end(), role) == roles_.end()) {
        roles_.push_back(role);
    }
    CAPSIM_VERIFY(!flushed_, "the recording " << path_ << " got the " << name << " of the " << role
                                              << " after its first step; the handshake comes first");
    const std::string group = layout::handshake_group(role, name);
    file_.create_group(layout::attributes_of(group));
    file_.create_group(layout::arrays_of(group));
    file_.set_attribute(group, std::string(layout::envelope::type), protocol::to_string(message.type()));
    file_.set_attribute(group, std::string(layout::envelope::step), static_cast<double>(message.step()));
    file_.set_attribute(group, std::string(layout::envelope::time), message.time());
    for (const auto& [key, value] : message.attributes()) {
        file_.set_attribute(layout::attributes_of(group), key, value);
    }
    for (const protocol::Array& a : message.arrays()) {
        const std::size_t shape[2] = {a.rows(), a.cols()};
        if (a.dtype() == protocol::Dtype::int32) {
            file_.write_array(layout::arrays_of(group) + "/" + a.name(), shape, a.i32());
        } else {
            file_.write_array(layout::arrays_of(group) + "/" + a.name(), shape, a.f64());
        }
    }
}

void StepWriter::flush() {
    if (!closed_ && !layouts_.empty()) { // an empty file keeps its layout open for the first step
        file_.flush();
        flushed_ = true;
    }
}

void StepWriter::close() {
    if (!closed_) {
        closed_ = true;
        file_.close();
    }
}

void StepWriter::write(const RecordedStep& exchange) {
    if (std::find(roles_.begin(), roles_.end(), exchange.role) == roles_.end()) {
        roles_.push_back(exchange.role);
    }
    RoleLayout& role_layout = layouts_[exchange.role];
    std::set<std::string> seen;
    const double step = static_cast<double>(exchange.request.step());
    const double time = exchange.request.time();
    // The membrane's step index is the file's first extendable dataset: a flush writes it last, so its
    // length counts the steps that are complete in every dataset (io/hdf5.hpp).
    append(role_layout, layout::step_dataset(exchange.role), {1}, std::span<const double>(&step, 1), seen);
    append(role_layout, layout::time_dataset(exchange.role), {1}, std::span<const double>(&time, 1), seen);
    append_message(role_layout, layout::part_of(exchange.role, layout::request), exchange.request, seen);
    append_message(role_layout, layout::part_of(exchange.role, layout::reply), exchange.reply, seen);
    // What this step lacks of the layout is a row of NaN (the file's fill value marks it too).
    for (const auto& [dataset, shape] : role_layout.datasets) {
        if (!seen.contains(dataset)) {
            file_.append(dataset,
                         std::vector<double>(values_in(shape), std::numeric_limits<double>::quiet_NaN()));
        }
    }
    ++role_layout.rows;
    if (exchange.role == roles_.back() && role_layout.rows % static_cast<std::size_t>(flush_every_) == 0) {
        file_.flush();
        flushed_ = true;
    }
}

void StepWriter::append_message(RoleLayout& role_layout, const std::string& prefix,
                                const protocol::Message& message, std::set<std::string>& seen) {
    for (const protocol::Array& a : message.arrays()) {
        std::vector<double> values;
        if (a.dtype() == protocol::Dtype::int32) {
            values.assign(a.i32().begin(), a.i32().end()); // int32 is exact in a double
        } else {
            values.assign(a.f64().begin(), a.f64().end());
        }
        append(role_layout, layout::arrays_of(prefix) + "/" + a.name(), {a.rows(), a.cols()}, values, seen);
    }
    for (const auto& [key, value] : message.attributes()) {
        const std::optional<double> number = protocol::parse_number(value);
        if (!number) {
            const std::string what = layout::attributes_of(prefix) + "/" + key;
            if (warned_.insert(what).second) {
                std::cout << "capsim-coupler: the recording keeps numeric step attributes only; " << what
                          << " = '" << value << "' is not recorded\n";
            }
            continue;
        }
        append(role_layout, layout::attributes_of(prefix) + "/" + key, {1},
               std::span<const double>(&*number, 1), seen);
    }
}

void StepWriter::append(RoleLayout& role_layout, const std::string& dataset,
                        std::vector<std::size_t> row_shape, std::span<const double> row,
                        std::set<std::string>& seen) {
    const auto known = role_layout.datasets.find(dataset);
    if (known == role_layout.datasets.end()) {
        if (flushed_) {
            // HDF5's single-writer mode creates nothing once the file is live (io/hdf5.hpp).
            if (warned_.insert(dataset).second) {
                std::cout << "capsim-coupler: " << dataset << " first appears at step "
                          << static_cast<long long>(role_layout.rows)
                          << ", after the recording's layout was fixed; "
                          << "it is not recorded\n";
            }
            return;
        }
        file_.create_extendable(dataset, row_shape);
        const std::vector<double> missing(values_in(row_shape), std::numeric_limits<double>::quiet_NaN());
        for (std::size_t r = 0; r < role_layout.rows; ++r) { // earlier steps did not have it
            file_.append(dataset, missing);
        }
        role_layout.datasets.emplace(dataset, row_shape);
    } else if (known->second != row_shape) {
        if (warned_.insert(dataset + "#shape").second) {
            std::cout << "capsim-coupler: " << dataset << " changes its shape at recorded step "
                      << static_cast<long long>(role_layout.rows)
                      << "; rows of another shape are not recorded\n";
        }
        return;
    }
    file_.append(dataset, row);
    seen.insert(dataset);
}

} // namespace capsim::recording::detail
