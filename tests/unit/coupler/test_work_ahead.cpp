// The fluid working ahead and the membrane's threads beside it (capsule_setup.hpp: fluid_works_ahead,
// membrane_threads): what the setups of each participant ask for, from the case.
#include "capsim/coupler/capsule_setup.hpp"
#include "capsim/coupler/case_config.hpp"
#include "capsim/coupler/derived_parameters.hpp"
#include "capsim/protocol/session.hpp"
#include "capsim/protocol/setup_messages.hpp"

#include <catch2/catch.hpp>

#include <string>

using namespace capsim::coupler;

namespace {

const std::string small = "[flow]\nbox = 6\n[capsule]\nmesh_level = 2\n[numerics]\nradius = 4\n";

struct Setups {
    capsim::protocol::Message membrane, fluid;
};

Setups setups_of(const std::string& text) {
    const CaseConfig config = parse_case(text, "ahead.toml");
    const CaseGeometry g = prepare_case(config);
    const CapsuleSet capsules = place_capsules(config, g.units, g.derived);
    return {membrane_setup(config, g.derived, capsules, 0), fluid_setup(config, g.derived, capsules, 0)};
}

std::int64_t threads(const capsim::protocol::Message& setup) {
    return setup.integer("threads");
}

bool works_ahead(const capsim::protocol::Message& setup) {
    return setup.has("work_ahead") && setup.integer("work_ahead") == 1;
}

} // namespace

TEST_CASE("two grids over ipc: the fluid works ahead and the membrane left to its default takes one thread") {
    const Setups s = setups_of(small + "refinement = [1, 5]\n");
    CHECK(works_ahead(s.fluid));
    CHECK(threads(s.membrane) == 1);
    CHECK(threads(s.fluid) == 0); // the fluid keeps its own default
}

TEST_CASE("the membrane's threads given in the case, tcp, one grid or no work ahead leave the membrane its "
          "default") {
    const auto [extra, ahead, membrane_threads] = GENERATE(table<std::string, bool, std::int64_t>({
        {"refinement = [1, 5]\nmembrane_threads = 2\n", true, 2},
        {"refinement = [1, 5]\nfluid_works_ahead = false\n", false, 0},
        {"refinement = \"none\"\n", false, 0},
        {"refinement = [1, 5]\n[transport]\nkind = \"tcp\"\n", true, 0},
    }));
    const Setups s = setups_of(small + extra);
    CHECK(works_ahead(s.fluid) == ahead);
    CHECK(threads(s.membrane) == membrane_threads);
}

TEST_CASE("working ahead or not, the fluid's setup has one fingerprint: a checkpoint restarts either way") {
    const Setups ahead = setups_of(small + "refinement = [1, 5]\n");
    const Setups plain = setups_of(small + "refinement = [1, 5]\nfluid_works_ahead = false\n");
    CHECK(works_ahead(ahead.fluid));
    CHECK_FALSE(works_ahead(plain.fluid));
    CHECK(capsim::protocol::setup_fingerprint(ahead.fluid) ==
          capsim::protocol::setup_fingerprint(plain.fluid));
}
