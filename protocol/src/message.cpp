#include "capsim/protocol/message.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/names.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <limits>

namespace capsim::protocol {

namespace {

constexpr std::size_t max_array_name_length = 15; // the header's name field is 16 bytes, NUL-padded

void verify_array_name(const std::string& name) {
    CAPSIM_VERIFY(!name.empty() && name.size() <= max_array_name_length,
                  "array name '" << name << "' must have 1 to " << max_array_name_length << " characters");
    CAPSIM_VERIFY(std::all_of(name.begin(), name.end(), [](char c) { return c > ' ' && c < 127; }),
                  "array name '" << name << "' must be printable ASCII without spaces");
}

void verify_shape(const std::string& name, std::size_t size, std::uint32_t rows, std::uint32_t cols) {
    CAPSIM_VERIFY(std::size_t{rows} * cols == size, "array '" << name << "' has " << size
                                                              << " values, not rows x cols = " << rows
                                                              << " x " << cols);
}

std::uint32_t checked_rows(const std::string& name, std::size_t size, std::uint32_t cols) {
    CAPSIM_VERIFY(cols > 0 && size % cols == 0, "array '" << name << "' has " << size
                                                          << " values, not a multiple of " << cols
                                                          << " columns");
    const std::size_t rows = size / cols;
    CAPSIM_VERIFY(rows <= std::numeric_limits<std::uint32_t>::max(),
                  "array '" << name << "' has too many rows (" << rows << ")");
    return static_cast<std::uint32_t>(rows);
}

} // namespace

std::string to_string(MessageType type) {
    switch (type) {
    case MessageType::hello:
        return "hello";
    case MessageType::setup:
        return "setup";
    case MessageType::ready:
        return "ready";
    case MessageType::step:
        return "step";
    case MessageType::step_reply:
        return "step_reply";
    case MessageType::heartbeat:
        return "heartbeat";
    case MessageType::error:
        return "error";
    case MessageType::shutdown:
        return "shutdown";
    case MessageType::abort:
        return "abort";
    case MessageType::output:
        return "output";
    case MessageType::checkpoint:
        return "checkpoint";
    case MessageType::restore:
        return "restore";
    case MessageType::ack:
        return "ack";
    }
    return "unknown(" + std::to_string(static_cast<unsigned>(type)) + ")";
}

std::string describe_unknown_attribute(std::string_view role, MessageType type, std::string_view key,
                                       std::span<const std::string_view> known) {
    const std::vector<std::string> names(known.begin(), known.end());
    std::string text = "the " + std::string(role) + "'s " + to_string(type) + " carries the attribute '" +
                       std::string(key) + "', which capsim does not know: ignored (PROTOCOL.md §10)";
    if (const std::string closest = closest_name(key, names); !closest.empty()) {
        text += "; did you mean '" + closest + "'?";
    }
    text += " known:";
    for (const auto& name : names) {
        text += " " + name;
    }
    return text;
}

bool is_known_message_type(std::uint16_t value) noexcept {
    return value >= 1 && value <= 13;
}

bool is_valid_attribute_key(std::string_view key) noexcept {
    return !key.empty() && key.size() <= 64 && std::all_of(key.begin(), key.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
               c == '.' || c == '-';
    });
}

// ---- Array ----------------------------------------------------------------------------------------------

namespace {

/// A vector moved into shared storage, and its bytes.
template <class T>
std::pair<std::shared_ptr<const void>, std::span<const std::byte>> owned(std::vector<T>&& values) {
    auto storage = std::make_shared<const std::vector<T>>(std::move(values));
    const auto bytes = std::as_bytes(std::span(*storage));
    return {std::move(storage), bytes};
}

} // namespace

Array::Array(std::string name, std::vector<double> values, std::uint32_t rows, std::uint32_t cols)
    : Array(std::move(name), Dtype::float64, owned(std::move(values)), rows, cols) {}

Array::Array(std::string name, std::vector<std::int32_t> values, std::uint32_t rows, std::uint32_t cols)
    : Array(std::move(name), Dtype::int32, owned(std::move(values)), rows, cols) {}

Array::Array(std::string name, Dtype dtype, std::shared_ptr<const void> storage,
             std::span<const std::byte> bytes, std::uint32_t rows, std::uint32_t cols)
    : Array(std::move(name), dtype, {std::move(storage), bytes}, rows, cols) {}

Array::Array(std::string name, Dtype dtype,
             std::pair<std::shared_ptr<const void>, std::span<const std::byte>> storage, std::uint32_t rows,
             std::uint32_t cols)
    : name_(std::move(name))
    , dtype_(dtype)
    , storage_(std::move(storage.first))
    , bytes_(storage.second)
    , rows_(rows)
    , cols_(cols) {
    verify_array_name(name_);
    const std::size_t element = dtype_bytes(dtype_);
    CAPSIM_VERIFY(element != 0,
                  "array '" << name_ << "' has unknown dtype " << static_cast<std::uint32_t>(dtype_));
    CAPSIM_VERIFY(bytes_.size() % element == 0,
                  "array '" << name_ << "' has " << bytes_.size() << " bytes, not a whole number of values");
    CAPSIM_VERIFY(reinterpret_cast<std::uintptr_t>(bytes_.data()) % element == 0,
                  "array '" << name_ << "' lies at an address not aligned for its values");
    verify_shape(name_, bytes_.size() / element, rows_, cols_);
}

