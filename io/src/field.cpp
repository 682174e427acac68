#include "capsim/io/field.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/names.hpp"

#include <algorithm>
#include <set>

namespace capsim::io {

const Field& find_field(std::span<const Field> fields, const std::string& name, const std::string& what) {
    const auto found =
        std::find_if(fields.begin(), fields.end(), [&](const Field& f) { return f.name == name; });
    if (found == fields.end()) {
        std::vector<std::string> names;
        for (const auto& f : fields) {
            names.push_back(f.name);
        }
        fail(unknown_name_message(what, name, names));
    }
    return *found;
}

void verify_fields(std::span<const FieldView> fields, std::size_t count, const std::string& count_name,
                   const std::string& kind, const std::string& where) {
    std::set<std::string> seen;
    for (const auto& field : fields) {
        CAPSIM_VERIFY(!field.name.empty(), "a " << kind << " of " << where << " has no name");
        CAPSIM_VERIFY(seen.insert(field.name).second,
                      where << " has two " << kind << "s named '" << field.name << "'");
        CAPSIM_VERIFY(field.components >= 1, kind << " '" << field.name << "' of " << where << " has "
                                                  << field.components << " components; it needs at least 1");
        const std::size_t expected = count * static_cast<std::size_t>(field.components);
        CAPSIM_VERIFY(field.values.size() == expected,
                      kind << " '" << field.name << "' of " << where << " has " << field.values.size()
                           << " values; expected " << field.components << " components x " << count << " "
                           << count_name << " = " << expected);
    }
}

} // namespace capsim::io
