// Reading a case file: every key checked against the schema (case_schema.hpp), then the combinations of
// keys; the splitting of participant commands into words; the reference of every key.
#include "case_schema.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/names.hpp"
#include "capsim/coupler/case_config.hpp"
#include "capsim/membrane/mesh.hpp"

#include <toml.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

namespace capsim::coupler {

using namespace detail;

namespace {

/// `text` with every byte that is not part of valid UTF-8 written as \xNN, so that an error echoing a case
/// file's text stays printable and valid UTF-8 (a terminal, a log, a JSON report).
std::string escape_invalid_utf8(const std::string& text) {
    std::string out;
    const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
    for (std::size_t i = 0; i < text.size();) {
        const unsigned char c = byte(i);
        // The length of the sequence c opens, and the range of its second byte (no overlong forms, no
        // surrogates, nothing above U+10FFFF).
        std::size_t length = 0;
        unsigned char low = 0x80, high = 0xBF;
        if (c < 0x80) {
            length = 1;
        } else if (c >= 0xC2 && c <= 0xDF) {
            length = 2;
        } else if (c >= 0xE0 && c <= 0xEF) {
            length = 3;
            low = c == 0xE0 ? 0xA0 : 0x80;
            high = c == 0xED ? 0x9F : 0xBF;
        } else if (c >= 0xF0 && c <= 0xF4) {
            length = 4;
            low = c == 0xF0 ? 0x90 : 0x80;
            high = c == 0xF4 ? 0x8F : 0xBF;
        }
        bool valid = length > 0 && i + length <= text.size();
        for (std::size_t k = 1; valid && k < length; ++k) {
            const unsigned char next = byte(i + k);
            valid = k == 1 ? next >= low && next <= high : next >= 0x80 && next <= 0xBF;
        }
        if (valid) {
            out.append(text, i, length);
            i += length;
        } else {
            char escaped[8];
            std::snprintf(escaped, sizeof escaped, "\\x%02X", c);
            out += escaped;
            ++i;
        }
    }
    return out;
}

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
std::string check_value(const Key& key, const toml::value& v) {
    const std::string where = "'" + key.full_name() + "'";
    double number = 0.0;
    switch (key.kind) {
    case Kind::number:
        if (!v.is_floating() && !v.is_integer()) {
            return where + " must be a number, not " + type_name(v);
        }
        number = v.is_integer() ? static_cast<double>(v.as_integer()) : v.as_floating();
        if (!std::isfinite(number)) {
            return where + " must be finite";
        }
        break;
    case Kind::integer:
        if (!v.is_integer()) {
            return where + " must be an integer, not " + type_name(v);
        }
        number = static_cast<double>(v.as_integer());
        break;
    case Kind::boolean:
        if (!v.is_boolean()) {
            return where + " must be true or false, not " + type_name(v);
        }
        return {};
    case Kind::interval: {
        if (v.is_string() && v.as_string().str == "none") {
            return {};
        }
        if (!v.is_array() || v.as_array().size() != 2 ||
            !std::all_of(v.as_array().begin(), v.as_array().end(),
                         [](const toml::value& x) { return x.is_integer() || x.is_floating(); })) {
            return where + " must be [lower, upper] (two numbers) or \"none\", not " + type_name(v);
        }
        const double lower = number_of(v.as_array().at(0));
        const double upper = number_of(v.as_array().at(1));
        if (!(std::isfinite(lower) && std::isfinite(upper) && lower < upper)) {
            return where + " = [" + format_value(lower) + ", " + format_value(upper) +
                   "] must have finite bounds with lower < upper";
        }
        if (key.range && !(key.range->contains(lower) && key.range->contains(upper))) {
            return where + " = [" + format_value(lower) + ", " + format_value(upper) +
                   "] is out of range; both bounds in " + key.range->text();
        }
        return {};
    }
    case Kind::vector3: {
        if (!v.is_array() || v.as_array().size() != 3 ||
            !std::all_of(v.as_array().begin(), v.as_array().end(),
                         [](const toml::value& x) { return x.is_integer() || x.is_floating(); })) {
            return where + " must be [x, y, z] (three numbers), not " + type_name(v);
        }
        for (const toml::value& x : v.as_array()) {
            const double component = number_of(x);
            if (!std::isfinite(component) || (key.range && !key.range->contains(component))) {
                return where + " = " +
                       format_value(std::array<double, 3>{number_of(v.as_array().at(0)),
                                                          number_of(v.as_array().at(1)),
                                                          number_of(v.as_array().at(2))}) +
                       " is out of range; each component in " + (key.range ? key.range->text() : "finite");
            }
        }
        return {};
    }
    case Kind::text:
        if (!v.is_string()) {
            return where + " must be a string, not " + type_name(v);
        }
        if (!key.choices.empty() &&
            std::find(key.choices.begin(), key.choices.end(), v.as_string().str) == key.choices.end()) {
            return where + ": " + unknown_name_message("value", v.as_string().str, key.choices);
        }
        return {};
    }
    if (key.range && !key.range->contains(number)) {
        std::ostringstream out;
        out.precision(17);
        out << where << " = " << number << " is out of range; allowed: " << key.range->text();
        return out.str();
    }
    return {};
}

std::string unknown_key_message(const std::string& table, const std::string& name,
                                const std::vector<std::string>& keys) {
    std::string text = "unknown key '" + table + "." + name + "'";
    if (const std::string closest = closest_name(name, keys); !closest.empty()) {
        text += "; did you mean '" + table + "." + closest + "'?";
    }
    for (const auto& key : schema()) {
        if (key.name == name && key.table != table) {
            text += " ('" + name + "' belongs in [" + key.table + "])";
        }
    }
    return text + " keys of [" + table + "]: " + join_names(keys);
}

/// The checks of one capsule's keys among themselves; `prefix` is how the messages name its table
/// ("capsule", "capsules[2]"), `line_of` gives the line of one of its keys, `C_given` whether C was set.
template <class LineOf>
void check_capsule(const CapsuleConfig& capsule, const std::string& prefix, LineOf&& line_of, bool C_given,
                   Problems& problems) {
    const std::string p = prefix + ".";
    if (capsule.shape == "sphere" && capsule.aspect_ratio != 1.0) {
        problems.add(line_of("aspect_ratio"),
                     "'" + p + "aspect_ratio' = " + format_value(capsule.aspect_ratio) + " needs " + p +
                         "shape = \"oblate\" (a sphere has aspect ratio 1)");
    }
    if (capsule.shape == "mesh" && capsule.mesh_file.empty()) {
        problems.add(line_of("shape"), p + "shape = \"mesh\" needs '" + p + "mesh_file'");
    }
    if (capsule.shape != "mesh" && !capsule.mesh_file.empty()) {
        problems.add(line_of("mesh_file"), "'" + p + "mesh_file' needs " + p + "shape = \"mesh\"");
    }
    // C has no default: a Skalak membrane without it would silently be one of no area resistance.
    if (capsule.law == "skalak" && !C_given) {
        problems.add(line_of("law"), p + "law = \"skalak\" needs '" + p +
                                         "C', the area-dilation to shear modulus ratio (allowed: " +
                                         find_key("capsule", "C")->range->text() + ")");
    }
    if (capsule.law != "skalak" && capsule.C != 0.0) {
        problems.add(line_of("C"), "'" + p + "C' applies to law = \"skalak\" only");
    }
    const auto allowed = [](char ch) {
        return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
               ch == '_' || ch == '-';
    };
    // A name becomes part of column names and file names: letters, digits, _ and - only.
    if (capsule.name.size() > 32 || !std::all_of(capsule.name.begin(), capsule.name.end(), allowed)) {
        problems.add(line_of("name"), "'" + p + "name' = \"" + capsule.name +
                                          "\": a capsule's name has at most 32 letters, digits, _ or -");
    }
}

void check_combinations(const CaseConfig& c, const toml::value& root, Problems& problems) {
    const auto line_of = [&](const char* table, const char* key) -> unsigned {
        if (root.contains(table) && root.at(table).is_table() && root.at(table).contains(key)) {
            return root.at(table).at(key).location().line();
        }
        return 1;
    };
    if (!root.contains(capsule_list_table)) { // with a list, [capsule] is what its entries start from
        check_capsule(
            c.capsule, "capsule", [&](const char* key) { return line_of("capsule", key); },
            root.contains("capsule") && root.at("capsule").contains("C"), problems);
    }
    const MembraneSolverConfig spring_defaults;
    const bool springs = std::any_of(c.capsules.begin(), c.capsules.end(), [&](const CapsuleConfig& capsule) {
        return (capsule.solver.empty() ? c.membrane_solver.solver : capsule.solver) == "spring-network";
    });
    if (c.membrane_solver.solver != "spring-network" && !springs) {
        for (const auto& [key, value, fallback] :
             {std::tuple{"bending", c.membrane_solver.bending, spring_defaults.bending},
              {"spring_x0", c.membrane_solver.spring_x0, spring_defaults.spring_x0},
              {"global_area_modulus", c.membrane_solver.global_area_modulus,
               spring_defaults.global_area_modulus},
              {"volume_modulus", c.membrane_solver.volume_modulus, spring_defaults.volume_modulus}}) {
            if (value != fallback) {
                problems.add(line_of("membrane", key), std::string("'membrane.") + key +
                                                           "' needs membrane.solver = \"spring-network\"");
            }
        }
    }
    for (const auto& [role, command] :
         {std::pair{"membrane", &c.membrane.command}, {"fluid", &c.fluid.command}}) {
        try {
            (void)command_words(*command);
        } catch (const Error& e) {
            problems.add(line_of(role, "command"), "'" + std::string(role) + ".command': " + e.what());
        }
    }
    // Plain tcp beyond loopback would let anyone who reaches the port take part in the run.
    const bool loopback = c.transport.host == "127.0.0.1" || c.transport.host == "localhost" ||
                          c.transport.host == "::1" || c.transport.host.rfind("127.", 0) == 0;
    if (c.transport.kind == "tcp" && !c.transport.curve && !loopback) {
        problems.add(line_of("transport", "curve"),
                     "transport.curve = false with transport.host = \"" + c.transport.host +
                         "\": plain tcp is allowed on loopback only; beyond it the run needs CURVE (remove "
                         "transport.curve, or bind 127.0.0.1)");
    }
}

/// The index of the last character of the TOML string that opens at text[i] (a quote), counting the newlines
/// it holds into `line`. An unterminated one-line string ends before its newline.
std::size_t string_end(const std::string& text, std::size_t i, unsigned& line) {
    const char quote = text[i];
    const std::size_t width = text.compare(i, 3, std::string(3, quote)) == 0 ? 3 : 1;
    const std::string closing(width, quote);
    for (std::size_t j = i + width; j < text.size(); ++j) {
        if (text.compare(j, width, closing) == 0) {
            return j + width - 1;
        }
        if (quote == '"' && text[j] == '\\' && j + 1 < text.size()) {
            ++j; // an escaped character (a line-ending backslash escapes the newline)
        }
        if (text[j] == '\n') {
            if (width == 1) {
                return j - 1;
            }
            ++line;
        }
    }
    return text.size() - 1;
}

/// Refuses arrays and inline tables nested deeper than any case file needs, before the TOML parser sees the
/// text: toml11 parses nesting by recursion, and a few thousand levels (a 12 KB file of '[', or of
/// "a = {b = ") exhaust its stack. Brackets in strings and comments do not count.
void check_nesting(const std::string& text, const std::string& path) {
    constexpr int max_depth = 32;
    int depth = 0;
    unsigned line = 1;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (c == '\n') {
            ++line;
        } else if (c == '#') {
            i = std::min(text.find('\n', i), text.size()) - 1;
        } else if (c == '"' || c == '\'') {
            i = string_end(text, i, line);
        } else if (c == '[' || c == '{') {
            CAPSIM_VERIFY(++depth <= max_depth, "case file " << path << ": line " << line
                                                             << ": arrays and inline tables nested more than "
                                                             << max_depth << " levels deep; at most "
                                                             << max_depth << " are allowed");
        } else if (c == ']' || c == '}') {
            depth = std::max(depth - 1, 0);
        }
    }
}

/// [capsule] and every [[capsules]] entry, for what applies to each (a relative mesh_file).
std::vector<CapsuleConfig*> capsule_tables(CaseConfig& config) {
    std::vector<CapsuleConfig*> tables{&config.capsule};
    for (CapsuleConfig& capsule : config.capsules) {
        tables.push_back(&capsule);
    }
    return tables;
}

/// Checks one key of a capsule table and sets it on `config.capsule`; false with the problem added if not.
bool assign_capsule_key(const std::string& prefix, const std::string& name, const toml::value& value,
                        CaseConfig& config, Problems& problems) {
    const Key* key = find_key("capsule", name);
    if (key == nullptr) {
        std::string text = "unknown key '" + prefix + "." + name + "'";
        if (const std::string closest = closest_name(name, key_names("capsule")); !closest.empty()) {
            text += "; did you mean '" + prefix + "." + closest + "'?";
        }
        problems.add(value.location().line(),
                     text + " keys of a capsule: " + join_names(key_names("capsule")));
        return false;
    }
    std::string problem = check_value(*key, value);
    if (!problem.empty()) {
        // The checks name the key as [capsule]'s: name the entry instead.
        problem.replace(problem.find("capsule."), 8, prefix + ".");
        problems.add(value.location().line(), problem);
        return false;
    }
    key->assign(config, value);
    return true;
}

/// The capsules of the run: each [[capsules]] entry is [capsule] (or the defaults) with the entry's keys
/// set; without the list, [capsule] alone. Names default to capsule1, capsule2, ... and must be unique.
void read_capsule_list(const toml::value& root, CaseConfig& config, Problems& problems) {
    if (!root.contains(capsule_list_table)) {
        config.capsules = {config.capsule};
    } else if (!root.at(capsule_list_table).is_array() ||
               !std::all_of(root.at(capsule_list_table).as_array().begin(),
                            root.at(capsule_list_table).as_array().end(),
                            [](const toml::value& v) { return v.is_table(); })) {
        problems.add(root.at(capsule_list_table).location().line(),
                     "'capsules' must be a list of tables, each opened by [[capsules]]");
        return;
    }
    const bool template_C = root.contains("capsule") && root.at("capsule").contains("C");
    std::size_t index = 0;
    for (const toml::value& entry : root.contains(capsule_list_table) ? root.at(capsule_list_table).as_array()
                                                                      : std::vector<toml::value>{}) {
        const std::string prefix = "capsules[" + std::to_string(index++) + "]";
        CaseConfig one;
        one.capsule = config.capsule;
        for (const auto& [name, value] : entry.as_table()) {
            assign_capsule_key(prefix, name, value, one, problems);
        }
        const auto line_of = [&](const char* key) -> unsigned {
            return entry.contains(key) ? entry.at(key).location().line() : entry.location().line();
        };
        check_capsule(one.capsule, prefix, line_of, template_C || entry.contains("C"), problems);
        config.capsules.push_back(one.capsule);
    }
    if (root.contains(capsule_list_table) && config.capsules.empty()) {
        problems.add(root.at(capsule_list_table).location().line(), "'capsules' holds no capsule");
    }
    for (std::size_t i = 0; i < config.capsules.size(); ++i) {
        CapsuleConfig& capsule = config.capsules[i];
        capsule.name = capsule_name(capsule, i);
        for (std::size_t j = 0; j < i; ++j) {
            if (config.capsules[j].name == capsule.name) {
                problems.add(1, "two capsules are named \"" + capsule.name + "\" (capsules[" +
                                    std::to_string(j) + "] and capsules[" + std::to_string(i) +
                                    "]): names must be unique");
            }
        }
    }
}

} // namespace

