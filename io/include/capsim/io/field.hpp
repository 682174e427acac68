#pragma once
// Named arrays handed to the writers (FieldView, a view) and returned by the readers (Field, owning).
// Layout as everywhere in capsim: node-major with the components fastest, so a velocity field over N nodes
// is u0x u0y u0z u1x ... and values.size() == count * components.

#include <span>
#include <string>
#include <vector>

namespace capsim::io {

/// A field to write: `components` values per node (or per cell), node-major.
struct FieldView {
    std::string name;
    int components = 1;
    std::span<const double> values;
};

/// A field read back from a file.
struct Field {
    std::string name;
    int components = 1;
    std::vector<double> values;

    /// Number of nodes (or cells) the field covers: values.size() / components.
    std::size_t count() const { return values.size() / static_cast<std::size_t>(components); }
    FieldView view() const { return {name, components, values}; }
};

/// The field called `name` among `fields`; when there is none, throws capsim::Error with `what` (the kind,
/// e.g. "point field"), the name, the closest match and the names present.
const Field& find_field(std::span<const Field> fields, const std::string& name, const std::string& what);

/// Checks a set of fields before it is written: names non-empty and unique, components >= 1 and
/// values.size() == count * components. `kind` and `where` name the set and the file in the error
/// ("point field 'velocity' of surface 'out.vtp' has 10 values; expected 3 components x 4 nodes = 12").
void verify_fields(std::span<const FieldView> fields, std::size_t count, const std::string& count_name,
                   const std::string& kind, const std::string& where);

} // namespace capsim::io
