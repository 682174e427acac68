#pragma once
// What the case reader shares between its files (case_file.cpp, case_checks.cpp, case_capsules.cpp): the
// problems of a file collected and thrown at once, the check of one value against its declaration, and the
// reading of the capsules' tables ([capsule], [[capsules]], [suspension]).

#include "case_schema.hpp"

#include "capsim/core/error.hpp"
#include "capsim/coupler/case_config.hpp"

#include <toml.hpp>

#include <algorithm>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace capsim::coupler::detail {

/// `text` with every byte that is not part of valid UTF-8 written as \xNN, so that an error echoing a case
/// file's text stays printable and valid UTF-8 (a terminal, a log, a JSON report).
std::string escape_invalid_utf8(const std::string& text);

/// Every problem of a case file, each with its line, thrown together in one capsim::Error.
class Problems {
public:
    void add(unsigned line, std::string text) { items_.emplace_back(line, std::move(text)); }
    void throw_if_any(const std::string& path) {
        if (items_.empty()) {
            return;
        }
        std::stable_sort(items_.begin(), items_.end(),
                         [](const auto& a, const auto& b) { return a.first < b.first; });
        std::string text = "case file " + path + ": " + std::to_string(items_.size()) +
                           (items_.size() == 1 ? " problem" : " problems");
        for (const auto& [line, what] : items_) {
            text += "\n  line " + std::to_string(line) + ": " + what;
        }
        throw Error(escape_invalid_utf8(text));
    }

private:
    std::vector<std::pair<unsigned, std::string>> items_;
};

/// Checks one value against its declaration; returns the problem or "".
std::string check_value(const Key& key, const toml::value& v);

/// "unknown key 'table.name'" with the closest key of the table, where the name belongs if elsewhere, and the
/// table's keys.
std::string unknown_key_message(const std::string& table, const std::string& name,
                                const std::vector<std::string>& keys);

/// The checks of one capsule's keys among themselves; `prefix` is how the messages name its table
/// ("capsule", "capsules[2]"), `line_of` gives the line of one of its keys, `C_given` whether C was set.
void check_capsule(const CapsuleConfig& capsule, const std::string& prefix,
                   const std::function<unsigned(const char*)>& line_of, bool C_given, Problems& problems);

/// [capsule] and every [[capsules]] entry, for what applies to each (a relative mesh_file).
std::vector<CapsuleConfig*> capsule_tables(CaseConfig& config);

/// The capsules of the run: each [[capsules]] entry is [capsule] (or the defaults) with the entry's keys
/// set; without the list, [capsule] alone. Names default to capsule1, capsule2, ... and must be unique.
void read_capsule_list(const toml::value& root, CaseConfig& config, Problems& problems);

/// A suspension's capsules in place of [capsule] alone, generated once the rest of the case is valid (they
/// depend on the box, the grids and [capsule]); its refusals name the line of the key they are about.
void read_suspension(const toml::value& root, CaseConfig& config, Problems& problems);

} // namespace capsim::coupler::detail