std::vector<std::string> command_words(const std::string& command) {
    std::vector<std::string> words;
    std::string word;
    bool in_word = false;
    for (std::size_t i = 0; i < command.size(); ++i) {
        const char c = command[i];
        if (c == ' ' || c == '\t' || c == '\n') {
            if (in_word) {
                words.push_back(word);
                word.clear();
                in_word = false;
            }
            continue;
        }
        in_word = true;
        if (c == '\'') {
            const auto end = command.find('\'', i + 1);
            CAPSIM_VERIFY(end != std::string::npos, "the command '" << command << "' has an unterminated '");
            word.append(command, i + 1, end - i - 1);
            i = end;
        } else if (c == '"') {
            std::size_t j = i + 1;
            for (; j < command.size() && command[j] != '"'; ++j) {
                if (command[j] == '\\' && j + 1 < command.size() &&
                    (command[j + 1] == '"' || command[j + 1] == '\\')) {
                    ++j;
                }
                word.push_back(command[j]);
            }
            CAPSIM_VERIFY(j < command.size(), "the command '" << command << "' has an unterminated \"");
            i = j;
        } else if (c == '\\') {
            CAPSIM_VERIFY(i + 1 < command.size(), "the command '" << command << "' ends in a backslash");
            word.push_back(command[++i]);
        } else {
            word.push_back(c);
        }
    }
    if (in_word) {
        words.push_back(word);
    }
    return words;
}

