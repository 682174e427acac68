// The typed step messages (step_messages.hpp): what a writer writes a reader reads back, a reply without
// its arrays is refused, and an attribute a reader does not declare is listed, not dropped without a word.

#include "capsim/core/error.hpp"
#include "capsim/protocol/step_messages.hpp"

#include <catch2/catch.hpp>

#include <vector>

using namespace capsim::protocol;

namespace {

const std::vector<double> positions{0, 1, 2, 3, 4, 5};
const std::vector<double> velocities{0.5, -0.25, 1e-17, 3, 2, 1};

} // namespace

TEST_CASE("a fluid step reply reads back what its writer wrote", "[protocol][step_messages]") {
    FluidStepReply written;
    written.velocities = velocities;
    written.max_mach = 0.0123;
    written.mass_drift = -1e-14;
    written.compute_seconds = 0.002;
    Message message(MessageType::step_reply, 7, 7.0);
    written.write(message);

    const FluidStepReply read = FluidStepReply::read(message, 2);
    REQUIRE(std::vector<double>(read.velocities.begin(), read.velocities.end()) == velocities);
    REQUIRE(read.max_mach == 0.0123);
    REQUIRE(read.mass_drift == -1e-14);
    REQUIRE(read.compute_seconds == 0.002);
    REQUIRE_FALSE(read.ib_seconds.has_value()); // not written, so not there
    REQUIRE_FALSE(read.stop_signal.has_value());
    REQUIRE(read.unknown_keys.empty());
}

TEST_CASE("a misspelled optional key of a step reply is caught, with the key it was meant to be",
          "[protocol][step_messages]") {
    Message message(MessageType::step_reply, 3, 3.0);
    message.add_f64("velocities", velocities, 3).set("max_mac", 0.9);

    const FluidStepReply read = FluidStepReply::read(message, 2);
    // The Mach guard reads max_mach: the typo must not pass as "this fluid reports no Mach number" unsaid.
    REQUIRE_FALSE(read.max_mach.has_value());
    REQUIRE(read.unknown_keys == std::vector<std::string>{"max_mac"});
    const std::string said =
        describe_unknown_attribute("fluid", MessageType::step_reply, "max_mac", FluidStepReply::keys());
    REQUIRE(said.find("'max_mac'") != std::string::npos);
    REQUIRE(said.find("did you mean 'max_mach'?") != std::string::npos);

    Message membrane(MessageType::step_reply, 3, 3.0);
    membrane.add_f64("forces", velocities, 3).set("enrgy", 1.0);
    const MembraneStepReply forces = MembraneStepReply::read(membrane, 2, 1, false);
    REQUIRE_FALSE(forces.energy.has_value());
    REQUIRE(forces.unknown_keys == std::vector<std::string>{"enrgy"});
}

TEST_CASE("a step reply without its arrays, or with arrays of the wrong shape, is refused",
          "[protocol][step_messages]") {
    Message no_forces(MessageType::step_reply, 1, 1.0);
    no_forces.set("energy", 2.0);
    REQUIRE_THROWS_AS(MembraneStepReply::read(no_forces, 2, 1, false), capsim::Error);

    Message wrong_shape(MessageType::step_reply, 1, 1.0);
    wrong_shape.add_f64("velocities", velocities, 3);
    REQUIRE_THROWS_AS(FluidStepReply::read(wrong_shape, 3), capsim::Error); // 2 nodes sent, 3 expected

    Message tensions(MessageType::step_reply, 1, 1.0);
    tensions.add_f64("forces", velocities, 3).add_f64("tensions", std::vector<double>{1, 2, 3, 4}, 2);
    REQUIRE_THROWS_AS(MembraneStepReply::read(tensions, 2, 1, true), capsim::Error); // 2 triangles, 1 asked
    REQUIRE(MembraneStepReply::read(tensions, 2, 2, true).tensions.size() == 4);
}

TEST_CASE("the step requests of both roles read back what their writers wrote", "[protocol][step_messages]") {
    Message to_membrane(MessageType::step, 4, 4.0);
    MembraneStepRequest{positions, true}.write(to_membrane);
    const auto membrane = MembraneStepRequest::read(to_membrane, 2);
    REQUIRE(membrane.tensions);
    REQUIRE(std::vector<double>(membrane.positions.begin(), membrane.positions.end()) == positions);

    Message to_fluid(MessageType::step, 4, 4.0);
    FluidStepRequest{positions, velocities}.write(to_fluid);
    const auto fluid = FluidStepRequest::read(to_fluid, 2);
    REQUIRE(std::vector<double>(fluid.forces.begin(), fluid.forces.end()) == velocities);
    REQUIRE_THROWS_AS(FluidStepRequest::read(to_membrane, 2), capsim::Error); // no forces
}
