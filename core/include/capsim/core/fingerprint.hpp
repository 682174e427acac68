#pragma once
// FNV-1a 64 (Fowler, Noll, Vo), the one hash of the project: the mesh topology in the handshake (PROTOCOL.md
// §6), the setup a participant's checkpoint belongs to, and the case file a run's checkpoint belongs to.
// Not cryptographic: it tells a different input from the expected one, it does not resist a forger.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace capsim {

class Fingerprint {
public:
    Fingerprint& add(std::span<const std::byte> bytes) {
        for (const std::byte b : bytes) {
            hash_ ^= static_cast<std::uint64_t>(b);
            hash_ *= 1099511628211ull; // the FNV-1a 64-bit prime
        }
        return *this;
    }
    Fingerprint& add(std::string_view text) {
        return add(std::as_bytes(std::span(text.data(), text.size())));
    }
    /// The four bytes of `value`, little-endian whatever the host's order.
    Fingerprint& add_int32(std::int32_t value) {
        const auto bits = static_cast<std::uint32_t>(value);
        const std::byte bytes[] = {std::byte(bits & 0xffu), std::byte((bits >> 8) & 0xffu),
                                   std::byte((bits >> 16) & 0xffu), std::byte((bits >> 24) & 0xffu)};
        return add(bytes);
    }

    std::uint64_t value() const { return hash_; }
    /// 16 lower-case hex digits.
    std::string hex() const;

private:
    std::uint64_t hash_ = 14695981039346656037ull; // the FNV-1a 64-bit offset basis
};

} // namespace capsim
