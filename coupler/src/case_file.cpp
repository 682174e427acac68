// The case-file schema: each key declared once with its type, range or choices, meaning, and the member
// it sets (the default is that member's initialiser). Parsing checks every key against it.
#include "capsim/core/error.hpp"
#include "capsim/core/names.hpp"
#include "capsim/coupler/case_config.hpp"
#include "capsim/coupler/integrator.hpp"
#include "capsim/membrane/law.hpp"
#include "capsim/membrane/mesh.hpp"

#include <toml.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <tuple>

namespace capsim::coupler {

namespace {

enum class Kind { number, integer, boolean, text, interval };

struct Range {
    double min;
    double max;
    bool min_open = false;
    bool max_open = false;

    bool contains(double v) const {
        return (min_open ? v > min : v >= min) && (max_open ? v < max : v <= max);
    }
    std::string text() const {
        std::ostringstream out;
        out << (min_open ? "(" : "[") << min << ", " << max << (max_open ? ")" : "]");
        return out.str();
    }
};

struct Key {
    std::string table;
    std::string name;
    Kind kind;
    std::optional<Range> range;
    std::vector<std::string> choices;
    std::string doc;
    std::function<void(CaseConfig&, const toml::value&)> assign;
    std::function<std::string(const CaseConfig&)> default_text;

