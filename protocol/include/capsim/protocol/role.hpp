#pragma once
// The roles a participant plays (PROTOCOL.md §5), declared once: the enum the code uses and the names on
// the wire, in hellos, launch files, recordings and checkpoints.

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace capsim::protocol {

enum class Role { membrane, fluid };

/// Every role, in the order the coupler talks to them in a step (the membrane's forces go on to the fluid).
inline constexpr std::array<Role, 2> all_roles{Role::membrane, Role::fluid};

/// "membrane" or "fluid".
constexpr std::string_view role_name(Role role) {
    return role == Role::membrane ? "membrane" : "fluid";
}

/// The role called `name`, or nothing for any other name.
constexpr std::optional<Role> role_named(std::string_view name) {
    for (Role role : all_roles) {
        if (role_name(role) == name) {
            return role;
        }
    }
    return std::nullopt;
}

inline std::string to_string(Role role) {
    return std::string(role_name(role));
}

} // namespace capsim::protocol
