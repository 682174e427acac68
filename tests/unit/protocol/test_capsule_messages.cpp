// Several capsules on the membrane's wire (PROTOCOL.md §6): the setup's capsule keys read back what the
// writer wrote, a setup without them is one capsule of the scalar keys, keys that do not describe the mesh
// are refused naming the key, the capsule and the values, and a step reply's energies are checked against
// the capsule count.

#include "capsim/core/error.hpp"
#include "capsim/protocol/setup_messages.hpp"
#include "capsim/protocol/step_messages.hpp"

#include <catch2/catch.hpp>

#include <string>
#include <vector>

using namespace capsim::protocol;
using Catch::Matchers::Contains;

namespace {

/// Three tetrahedra, capsule c's nodes 4c to 4c + 3 and its triangles rows 4c to 4c + 3.
struct ThreeCapsules {
    std::vector<double> nodes;
    std::vector<std::int32_t> triangles;
    std::vector<std::int32_t> sizes{4, 4, 4, 4, 4, 4};
    std::vector<double> moduli{1e-3, 0, 2e-3, 10, 3.5e-3, 1};

    ThreeCapsules() {
        const std::vector<double> tetrahedron{0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
        const std::vector<std::int32_t> faces{0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
        for (int c = 0; c < 3; ++c) {
            for (std::size_t i = 0; i < tetrahedron.size(); ++i) {
                nodes.push_back(tetrahedron[i] + (i % 3 == 0 ? 10.0 * c : 0.0));
            }
            for (const std::int32_t node : faces) {
                triangles.push_back(node + 4 * c);
            }
        }
    }

    MembraneSetup setup() const {
        MembraneSetup s;
        s.node_count = 12;
        s.topology_hash = "0123456789abcdef";
        s.law = "neo-hookean"; // capsule 0's
        s.modulus_E = 1e-3;
        s.area_ratio_C = 0;
        s.reference_nodes = nodes;
        s.triangles = triangles;
        s.capsule_sizes = sizes;
        s.capsule_laws = {"neo-hookean", "skalak", "skalak"};
        s.capsule_moduli = moduli;
        return s;
    }
};

} // namespace

TEST_CASE("a membrane setup of three capsules reads back each capsule's rows and law",
          "[protocol][setup_messages][capsules]") {
    const ThreeCapsules mesh;
    const Message message = mesh.setup().write();
    REQUIRE(message.has_array("capsule_sizes"));
    REQUIRE(message.text("capsule_laws") == "neo-hookean,skalak,skalak");
    const MembraneSetup read = MembraneSetup::read(message);
    REQUIRE(read.unknown_keys.empty()); // capsule_laws is a declared key
    REQUIRE(std::vector<std::int32_t>(read.capsule_sizes.begin(), read.capsule_sizes.end()) == mesh.sizes);
    REQUIRE(std::vector<double>(read.capsule_moduli.begin(), read.capsule_moduli.end()) == mesh.moduli);

    const std::vector<CapsuleSetup> capsules = read.capsules();
    REQUIRE(capsules.size() == 3);
    for (std::size_t c = 0; c < 3; ++c) {
        REQUIRE(capsules[c].node_offset == static_cast<std::int64_t>(4 * c));
        REQUIRE(capsules[c].node_count == 4);
        REQUIRE(capsules[c].triangle_offset == static_cast<std::int64_t>(4 * c));
        REQUIRE(capsules[c].triangle_count == 4);
        REQUIRE(capsules[c].modulus_E == mesh.moduli[2 * c]);
        REQUIRE(capsules[c].area_ratio_C == mesh.moduli[2 * c + 1]);
    }
    REQUIRE(capsules[0].law == "neo-hookean");
    REQUIRE(capsules[2].law == "skalak");
}

TEST_CASE("a membrane setup without capsule keys is one capsule of its scalar law, its message as before",
          "[protocol][setup_messages][capsules]") {
    const ThreeCapsules mesh;
    MembraneSetup one = mesh.setup();
    one.capsule_sizes = {};
    one.capsule_laws.clear();
    one.capsule_moduli = {};
    one.law = "skalak";
    one.modulus_E = 2e-3;
    one.area_ratio_C = 10;
    const Message message = one.write();

    // The keys a one-capsule setup carried before several capsules existed, and nothing else.
    std::vector<std::string> keys;
    for (const auto& [key, value] : message.attributes()) {
        keys.push_back(key);
    }
    REQUIRE(keys == std::vector<std::string>{"node_count", "topology_hash", "law", "modulus_E",
                                             "area_ratio_C", "start_step", "threads"});
    REQUIRE(message.arrays().size() == 2);
    REQUIRE(message.arrays()[0].name() == "reference_nodes");
    REQUIRE(message.arrays()[1].name() == "triangles");

    const std::vector<CapsuleSetup> capsules = MembraneSetup::read(message).capsules();
    REQUIRE(capsules.size() == 1);
    REQUIRE(capsules[0].node_offset == 0);
    REQUIRE(capsules[0].node_count == 12);
    REQUIRE(capsules[0].triangle_offset == 0);
    REQUIRE(capsules[0].triangle_count == 12);
    REQUIRE(capsules[0].law == "skalak");
    REQUIRE(capsules[0].modulus_E == 2e-3);
    REQUIRE(capsules[0].area_ratio_C == 10);
}

TEST_CASE(
    "capsule keys that do not describe the mesh are refused, naming the key, the capsule and the values",
    "[protocol][setup_messages][capsules]") {
    const ThreeCapsules mesh;

    MembraneSetup partial = mesh.setup();
    partial.capsule_moduli = {};
    REQUIRE_THROWS_WITH(MembraneSetup::read(partial.write()),
                        Contains("has capsule_sizes,capsule_laws but not capsule_moduli"));
    MembraneSetup sizes_only = mesh.setup();
    sizes_only.capsule_laws.clear();
    sizes_only.capsule_moduli = {};
    REQUIRE_THROWS_WITH(MembraneSetup::read(sizes_only.write()),
                        Contains("has capsule_sizes but not capsule_laws,capsule_moduli"));

    const std::vector<std::int32_t> short_sizes{4, 4, 4, 4, 3, 4};
    MembraneSetup not_summing = mesh.setup();
    not_summing.capsule_sizes = short_sizes;
    REQUIRE_THROWS_WITH(MembraneSetup::read(not_summing.write()),
                        Contains("adds up to 11 nodes and 12 triangles") && Contains("node_count 12"));

    std::vector<std::int32_t> crossing = mesh.triangles;
    crossing[3 * 5 + 1] = 2; // capsule 1's triangle 1 takes a node of capsule 0
    MembraneSetup across = mesh.setup();
    across.triangles = crossing;
    REQUIRE_THROWS_WITH(MembraneSetup::read(across.write()),
                        Contains("capsule 1's triangle 1 (row 5 of triangles) indexes node 2") &&
                            Contains("[4, 8)"));

    MembraneSetup two_laws = mesh.setup();
    two_laws.capsule_laws = {"neo-hookean", "skalak"};
    REQUIRE_THROWS_WITH(MembraneSetup::read(two_laws.write()),
                        Contains("capsule_sizes describes 3 capsules, capsule_laws names 2"));
    const std::vector<double> two_rows{1e-3, 0, 2e-3, 10};
    MembraneSetup two_moduli = mesh.setup();
    two_moduli.capsule_moduli = two_rows;
    REQUIRE_THROWS_WITH(MembraneSetup::read(two_moduli.write()), Contains("capsule_moduli has 2 rows"));

    MembraneSetup other_scalar = mesh.setup();
    other_scalar.modulus_E = 2e-3; // capsule 1's, not capsule 0's
    REQUIRE_THROWS_WITH(MembraneSetup::read(other_scalar.write()), Contains("must be capsule 0's"));

    const std::vector<std::int32_t> empty_capsule{4, 4, 0, 0, 8, 8};
    MembraneSetup empty = mesh.setup();
    empty.capsule_sizes = empty_capsule;
    REQUIRE_THROWS_WITH(MembraneSetup::read(empty.write()), Contains("capsule 1 has 0 nodes"));

    Message three_columns = mesh.setup().write();
    Message copy(MessageType::setup, 0, 0.0);
    for (const auto& [key, value] : three_columns.attributes()) {
        copy.set(key, value);
    }
    for (const Array& array : three_columns.arrays()) {
        if (array.name() == "capsule_sizes") {
            copy.add_i32("capsule_sizes", std::vector<std::int32_t>{4, 4, 4, 4, 4, 4}, 3);
        } else {
            copy.add(array);
        }
    }
    REQUIRE_THROWS_WITH(MembraneSetup::read(copy), Contains("'capsule_sizes'") && Contains("2 columns"));
}

TEST_CASE("a membrane step reply carries each capsule's energy, checked against the capsule count",
          "[protocol][step_messages][capsules]") {
    const std::vector<double> forces{0, 1, 2, 3, 4, 5};
    const std::vector<double> energies{0.25, 1.5};
    MembraneStepReply written;
    written.forces = forces;
    written.energy = 1.75;
    written.energies = energies;
    Message message(MessageType::step_reply, 2, 2.0);
    written.write(message);

    const MembraneStepReply read = MembraneStepReply::read(message, 2, 1, false, 2);
    REQUIRE(std::vector<double>(read.energies.begin(), read.energies.end()) == energies);
    REQUIRE(read.energy == 1.75);
    REQUIRE(read.unknown_keys.empty());
    REQUIRE(MembraneStepReply::read(message, 2, 1, false).energies.size() == 2); // no K: any count
    REQUIRE_THROWS_WITH(MembraneStepReply::read(message, 2, 1, false, 3), Contains("energies"));

    MembraneStepReply one;
    one.forces = forces;
    one.energy = 1.75;
    Message without(MessageType::step_reply, 2, 2.0);
    one.write(without);
    REQUIRE_FALSE(without.has_array("energies")); // one capsule: the reply as it always was
    REQUIRE(MembraneStepReply::read(without, 2, 1, false, 1).energies.empty());

    Message two_columns(MessageType::step_reply, 2, 2.0);
    two_columns.add_f64("forces", forces, 3).add_f64("energies", energies, 2);
    REQUIRE_THROWS_AS(MembraneStepReply::read(two_columns, 2, 1, false), capsim::Error);
}