    std::string full_name() const { return table + "." + name; }
};

template <class T>
constexpr Kind kind_of() {
    if constexpr (std::is_same_v<T, double>) {
        return Kind::number;
    } else if constexpr (std::is_same_v<T, int>) {
        return Kind::integer;
    } else if constexpr (std::is_same_v<T, bool>) {
        return Kind::boolean;
    } else if constexpr (std::is_same_v<T, Interval>) {
        return Kind::interval;
    } else {
        static_assert(std::is_same_v<T, std::string>);
        return Kind::text;
    }
}

std::string format_value(double v) {
    std::ostringstream out;
    out << v;
    return out.str();
}
std::string format_value(int v) {
    return std::to_string(v);
}
std::string format_value(bool v) {
    return v ? "true" : "false";
}
std::string format_value(const std::string& v) {
    return "\"" + v + "\"";
}
std::string format_value(const Interval& v) {
    return v.enabled ? "[" + format_value(v.lower) + ", " + format_value(v.upper) + "]" : "\"none\"";
}

/// A number of a TOML value already checked to be one.
double number_of(const toml::value& v) {
    return v.is_integer() ? static_cast<double>(v.as_integer()) : v.as_floating();
}

template <class S, class T>
Key declare(std::string table, std::string name, S CaseConfig::*section, T S::*member, std::string doc,
            std::optional<Range> range = {}, std::vector<std::string> choices = {}) {
    Key key{std::move(table),   std::move(name), kind_of<T>(), range,
            std::move(choices), std::move(doc),  {},           {}};
    key.assign = [section, member](CaseConfig& c, const toml::value& v) {
        if constexpr (std::is_same_v<T, double>) {
            (c.*section).*member = v.is_integer() ? static_cast<double>(v.as_integer()) : v.as_floating();
        } else if constexpr (std::is_same_v<T, int>) {
            (c.*section).*member = static_cast<int>(v.as_integer());
        } else if constexpr (std::is_same_v<T, bool>) {
            (c.*section).*member = v.as_boolean();
        } else if constexpr (std::is_same_v<T, Interval>) {
            Interval interval;
            if (v.is_array()) {
                interval = {true, number_of(v.as_array().at(0)), number_of(v.as_array().at(1))};
            }
            (c.*section).*member = interval;
        } else {
            (c.*section).*member = v.as_string().str;
        }
    };
    key.default_text = [section, member](const CaseConfig& c) { return format_value((c.*section).*member); };
    return key;
}

const std::vector<Key>& schema() {
    static const std::vector<Key> keys = [] {
        std::vector<Key> k;
        k.push_back(declare("capsule", "shape", &CaseConfig::capsule, &CapsuleConfig::shape,
                            "unstressed shape: a sphere, an oblate spheroid (eq. 3), or a mesh file", {},
                            {"sphere", "oblate", "mesh"}));
        k.push_back(declare("capsule", "aspect_ratio", &CaseConfig::capsule, &CapsuleConfig::aspect_ratio,
                            "b/a of the oblate spheroid, symmetry axis along z (eq. 3)",
                            Range{0.0, 1.0, true, false}));
        k.push_back(declare("capsule", "law", &CaseConfig::capsule, &CapsuleConfig::law,
                            "membrane law: neo-Hookean (eq. 1) or Skalak (eq. 2)", {},
                            membrane::law_names()));
        k.push_back(declare("capsule", "C", &CaseConfig::capsule, &CapsuleConfig::C,
                            "Skalak area-dilation to shear modulus ratio (skalak only)", Range{0.0, 1e5}));
        k.push_back(declare("capsule", "G", &CaseConfig::capsule, &CapsuleConfig::G,
                            "capillary number G = mu k a / E", Range{0.0, 10.0, true, false}));
        k.push_back(declare("capsule", "mesh_base", &CaseConfig::capsule, &CapsuleConfig::mesh_base,
                            "polyhedron whose faces are split into 4^mesh_level triangles", {},
                            membrane::base_polyhedron_names()));
        k.push_back(declare("capsule", "mesh_level", &CaseConfig::capsule, &CapsuleConfig::mesh_level,
                            "subdivision level (octahedron 5: 4098 nodes; icosahedron 4: 2562 nodes)",
                            Range{0.0, 7.0}));
        k.push_back(declare("capsule", "mesh_file", &CaseConfig::capsule, &CapsuleConfig::mesh_file,
                            "closed .off surface in units of a, centred at the origin (shape = \"mesh\")"));
        k.push_back(declare("capsule", "keep_volume", &CaseConfig::capsule, &CapsuleConfig::keep_volume,
                            "after every step move the nodes along the volume gradient, the least change "
                            "that restores the enclosed volume (node mean and rigid motion kept); the "
                            "volume it restores is the diagnostics' volume_correction"));
        k.push_back(declare("flow", "Re", &CaseConfig::flow, &FlowConfig::Re,
                            "Reynolds number k a^2 / nu (the paper neglects inertia: keep it <= 0.1)",
                            Range{0.0, 10.0, true, false}));
        k.push_back(declare("flow", "kt_end", &CaseConfig::flow, &FlowConfig::kt_end,
                            "dimensionless time kt at which the run ends", Range{0.0, 1e4, true, false}));
        k.push_back(declare("flow", "box", &CaseConfig::flow, &FlowConfig::box,
                            "side of the cubic box in units of a (paper: 10)", Range{3.0, 100.0}));
        k.push_back(declare("numerics", "radius", &CaseConfig::numerics, &NumericsConfig::radius,
                            "capsule radius a in fine lattice spacings (paper: 12)", Range{2.0, 128.0}));
        k.push_back(declare("numerics", "tau", &CaseConfig::numerics, &NumericsConfig::tau,
                            "BGK relaxation time of the fine grid; nu = (tau - 1/2) / 3",
                            Range{0.5, 10.0, true, false}));
        k.push_back(declare("numerics", "refinement", &CaseConfig::numerics, &NumericsConfig::refinement,
                            "two grids: a fine block over [lower, upper] on every axis, in units of a, and a "
                            "coarse grid (spacing 2 dx_f) over the box (paper: [3, 7]); \"none\": one "
                            "grid at the fine spacing",
                            Range{0.0, 100.0}));
        k.push_back(declare("numerics", "integrator", &CaseConfig::numerics, &NumericsConfig::integrator,
                            "node update: explicit Euler (eq. 4) or second-order Adams-Bashforth", {},
                            integrator_names()));
        k.push_back(declare("numerics", "kernel", &CaseConfig::numerics, &NumericsConfig::kernel,
                            "immersed-boundary kernel: the paper's cosine kernel (eq. 6) or Peskin's "
                            "4-point kernel; sent to the fluid, which confirms it",
                            {},
                            {std::begin(protocol::ib_kernel_names), std::end(protocol::ib_kernel_names)}));
        k.push_back(declare("numerics", "precision", &CaseConfig::numerics, &NumericsConfig::precision,
                            "storage of the fluid's populations: double, or single precision shifted by "
                            "the rest equilibrium (half the memory traffic; the arithmetic stays double); "
                            "sent to the fluid, which confirms it",
                            {},
                            {std::begin(protocol::population_precision_names),
                             std::end(protocol::population_precision_names)}));
        k.push_back(declare("numerics", "fluid_threads", &CaseConfig::numerics,
                            &NumericsConfig::fluid_threads, "OpenMP threads of the fluid; 0: its default",
                            Range{0.0, 1024.0}));
        k.push_back(declare("numerics", "membrane_threads", &CaseConfig::numerics,
                            &NumericsConfig::membrane_threads,
                            "OpenMP threads of the membrane; 0: its default", Range{0.0, 1024.0}));
        k.push_back(declare("output", "diagnostics_every", &CaseConfig::output,
                            &OutputConfig::diagnostics_every, "steps between rows of diagnostics.h5 / .csv",
                            Range{1.0, 1e9}));
        k.push_back(declare("output", "flush_every", &CaseConfig::output, &OutputConfig::flush_every,
                            "steps between flushes of the diagnostics to disk", Range{1.0, 1e9}));
        k.push_back(declare("output", "surface_every_kt", &CaseConfig::output,
                            &OutputConfig::surface_every_kt,
                            "interval in kt of the membrane surface .vtp files; 0: never", Range{0.0, 1e4}));
        k.push_back(declare("output", "fluid_every_kt", &CaseConfig::output, &OutputConfig::fluid_every_kt,
                            "interval in kt of the fluid block .vti files; 0: never", Range{0.0, 1e4}));
        k.push_back(declare("output", "progress_interval", &CaseConfig::output,
                            &OutputConfig::progress_interval, "seconds between progress lines",
                            Range{0.1, 3600.0}));
        k.push_back(
            declare("output", "checkpoint_every_kt", &CaseConfig::output, &OutputConfig::checkpoint_every_kt,
                    "interval in kt of the checkpoints of all three processes (./capsim run --restart "
                    "RUN continues from the newest); 0: only when the run is stopped by a signal",
                    Range{0.0, 1e4}));
        k.push_back(declare("output", "checkpoints_kept", &CaseConfig::output,
                            &OutputConfig::checkpoints_kept, "the newest checkpoints kept in checkpoint/",
                            Range{1.0, 1000.0}));
        k.push_back(declare("record", "enabled", &CaseConfig::record, &RecordConfig::enabled,
                            "record the handshake and the scheduled steps to exchange.h5 "
                            "(protocol/RECORDING.md)"));
        k.push_back(declare("record", "first", &CaseConfig::record, &RecordConfig::first,
                            "record the steps 0 .. first - 1", Range{0.0, 1e9}));
        k.push_back(declare("record", "every", &CaseConfig::record, &RecordConfig::every,
                            "record every step n with n % every = 0; 0: none", Range{0.0, 1e9}));
        k.push_back(declare("record", "last", &CaseConfig::record, &RecordConfig::last,
                            "record the last steps of the run (held in memory, written when it ends; "
                            "lost if it is killed)",
                            Range{0.0, 1e5}));
        k.push_back(declare("record", "window", &CaseConfig::record, &RecordConfig::window,
                            "record the steps in [lower, upper]; \"none\": no window", Range{0.0, 1e12}));
        k.push_back(declare("record", "flush_every", &CaseConfig::record, &RecordConfig::flush_every,
                            "recorded steps between flushes of exchange.h5 (a killed run keeps what was "
                            "flushed)",
                            Range{1.0, 1e9}));
        k.push_back(declare("transport", "kind", &CaseConfig::transport, &TransportConfig::kind,
                            "ipc: sockets in the run folder; tcp: for processes on other hosts", {},
                            {"ipc", "tcp"}));
        k.push_back(declare("transport", "host", &CaseConfig::transport, &TransportConfig::host,
                            "tcp: the address the coupler binds (loopback unless set)"));
        k.push_back(declare("transport", "port", &CaseConfig::transport, &TransportConfig::port,
                            "tcp: membrane at port, fluid at port + 1; 0: any free ports",
                            Range{0.0, 65534.0}));
        k.push_back(declare("transport", "curve", &CaseConfig::transport, &TransportConfig::curve,
                            "tcp: encrypt and authenticate with ZeroMQ CURVE keys made for the run (the "
                            "participants get theirs in keys/, mode 0600); false: plain tcp, refused "
                            "beyond loopback"));
        k.push_back(declare("transport", "receive_timeout", &CaseConfig::transport,
                            &TransportConfig::receive_timeout,
                            "seconds a receive waits for a peer before the run stops", Range{0.1, 86400.0}));
        k.push_back(
            declare("membrane", "command", &CaseConfig::membrane, &RoleConfig::command,
                    "program playing the membrane and its arguments, run without a shell (words split "
                    "at blanks, quotes kept together, nothing expanded; it gets --endpoint ADDRESS); empty: "
                    "capsim-membrane"));
        k.push_back(
            declare("membrane", "solver", &CaseConfig::membrane_solver, &MembraneSolverConfig::solver,
                    "the membrane solver: the paper's finite elements, or a spring network with "
                    "bending (worm-like-chain springs mapped from the law's moduli; docs/membrane.md)",
                    {}, names_of_table(membrane_solvers)));
        k.push_back(
            declare("membrane", "bending", &CaseConfig::membrane_solver, &MembraneSolverConfig::bending,
                    "spring-network: reduced bending modulus kappa / (G_s a^2); 0: none", Range{0.0, 1e3}));
        k.push_back(
            declare("membrane", "spring_x0", &CaseConfig::membrane_solver, &MembraneSolverConfig::spring_x0,
                    "spring-network: rest length over maximum length of the springs", Range{0.05, 0.9}));
        k.push_back(declare("membrane", "global_area_modulus", &CaseConfig::membrane_solver,
                            &MembraneSolverConfig::global_area_modulus,
                            "spring-network: k_a / G_s of the global area constraint (part of the law's area "
                            "modulus; the local constraint takes the rest)",
                            Range{0.0, 1e6}));
        k.push_back(declare(
            "membrane", "volume_modulus", &CaseConfig::membrane_solver, &MembraneSolverConfig::volume_modulus,
            "spring-network: k_v a / G_s of the volume constraint; 0: none", Range{0.0, 1e6}));
        k.push_back(declare("fluid", "command", &CaseConfig::fluid, &RoleConfig::command,
                            "program playing the fluid and its arguments, run without a shell (as "
                            "membrane.command); empty: capsim-fluid"));
        return k;
    }();
    return keys;
}

/// [case] name sets CaseConfig::name directly; it is declared here apart because it has no section.
constexpr const char* case_table = "case";

std::vector<std::string> table_names() {
    std::vector<std::string> names{case_table};
    for (const auto& key : schema()) {
        if (std::find(names.begin(), names.end(), key.table) == names.end()) {
            names.push_back(key.table);
        }
    }
    return names;
}

std::vector<std::string> key_names(const std::string& table) {
    std::vector<std::string> names;
    if (table == case_table) {
        names.push_back("name");
    }
    for (const auto& key : schema()) {
        if (key.table == table) {
            names.push_back(key.name);
        }
    }
    return names;
}

const Key* find_key(const std::string& table, const std::string& name) {
    for (const auto& key : schema()) {
        if (key.table == table && key.name == name) {
            return &key;
        }
    }
    return nullptr;
}

std::string type_name(const toml::value& v) {
    std::ostringstream out;
    out << v.type();
    return out.str();
}

const char* kind_name(Kind kind) {
    switch (kind) {
    case Kind::number:
        return "a number";
    case Kind::integer:
        return "an integer";
    case Kind::boolean:
        return "a boolean";
    case Kind::text:
        return "a string";
    case Kind::interval:
        return "an interval [lower, upper] or \"none\"";
    }
    return "?";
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
        throw Error(text);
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

void check_combinations(const CaseConfig& c, const toml::value& root, Problems& problems) {
    const auto line_of = [&](const char* table, const char* key) -> unsigned {
        if (root.contains(table) && root.at(table).is_table() && root.at(table).contains(key)) {
            return root.at(table).at(key).location().line();
        }
        return 1;
    };
    if (c.capsule.shape == "sphere" && c.capsule.aspect_ratio != 1.0) {
        problems.add(line_of("capsule", "aspect_ratio"),
                     "'capsule.aspect_ratio' = " + format_value(c.capsule.aspect_ratio) +
                         " needs capsule.shape = \"oblate\" (a sphere has aspect ratio 1)");
    }
    if (c.capsule.shape == "mesh" && c.capsule.mesh_file.empty()) {
        problems.add(line_of("capsule", "shape"), "capsule.shape = \"mesh\" needs 'capsule.mesh_file'");
    }
    if (c.capsule.shape != "mesh" && !c.capsule.mesh_file.empty()) {
        problems.add(line_of("capsule", "mesh_file"), "'capsule.mesh_file' needs capsule.shape = \"mesh\"");
    }
    if (c.capsule.law != "skalak" && c.capsule.C != 0.0) {
        problems.add(line_of("capsule", "C"), "'capsule.C' applies to law = \"skalak\" only");
    }
    const MembraneSolverConfig spring_defaults;
    if (c.membrane_solver.solver != "spring-network") {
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

CaseConfig parse_case(const std::string& text, const std::string& path) {
    std::istringstream stream(text);
    toml::value root;
    try {
        root = toml::parse(stream, path);
    } catch (const std::exception& e) {
        fail("case file " + path + " is not valid TOML:\n" + e.what());
    }
    // An empty file (or one of comments only) would silently run every default: a wrong or truncated file
    // must not pass for the default case.
    CAPSIM_VERIFY(!root.as_table().empty(),
                  "case file " << path
                               << " sets nothing (no table, no key): give the keys to change (./capsim "
                                  "run without a case file runs the default case, cases/default.toml)");
    CaseConfig config;
    config.path = path;
    config.name = std::filesystem::path(path).stem().string();
    Problems problems;
    const auto tables = table_names();
    for (const auto& [table_name, table] : root.as_table()) {
        const unsigned table_line = table.location().line();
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
    problems.throw_if_any(path);
    check_combinations(config, root, problems);
    problems.throw_if_any(path);
    return config;
}

CaseConfig read_case_file(const std::string& path) {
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
    return parse_case(text.str(), path);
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

} // namespace capsim::coupler