CaseConfig parse_case(const std::string& text, const std::string& path, const std::string& case_folder,
                      const std::string& default_name) {
    check_nesting(text, path);
    std::istringstream stream(text);
    toml::value root;
    try {
        root = toml::parse(stream, path);
    } catch (const std::exception& e) {
        fail(escape_invalid_utf8("case file " + path + " is not valid TOML:\n" + e.what()));
    }
    // An empty file (or one of comments only) would silently run every default: a wrong or truncated file
    // must not pass for the default case.
    CAPSIM_VERIFY(!root.as_table().empty(),
                  "case file " << path
                               << " sets nothing (no table, no key): give the keys to change (./capsim "
                                  "run without a case file runs the default case, cases/default.toml)");
    CaseConfig config;
    config.path = path;
    config.text = text;
    config.name = default_name.empty() ? std::filesystem::path(path).stem().string() : default_name;
    Problems problems;
    const auto tables = table_names();
    for (const auto& [table_name, table] : root.as_table()) {
        const unsigned table_line = table.location().line();
        if (table_name == capsule_list_table) {
            continue; // read after [capsule], which its entries start from
        }
        if (std::find(tables.begin(), tables.end(), table_name) == tables.end()) {
            std::string hint;
            for (const auto& key : schema()) {
                if (key.name == table_name) {
                    hint = "; did you mean '" + key.full_name() + "' (keys belong in their table)?";
                    break;
                }
            }
            problems.add(table_line, hint.empty() ? unknown_name_message("table", table_name, tables)
                                                  : "key '" + table_name + "' outside any table" + hint);
            continue;
        }
        if (!table.is_table()) {
            problems.add(table_line, "'" + table_name + "' must be a table [" + table_name + "]");
            continue;
        }
        const auto keys = key_names(table_name);
        for (const auto& [name, value] : table.as_table()) {
            const unsigned line = value.location().line();
            if (table_name == case_table && name == "name") {
                if (!value.is_string() || value.as_string().str.empty()) {
                    problems.add(line, "'case.name' must be a non-empty string");
                } else {
                    config.name = value.as_string().str;
                }
                continue;
            }
            const Key* key = find_key(table_name, name);
            if (key == nullptr) {
                problems.add(line, unknown_key_message(table_name, name, keys));
                continue;
            }
            if (std::string problem = check_value(*key, value); !problem.empty()) {
                problems.add(line, problem);
                continue;
            }
            key->assign(config, value);
        }
    }
    read_capsule_list(root, config, problems);
    problems.throw_if_any(path);
    check_combinations(config, root, problems);
    problems.throw_if_any(path);
    // A path in a case file is relative to the case file's folder, not to where the program runs.
    const std::filesystem::path folder =
        case_folder.empty() ? std::filesystem::path(path).parent_path() : std::filesystem::path(case_folder);
    for (CapsuleConfig* capsule : capsule_tables(config)) {
        if (!capsule->mesh_file.empty() && std::filesystem::path(capsule->mesh_file).is_relative()) {
            capsule->mesh_file = (folder / capsule->mesh_file).lexically_normal().string();
        }
    }
    return config;
}