std::span<const double> Array::f64() const {
    CAPSIM_VERIFY(dtype_ == Dtype::float64, "array '" << name_ << "' holds int32 values, float64 expected");
    return {reinterpret_cast<const double*>(bytes_.data()), size()};
}

std::span<const std::int32_t> Array::i32() const {
    CAPSIM_VERIFY(dtype_ == Dtype::int32, "array '" << name_ << "' holds float64 values, int32 expected");
    return {reinterpret_cast<const std::int32_t*>(bytes_.data()), size()};
}

// ---- Message --------------------------------------------------------------------------------------------

Message::Message(MessageType type, std::int64_t step, double time)
    : type_(type)
    , step_(step)
    , time_(time) {}

Message& Message::set(std::string key, std::string value) {
    CAPSIM_VERIFY(is_valid_attribute_key(key), "attribute key '" << key << "' must be 1 to 64 characters of "
                                                                 << "[A-Za-z0-9_.-]");
    CAPSIM_VERIFY(value.find_first_of("\n\r") == std::string::npos,
                  "attribute '" << key << "' must be one line of text");
    for (auto& [k, v] : attributes_) {
        if (k == key) {
            v = std::move(value);
            return *this;
        }
    }
    attributes_.emplace_back(std::move(key), std::move(value));
    return *this;
}

Message& Message::set(std::string key, double value) {
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 17);
    return set(std::move(key), std::string(buffer, result.ptr));
}

Message& Message::set(std::string key, std::int64_t value) {
    return set(std::move(key), std::to_string(value));
}

bool Message::has(std::string_view key) const {
    return std::any_of(attributes_.begin(), attributes_.end(),
                       [&](const auto& kv) { return kv.first == key; });
}

const std::string& Message::text(std::string_view key) const {
    for (const auto& [k, v] : attributes_) {
        if (k == key) {
            return v;
        }
    }
    fail(describe() + " has no attribute '" + std::string(key) + "'");
}

std::optional<double> parse_number(std::string_view text) noexcept {
    double result = 0.0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), result);
    if (ec != std::errc{} || end != text.data() + text.size()) {
        return std::nullopt;
    }
    return result;
}

double Message::number(std::string_view key) const {
    const std::string& value = text(key);
    const std::optional<double> result = parse_number(value);
    CAPSIM_VERIFY(result.has_value(),
                  "attribute '" << key << "' of " << describe() << " is '" << value << "', not a number");
    return *result;
}

std::int64_t Message::integer(std::string_view key) const {
    const std::string& value = text(key);
    std::int64_t result = 0;
    const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), result);
    CAPSIM_VERIFY(ec == std::errc{} && end == value.data() + value.size(),
                  "attribute '" << key << "' of " << describe() << " is '" << value << "', not an integer");
    return result;
}

std::int64_t Message::integer_in(std::string_view key, std::int64_t lowest, std::int64_t highest) const {
    const std::int64_t value = integer(key);
    CAPSIM_VERIFY(value >= lowest && value <= highest, "attribute '" << key << "' of " << describe() << " is "
                                                                     << value << ", outside [" << lowest
                                                                     << ", " << highest << "]");
    return value;
}

Message& Message::add(Array array) {
    CAPSIM_VERIFY(!has_array(array.name()), describe() << " already has an array '" << array.name() << "'");
    arrays_.push_back(std::move(array));
    return *this;
}

Message& Message::add_f64(std::string name, std::span<const double> values, std::uint32_t cols) {
    const auto rows = checked_rows(name, values.size(), cols);
    return add(Array(std::move(name), std::vector<double>(values.begin(), values.end()), rows, cols));
}

Message& Message::add_i32(std::string name, std::span<const std::int32_t> values, std::uint32_t cols) {
    const auto rows = checked_rows(name, values.size(), cols);
    return add(Array(std::move(name), std::vector<std::int32_t>(values.begin(), values.end()), rows, cols));
}

bool Message::has_array(std::string_view name) const {
    return std::any_of(arrays_.begin(), arrays_.end(), [&](const Array& a) { return a.name() == name; });
}

const Array& Message::array(std::string_view name) const {
    for (const auto& a : arrays_) {
        if (a.name() == name) {
            return a;
        }
    }
    fail(describe() + " has no array '" + std::string(name) + "'");
}

std::span<const double> Message::f64(std::string_view name, std::size_t rows, std::size_t cols) const {
    const Array& a = array(name);
    CAPSIM_VERIFY(a.rows() == rows && a.cols() == cols, "array '" << name << "' of " << describe() << " is "
                                                                  << a.rows() << " x " << a.cols()
                                                                  << ", expected " << rows << " x " << cols);
    return a.f64();
}

std::string Message::describe() const {
    return to_string(type_) + " (step " + std::to_string(step_) + ")";
}

} // namespace capsim::protocol
