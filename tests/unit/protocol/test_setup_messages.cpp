// The typed setup messages (setup_messages.hpp): what the coupler's writer writes the participant's reader
// reads back; required keys, ranges and array shapes are checked; undeclared attributes are listed.

#include "capsim/core/error.hpp"
#include "capsim/protocol/session.hpp"
#include "capsim/protocol/setup_messages.hpp"

#include <catch2/catch.hpp>

#include <vector>

using namespace capsim::protocol;

namespace {

const std::vector<double> nodes{0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
const std::vector<std::int32_t> triangles{0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};

FluidSetup fluid_setup() {
    FluidSetup s;
    s.node_count = 4;
    s.topology_hash = "0123456789abcdef";
    s.start_step = 12;
    s.nx = 40;
    s.ny = 40;
    s.nz = 40;
    s.tau = 0.8;
    s.shear_rate = 1.5e-4;
    s.ib_kernel = "cosine4";
    s.refinement_box = std::array<double, 6>{8, 8, 8, 32, 32, 32};
    return s;
}

} // namespace

TEST_CASE("a fluid setup reads back what the coupler wrote", "[protocol][setup_messages]") {
    const Message message = fluid_setup().write();
    REQUIRE(message.type() == MessageType::setup);
    REQUIRE(message.step() == 12);
    const FluidSetup read = FluidSetup::read(message);
    REQUIRE(read.node_count == 4);
    REQUIRE(read.start_step == 12);
    REQUIRE(read.nx == 40);
    REQUIRE(read.tau == 0.8);
    REQUIRE(read.shear_rate == 1.5e-4);
    REQUIRE(read.ib_kernel == std::optional<std::string>("cosine4"));
    REQUIRE_FALSE(read.precision.has_value()); // not written: the fluid stores double
    REQUIRE_FALSE(read.work_ahead);
    REQUIRE(read.refinement_box == std::optional<std::array<double, 6>>({8, 8, 8, 32, 32, 32}));
    REQUIRE(read.unknown_keys.empty());
}

TEST_CASE("a membrane setup reads back its mesh and law, and lists a key it does not declare",
          "[protocol][setup_messages]") {
    MembraneSetup s;
    s.node_count = 4;
    s.topology_hash = "0123456789abcdef";
    s.law = "skalak";
    s.modulus_E = 2e-3;
    s.area_ratio_C = 10;
    s.reference_nodes = nodes;
    s.triangles = triangles;
    Message message = s.write();
    message.set("bending_modulu", 1.0); // a misspelled spring-network key
    const MembraneSetup read = MembraneSetup::read(message);
    REQUIRE(read.law == "skalak");
    REQUIRE(read.area_ratio_C == 10);
    REQUIRE(std::vector<double>(read.reference_nodes.begin(), read.reference_nodes.end()) == nodes);
    REQUIRE(std::vector<std::int32_t>(read.triangles.begin(), read.triangles.end()) == triangles);
    REQUIRE_FALSE(read.bending_modulus.has_value());
    REQUIRE_FALSE(read.spontaneous_curvature.has_value());
    REQUIRE_FALSE(read.bending_reference.has_value());
    REQUIRE(read.unknown_keys == std::vector<std::string>{"bending_modulu"});
    // The finite elements' bending keys travel when set.
    s.bending_modulus = 0.5;
    s.spontaneous_curvature = -0.25;
    s.bending_reference = "flat";
    const Message bent = s.write();
    const MembraneSetup bent_read = MembraneSetup::read(bent);
    REQUIRE(bent_read.bending_modulus == std::optional<double>(0.5));
    REQUIRE(bent_read.spontaneous_curvature == std::optional<double>(-0.25));
    REQUIRE(bent_read.bending_reference == std::optional<std::string>("flat"));
    REQUIRE(bent_read.unknown_keys.empty());
}

TEST_CASE("a setup with a missing key, a value out of range or a start step that is no number is refused",
          "[protocol][setup_messages]") {
    Message no_tau = fluid_setup().write();
    Message copy(MessageType::setup, 0, 0.0);
    for (const auto& [key, value] : no_tau.attributes()) {
        if (key != "tau") {
            copy.set(key, value);
        }
    }
    REQUIRE_THROWS_AS(FluidSetup::read(copy), capsim::Error);

    FluidSetup huge = fluid_setup();
    huge.nx = std::int64_t{1} << 32; // would run as a small box if narrowed
    REQUIRE_THROWS_AS(FluidSetup::read(huge.write()), capsim::Error);

    Message text_step = fluid_setup().write();
    text_step.set("start_step", "abc");
    REQUIRE_THROWS_AS(FluidSetup::read(text_step), capsim::Error);
}

TEST_CASE("the transport's setup keys are not listed as unknown", "[protocol][setup_messages]") {
    Message message = fluid_setup().write();
    message.set(std::string(shared_memory_key), "/dev/shm/x").set(std::string(shared_memory_bytes_key), 4096);
    REQUIRE(FluidSetup::read(message).unknown_keys.empty());
}

TEST_CASE("a fluid setup's inner liquids read back, only where they are written, and a ready echoes them",
          "[protocol][setup_messages]") {
    // Two tetrahedra, nodes 0-3 and 4-7, the second's triangles indexing its own rows.
    std::vector<std::int32_t> both = triangles;
    for (const std::int32_t node : triangles) {
        both.push_back(node + 4);
    }
    const std::vector<std::int32_t> sizes{4, 4, 4, 4};
    const std::vector<double> ratios{5.0, 0.2};
    FluidSetup s = fluid_setup();
    s.node_count = 8;
    // Without them the setup has none of the keys: a setup of one liquid is the one of before.
    const Message plain = s.write();
    for (const char* key : {"capsule_sizes", "triangles", "viscosity_ratio"}) {
        CHECK_FALSE(plain.has_array(key));
    }
    CHECK(FluidSetup::read(plain).capsules().empty());
    s.capsule_sizes = sizes;
    s.triangles = both;
    s.viscosity_ratios = ratios;
    const Message message = s.write();
    const FluidSetup read = FluidSetup::read(message);
    REQUIRE(read.unknown_keys.empty());
    CHECK(std::vector<double>(read.viscosity_ratios.begin(), read.viscosity_ratios.end()) == ratios);
    CHECK(std::vector<std::int32_t>(read.triangles.begin(), read.triangles.end()) == both);
    const std::vector<CapsuleSetup> capsules = read.capsules();
    REQUIRE(capsules.size() == 2);
    CHECK(capsules[1].node_offset == 4);
    CHECK(capsules[1].node_count == 4);
    CHECK(capsules[1].triangle_offset == 4);
    CHECK(capsules[1].triangle_count == 4);
    CHECK(setup_fingerprint(message) != setup_fingerprint(plain)); // a contrast is another fluid

    ParticipantReady ready;
    ready.node_count = 8;
    ready.topology_hash = s.topology_hash;
    ready.viscosity_ratios = ratios;
    const Message answer = ready.write(message);
    const auto held = ParticipantReady::read_viscosity_ratios(answer);
    CHECK(std::vector<double>(held.begin(), held.end()) == ratios);
    ready.viscosity_ratios = {};
    CHECK(ParticipantReady::read_viscosity_ratios(ready.write(message)).empty());
    ready.viscosity_ratios = {5.0, -1.0};
    CHECK_THROWS_WITH(ParticipantReady::read_viscosity_ratios(ready.write(message)),
                      Catch::Contains("viscosity_ratio") && Catch::Contains("-1"));
}

TEST_CASE("a fluid setup's inner liquids that do not describe the nodes are refused, naming the keys",
          "[protocol][setup_messages]") {
    const std::vector<std::int32_t> sizes{4, 4};
    const std::vector<double> one_ratio{5.0}, two_ratios{5.0, 2.0};
    FluidSetup s = fluid_setup();
    s.capsule_sizes = sizes;
    s.triangles = triangles;
    s.viscosity_ratios = one_ratio;
    REQUIRE(FluidSetup::read(s.write()).capsules().size() == 1);
    FluidSetup partial = s;
    partial.triangles = {};
    CHECK_THROWS_WITH(FluidSetup::read(partial.write()),
                      Catch::Contains("capsule_sizes, triangles and viscosity_ratio together"));
    FluidSetup counts = s;
    counts.viscosity_ratios = two_ratios;
    CHECK_THROWS_WITH(FluidSetup::read(counts.write()),
                      Catch::Contains("describes 1 capsules, viscosity_ratio has 2"));
    FluidSetup more_nodes = s;
    more_nodes.node_count = 5;
    CHECK_THROWS_WITH(FluidSetup::read(more_nodes.write()),
                      Catch::Contains("adds up to 4 nodes") && Catch::Contains("node_count 5"));
    // Two capsules of two nodes each whose triangles cross between them.
    const std::vector<std::int32_t> halves{2, 2, 2, 2};
    FluidSetup crossing = s;
    crossing.capsule_sizes = halves;
    crossing.viscosity_ratios = two_ratios;
    CHECK_THROWS_WITH(FluidSetup::read(crossing.write()), Catch::Contains("outside the capsule's nodes"));
}

TEST_CASE("a ready's precision: double without the key, one the protocol names, and no other",
          "[protocol][setup_messages]") {
    Message ready(MessageType::ready, 0, 0.0);
    CHECK(ParticipantReady::read_precision(ready) == "double"); // a fluid without the option
    ready.set("precision", "single");
    CHECK(ParticipantReady::read_precision(ready) == "single");
    ready.set("precision", "half");
    CHECK_THROWS_WITH(ParticipantReady::read_precision(ready),
                      Catch::Contains("unknown population precision 'half'") &&
                          Catch::Contains("allowed: double, single"));
}