CaseConfig read_case_file(const std::string& path, const std::string& case_folder,
                          const std::string& default_name, const std::string& origin) {
    if (!origin.empty()) {
        try {
            return read_case_file(path, case_folder, default_name);
        } catch (const capsim::Error& e) { // the user's file named beside the copy the run reads
            throw capsim::Error(std::string(e.what()) + "\n  (" + path + " is the run's copy of " + origin +
                                ")");
        }
    }
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    CAPSIM_VERIFY(in, "cannot read case file " << path);
    // A case file is a page of keys; anything larger is not one (and would be read whole into memory).
    constexpr std::streamoff max_bytes = 1 << 20;
    const std::streamoff bytes = in.tellg();
    CAPSIM_VERIFY(bytes <= max_bytes,
                  "case file " << path << " has " << bytes << " bytes; a case file is at most " << max_bytes);
    in.seekg(0);
    std::stringstream text;
    text << in.rdbuf();
    return parse_case(text.str(), path, case_folder, default_name);
}

std::string capsule_name(const CapsuleConfig& capsule, std::size_t index) {
    return capsule.name.empty() ? "capsule" + std::to_string(index + 1) : capsule.name;
}

std::string run_folder_prefix(const std::string& case_name) {
    std::string out;
    for (const char c : case_name) {
        const bool safe = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                          c == '.' || c == '_' || c == '-' || c == '=';
        out += safe ? c : '-';
        if (out.size() == 64) {
            break;
        }
    }
    if (!out.empty() && (out[0] == '.' || out[0] == '-')) {
        out[0] = '_';
    }
    return out.empty() ? "case" : out;
}

