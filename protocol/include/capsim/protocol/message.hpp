#pragma once
// The messages of the capsim protocol as domain-free values: a type, the step and time they belong to,
// text attributes (key = value) and named arrays of float64 or int32. Their wire form is in codec.hpp
// and protocol/PROTOCOL.md; this header knows nothing of ZeroMQ.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace capsim::protocol {

/// The protocol version this build speaks (header field "version").
inline constexpr std::uint16_t protocol_version = 1;

/// Message types; the numbers are the wire values (PROTOCOL.md §3).
enum class MessageType : std::uint16_t {
    hello = 1,       ///< participant -> coupler: who it is and which conventions it uses
    setup = 2,       ///< coupler -> participant: everything needed to build the solver
    ready = 3,       ///< participant -> coupler: built; echoes what it understood
    step = 4,        ///< coupler -> participant: one coupling step's input
    step_reply = 5,  ///< participant -> coupler: that step's output
    heartbeat = 6,   ///< either way: still alive, still busy
    error = 7,       ///< participant -> coupler: cannot serve (code, text)
    shutdown = 8,    ///< coupler -> participant: finish cleanly
    abort = 9,       ///< coupler -> participant: stop now (reason)
    output = 10,     ///< coupler -> participant: write outputs now
    checkpoint = 11, ///< coupler -> participant: write a checkpoint to a path
    restore = 12,    ///< coupler -> participant: restore from a path
    ack = 13,        ///< participant -> coupler: a control request is done
};

/// The lower-case wire name of a type ("step_reply"), or "unknown(17)".
std::string to_string(MessageType type);

/// "the fluid's step_reply carries the attribute 'max_mac', which capsim does not know: ignored
/// (PROTOCOL.md §10); did you mean 'max_mach'? known: ...": what a typed reader (step_messages.hpp,
/// setup_messages.hpp) says of an attribute of a `type` message from `role` outside its `known` keys.
std::string describe_unknown_attribute(std::string_view role, MessageType type, std::string_view key,
                                       std::span<const std::string_view> known);

/// True for the numbers listed in MessageType.
bool is_known_message_type(std::uint16_t value) noexcept;

enum class Dtype : std::uint32_t { float64 = 1, int32 = 2 };

/// Bytes per value of `dtype`; 0 for a number that is no Dtype (one read off the wire).
constexpr std::size_t dtype_bytes(Dtype dtype) noexcept {
    switch (dtype) {
    case Dtype::float64:
        return sizeof(double);
    case Dtype::int32:
        return sizeof(std::int32_t);
    }
    return 0;
}

/// A named two-dimensional array (rows x cols, row-major). Positions, forces and velocities are N x 3.
/// The values are shared, not copied, when an array is copied or sent: an array made from a vector owns
/// it, one that decode() made views the received ZeroMQ frame where the frame is aligned for its values
/// (codec.hpp says when it copies instead), and the frames that send() hands to ZeroMQ view the array's
/// values (storage() keeps them alive until ZeroMQ lets them go).
class Array {
public:
    Array(std::string name, std::vector<double> values, std::uint32_t rows, std::uint32_t cols);
    Array(std::string name, std::vector<std::int32_t> values, std::uint32_t rows, std::uint32_t cols);
    /// An array over `bytes`, which `storage` keeps alive: rows x cols values of `dtype`, little-endian, at
    /// an address aligned for the dtype (refused otherwise).
    Array(std::string name, Dtype dtype, std::shared_ptr<const void> storage,
          std::span<const std::byte> bytes, std::uint32_t rows, std::uint32_t cols);

    const std::string& name() const { return name_; }
    Dtype dtype() const { return dtype_; }
    std::uint32_t rows() const { return rows_; }
    std::uint32_t cols() const { return cols_; }
    std::size_t size() const { return std::size_t{rows_} * cols_; }
    std::size_t byte_size() const { return bytes_.size(); }

    /// The values; throws capsim::Error when the array holds the other dtype.
    std::span<const double> f64() const;
    std::span<const std::int32_t> i32() const;

    /// The raw little-endian bytes, for the codec.
    std::span<const std::byte> bytes() const { return bytes_; }
    /// What keeps bytes() alive: whoever holds it may read them after the array is gone.
    const std::shared_ptr<const void>& storage() const { return storage_; }

private:
    Array(std::string name, Dtype dtype,
          std::pair<std::shared_ptr<const void>, std::span<const std::byte>> storage, std::uint32_t rows,
          std::uint32_t cols);

    std::string name_;
    Dtype dtype_;
    std::shared_ptr<const void> storage_;
    std::span<const std::byte> bytes_;
    std::uint32_t rows_;
    std::uint32_t cols_;
};

/// One protocol message. Accessors that find something missing or malformed throw capsim::Error naming
/// the message and the key, so a participant's mistake reads as one sentence.
class Message {
public:
    Message() = default;
    explicit Message(MessageType type, std::int64_t step = 0, double time = 0.0);

    MessageType type() const { return type_; }
    std::int64_t step() const { return step_; }
    double time() const { return time_; }

    // Attributes: keys are [A-Za-z0-9_.-]+, values one line of text. Numbers are written with 17 digits.
    Message& set(std::string key, std::string value);
    Message& set(std::string key, const char* value) { return set(std::move(key), std::string(value)); }
    Message& set(std::string key, double value);
    Message& set(std::string key, std::int64_t value);
    Message& set(std::string key, int value) { return set(std::move(key), static_cast<std::int64_t>(value)); }
    bool has(std::string_view key) const;
    const std::string& text(std::string_view key) const;
    double number(std::string_view key) const;
    std::int64_t integer(std::string_view key) const;
    /// integer(key), refused with the key, the message and the range unless lowest <= value <= highest: a
    /// receiver narrows nothing silently (nx = 2^32 + 16 must not run as 16).
    std::int64_t integer_in(std::string_view key, std::int64_t lowest, std::int64_t highest) const;
    const std::vector<std::pair<std::string, std::string>>& attributes() const { return attributes_; }

    // Arrays, by unique name.
    Message& add(Array array);
    Message& add_f64(std::string name, std::span<const double> values, std::uint32_t cols);
    Message& add_i32(std::string name, std::span<const std::int32_t> values, std::uint32_t cols);
    bool has_array(std::string_view name) const;
    const Array& array(std::string_view name) const;
    /// The float64 array `name`, checked to be rows x cols.
    std::span<const double> f64(std::string_view name, std::size_t rows, std::size_t cols) const;
    const std::vector<Array>& arrays() const { return arrays_; }

    /// "step_reply (step 12, time 12)", for messages about this message.
    std::string describe() const;

private:
    MessageType type_ = MessageType::heartbeat;
    std::int64_t step_ = 0;
    double time_ = 0.0;
    std::vector<std::pair<std::string, std::string>> attributes_;
    std::vector<Array> arrays_;
};

/// True when `key` may be an attribute key (PROTOCOL.md §2.2).
bool is_valid_attribute_key(std::string_view key) noexcept;

/// An attribute's text as a number, if all of it is one (decimal, as PROTOCOL.md §2.2 writes numbers).
std::optional<double> parse_number(std::string_view text) noexcept;

} // namespace capsim::protocol
