#pragma once
// The roles a participant plays (PROTOCOL.md §5), declared once: the enum the code uses and the names on
// the wire, in hellos, launch files, recordings and checkpoints. The membrane role has instances, one per
// membrane participant of a run (PROTOCOL.md §6, "Several membrane participants"): the first is
// "membrane", as in a run of one, the k-th (k >= 2) "membrane-k".

#include <array>
#include <cstddef>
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

/// The role called `name` ("membrane" or "fluid"), or nothing for any other name.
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

/// The name of the `index`-th membrane participant (from 0): "membrane", then "membrane-2", "membrane-3".
inline std::string membrane_instance_name(std::size_t index) {
    std::string name(role_name(Role::membrane));
    if (index > 0) {
        name.append("-").append(std::to_string(index + 1));
    }
    return name;
}

/// The role a participant of this name plays: role_named(name), or the membrane for "membrane-k" (k >= 2,
/// without leading zeros); nothing for any other name. Every role name a run may use passes.
constexpr std::optional<Role> role_of_instance(std::string_view name) {
    if (const auto role = role_named(name)) {
        return role;
    }
    const std::string_view prefix = "membrane-";
    if (name.size() <= prefix.size() || name.substr(0, prefix.size()) != prefix ||
        name[prefix.size()] == '0' || name.size() > prefix.size() + 6) {
        return std::nullopt;
    }
    std::size_t k = 0;
    for (const char c : name.substr(prefix.size())) {
        if (c < '0' || c > '9') {
            return std::nullopt;
        }
        k = 10 * k + static_cast<std::size_t>(c - '0');
    }
    return k >= 2 ? std::optional(Role::membrane) : std::nullopt;
}

} // namespace capsim::protocol