std::string case_reference() {
    const CaseConfig defaults;
    std::string out = "| key | type | default | allowed | meaning |\n| --- | --- | --- | --- | --- |\n";
    out += "| `case.name` | string | the file's stem | non-empty | prefix of the run folder |\n";
    for (const auto& key : schema()) {
        std::string allowed;
        if (key.range) {
            allowed = key.range->text();
        } else if (!key.choices.empty()) {
            allowed = join_names(key.choices, " \\| ");
        } else {
            allowed = "any";
        }
        std::string type = kind_name(key.kind);
        type = type.substr(type.find(' ') + 1);
        out += "| `" + key.full_name() + "` | " + type + " | `" + key.default_text(defaults) + "` | " +
               allowed + " | " + key.doc + " |\n";
    }
    return out;
}

std::vector<std::string> differing_keys(const CaseConfig& a, const CaseConfig& b) {
    std::vector<std::string> keys;
    const auto list_a = a.capsule_list();
    const auto list_b = b.capsule_list();
    const bool one_each = list_a.size() == 1 && list_b.size() == 1;
    for (const auto& key : schema()) {
        if (key.table != "capsule") {
            if (key.default_text(a) != key.default_text(b)) {
                keys.push_back(key.full_name());
            }
            continue;
        }
        // A capsule's keys: as [capsule]'s when both cases hold one capsule, else entry by entry.
        for (std::size_t i = 0; i < std::max(list_a.size(), list_b.size()); ++i) {
            CaseConfig one_a, one_b;
            one_a.capsule = i < list_a.size() ? list_a[i] : CapsuleConfig{};
            one_b.capsule = i < list_b.size() ? list_b[i] : CapsuleConfig{};
            for (CapsuleConfig* capsule : {&one_a.capsule, &one_b.capsule}) { // a name by default, as read
                capsule->name = capsule_name(*capsule, i);
            }
            if (i >= list_a.size() || i >= list_b.size() ||
                key.default_text(one_a) != key.default_text(one_b)) {
                keys.push_back(one_each ? key.full_name()
                                        : "capsules[" + std::to_string(i) + "]." + key.name);
            }
        }
    }
    return keys;
}

} // namespace capsim::coupler
