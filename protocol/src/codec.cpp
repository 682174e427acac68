#include "capsim/protocol/codec.hpp"

#include "capsim/core/error.hpp"

#include <array>
#include <bit>
#include <cstring>
#include <string_view>

namespace capsim::protocol {

static_assert(std::endian::native == std::endian::little,
              "the wire format is little-endian, as is this host");

namespace {

constexpr std::array<char, 4> magic{'C', 'P', 'S', 'M'};
constexpr std::size_t array_name_bytes = 16;
constexpr std::size_t shared_offset_bytes = 8;

/// The offsets of the arrays in a shared half, or an empty list when they do not all fit.
std::vector<std::size_t> shared_layout(const std::vector<Array>& arrays, std::size_t capacity) {
    std::vector<std::size_t> offsets;
    std::size_t at = 0;
    for (const auto& a : arrays) {
        if (at + a.byte_size() > capacity) {
            return {};
        }
        offsets.push_back(at);
        at = round_up(at + a.byte_size(), shared_array_alignment);
    }
    return offsets;
}

template <class T>
void put(Frame& frame, std::size_t offset, T value) {
    std::memcpy(frame.data() + offset, &value, sizeof(T));
}

template <class T>
T get(FrameView frame, std::size_t offset) {
    T value;
    std::memcpy(&value, frame.data() + offset, sizeof(T));
    return value;
}

/// Splits "key=value\n" lines; rejects anything that set() would not have produced.
void decode_attributes(FrameView frame, Message& message) {
    const std::string_view text(reinterpret_cast<const char*>(frame.data()), frame.size());
    std::size_t begin = 0;
    while (begin < text.size()) {
        const std::size_t end = text.find('\n', begin);
        CAPSIM_VERIFY(end != std::string_view::npos, "malformed message: the attribute frame does not end "
                                                     "with a newline");
        const std::string_view line = text.substr(begin, end - begin);
        const std::size_t eq = line.find('=');
        CAPSIM_VERIFY(eq != std::string_view::npos,
                      "malformed message: attribute line '" << line << "' has no '='");
        const std::string_view key = line.substr(0, eq);
        CAPSIM_VERIFY(is_valid_attribute_key(key),
                      "malformed message: attribute key '" << key << "' is not valid");
        CAPSIM_VERIFY(!message.has(key), "malformed message: attribute '" << key << "' appears twice");
        message.set(std::string(key), std::string(line.substr(eq + 1)));
        begin = end + 1;
    }
}

} // namespace

std::vector<OutFrame> encode(const Message& message, std::span<std::byte> shared) {
    const auto& arrays = message.arrays();
    CAPSIM_VERIFY(arrays.size() <= max_arrays_per_message,
                  message.describe() << " has " << arrays.size() << " arrays; at most "
                                     << max_arrays_per_message << " are allowed");
    std::string attributes;
    for (const auto& [key, value] : message.attributes()) {
        attributes += key;
        attributes += '=';
        attributes += value;
        attributes += '\n';
    }
    CAPSIM_VERIFY(attributes.size() <= max_attribute_bytes,
                  message.describe() << " has " << attributes.size() << " bytes of attributes; at most "
                                     << max_attribute_bytes << " are allowed");

    std::vector<OutFrame> frames;
    frames.reserve(2 + arrays.size());
    Frame header(header_fixed_bytes + array_descriptor_bytes * arrays.size(), std::byte{0});
    std::memcpy(header.data(), magic.data(), magic.size());
    put<std::uint16_t>(header, 4, protocol_version);
    put<std::uint16_t>(header, 6, static_cast<std::uint16_t>(message.type()));
    put<std::int64_t>(header, 8, message.step());
    put<double>(header, 16, message.time());
    put<std::uint32_t>(header, 24, static_cast<std::uint32_t>(arrays.size()));
    put<std::uint32_t>(header, 28, static_cast<std::uint32_t>(attributes.size()));
    for (std::size_t i = 0; i < arrays.size(); ++i) {
        const std::size_t at = header_fixed_bytes + i * array_descriptor_bytes;
        std::memcpy(header.data() + at, arrays[i].name().data(), arrays[i].name().size());
        put<std::uint32_t>(header, at + 16, static_cast<std::uint32_t>(arrays[i].dtype()));
        put<std::uint32_t>(header, at + 20, arrays[i].rows());
        put<std::uint32_t>(header, at + 24, arrays[i].cols());
    }
    const std::vector<std::size_t> offsets =
        shared.empty() || arrays.empty() ? std::vector<std::size_t>{} : shared_layout(arrays, shared.size());
    const bool in_segment = !offsets.empty();
    if (in_segment) {
        for (std::size_t i = 0; i < arrays.size(); ++i) {
            put<std::uint32_t>(header, header_fixed_bytes + i * array_descriptor_bytes + 28,
                               static_cast<std::uint32_t>(ArrayPlacement::shared_segment));
        }
    }
    frames.push_back({std::move(header), {}, nullptr});
    const auto attribute_bytes = std::as_bytes(std::span(attributes));
    frames.push_back({Frame(attribute_bytes.begin(), attribute_bytes.end()), {}, nullptr});
    for (std::size_t i = 0; i < arrays.size(); ++i) {
        const auto bytes = arrays[i].bytes();
        if (in_segment) {
            if (!bytes.empty()) {
                std::memcpy(shared.data() + offsets[i], bytes.data(), bytes.size());
            }
            Frame offset(shared_offset_bytes);
            put<std::uint64_t>(offset, 0, offsets[i]);
            frames.push_back({std::move(offset), {}, nullptr});
        } else {
            frames.push_back({{}, bytes, arrays[i].storage()});
        }
    }
    return frames;
}

Message decode(std::span<const FrameView> frames, std::span<const std::byte> shared,
               std::shared_ptr<const void> frames_storage) {
    CAPSIM_VERIFY(!frames.empty(), "malformed message: no frames");
    const FrameView header = frames[0];
    CAPSIM_VERIFY(header.size() >= 8 && std::memcmp(header.data(), magic.data(), magic.size()) == 0,
                  "not a capsim message: the first frame does not start with 'CPSM'");
    const auto version = get<std::uint16_t>(header, 4);
    CAPSIM_VERIFY(version == protocol_version, "protocol version mismatch: the peer speaks capsim protocol "
                                               "version "
                                                   << version << ", this program speaks version "
                                                   << protocol_version);
    CAPSIM_VERIFY(header.size() >= header_fixed_bytes, "malformed message: header of "
                                                           << header.size() << " bytes, at least "
                                                           << header_fixed_bytes << " expected");
    const auto type = get<std::uint16_t>(header, 6);
    CAPSIM_VERIFY(is_known_message_type(type), "malformed message: unknown message type " << type);
    const auto array_count = get<std::uint32_t>(header, 24);
    const auto attribute_size = get<std::uint32_t>(header, 28);
    CAPSIM_VERIFY(array_count <= max_arrays_per_message, "malformed message: " << array_count
                                                                               << " arrays declared; at most "
                                                                               << max_arrays_per_message);
    CAPSIM_VERIFY(header.size() == header_fixed_bytes + array_descriptor_bytes * array_count,
                  "malformed message: header of "
                      << header.size() << " bytes for " << array_count << " arrays, expected "
                      << header_fixed_bytes + array_descriptor_bytes * array_count);
    CAPSIM_VERIFY(frames.size() == 2 + std::size_t{array_count},
                  "malformed message: " << frames.size() << " frames for " << array_count
                                        << " arrays, expected " << 2 + std::size_t{array_count});
    CAPSIM_VERIFY(attribute_size <= max_attribute_bytes && frames[1].size() == attribute_size,
                  "malformed message: attribute frame of " << frames[1].size() << " bytes, header says "
                                                           << attribute_size);

    Message message(static_cast<MessageType>(type), get<std::int64_t>(header, 8), get<double>(header, 16));
    decode_attributes(frames[1], message);
    for (std::uint32_t i = 0; i < array_count; ++i) {
        const std::size_t at = header_fixed_bytes + std::size_t{i} * array_descriptor_bytes;
        const char* name_field = reinterpret_cast<const char*>(header.data() + at);
        const std::size_t name_length = strnlen(name_field, array_name_bytes);
        CAPSIM_VERIFY(name_length < array_name_bytes,
                      "malformed message: the name of array " << i << " is not NUL-terminated");
        const std::string name(name_field, name_length);
        const auto dtype = get<std::uint32_t>(header, at + 16);
        const auto rows = get<std::uint32_t>(header, at + 20);
        const auto cols = get<std::uint32_t>(header, at + 24);
        const auto placement = get<std::uint32_t>(header, at + 28);
        const std::size_t element = dtype_bytes(static_cast<Dtype>(dtype));
        CAPSIM_VERIFY(element != 0, "malformed message: array '" << name << "' has unknown dtype " << dtype);
        // rows x cols fits in 64 bits (both are 32-bit); the byte count might not, so compare value counts.
        const std::uint64_t count = std::uint64_t{rows} * cols;
        FrameView data = frames[2 + i];
        const bool in_segment = placement == static_cast<std::uint32_t>(ArrayPlacement::shared_segment);
        if (in_segment) {
            CAPSIM_VERIFY(!shared.empty(), "malformed message: array '"
                                               << name << "' lies in a shared segment, and none was agreed");
            CAPSIM_VERIFY(data.size() == shared_offset_bytes,
                          "malformed message: array '"
                              << name << "' lies in the shared segment, its frame has " << data.size()
                              << " bytes instead of an 8-byte offset");
            const auto offset = get<std::uint64_t>(data, 0);
            // Compare value counts against the room left, as above: no product that can overflow.
            CAPSIM_VERIFY(offset <= shared.size() && (shared.size() - offset) / element >= count,
                          "malformed message: array '"
                              << name << "' of " << rows << " x " << cols << " values at offset " << offset
                              << " reaches past the shared segment's " << shared.size() << " bytes");
            data = shared.subspan(offset, count * element);
        } else {
            CAPSIM_VERIFY(placement == static_cast<std::uint32_t>(ArrayPlacement::inline_frame),
                          "malformed message: array '" << name << "' has unknown placement " << placement);
        }
        CAPSIM_VERIFY(data.size() % element == 0 && data.size() / element == count,
                      "malformed message: array '" << name << "' declares " << rows << " x " << cols
                                                   << " values of " << element << " bytes, its frame has "
                                                   << data.size() << " bytes");
        // An aligned inline frame is viewed where it lies; otherwise (a misaligned frame, or values in the
        // shared half, which the peer writes again after the reply) the array owns a copy of the bytes.
        std::shared_ptr<const void> storage = frames_storage;
        if (!storage || in_segment || reinterpret_cast<std::uintptr_t>(data.data()) % element != 0) {
            auto copy = std::make_shared<const std::vector<std::byte>>(data.begin(), data.end());
            data = *copy;
            storage = std::move(copy);
        }
        message.add(Array(name, static_cast<Dtype>(dtype), std::move(storage), data, rows, cols));
    }
    return message;
}

} // namespace capsim::protocol
