#include "capsim/protocol/message.hpp"

#include <catch2/catch.hpp>

using namespace capsim::protocol;

TEST_CASE("attributes are typed on read and refuse what they are not") {
    Message m(MessageType::setup, 3, 3.0);
    m.set("tau", 0.8).set("nx", 40).set("law", "skalak");
    CHECK(m.number("tau") == 0.8);
    CHECK(m.integer("nx") == 40);
    CHECK(m.text("law") == "skalak");
    CHECK_THROWS_WITH(m.number("law"),
                      Catch::Contains("attribute 'law' of setup (step 3) is 'skalak', not a number"));
    CHECK_THROWS_WITH(m.integer("tau"), Catch::Contains("not an integer"));
    CHECK_THROWS_WITH(m.text("missing"), Catch::Contains("setup (step 3) has no attribute 'missing'"));
    CHECK_THROWS_WITH(m.set("bad key", "x"), Catch::Contains("attribute key 'bad key'"));
    CHECK_THROWS_WITH(m.set("k", "two\nlines"), Catch::Contains("one line"));
}

TEST_CASE("integers are narrowed by nobody: integer_in refuses a value outside its range") {
    Message m(MessageType::setup, 0, 0.0);
    m.set("nx", std::int64_t{4294967312}).set("threads", 65536).set("ny", 48);
    CHECK(m.integer_in("ny", 1, 65536) == 48);
    CHECK_THROWS_WITH(m.integer_in("nx", 1, 65536),
                      Catch::Contains("attribute 'nx' of setup (step 0) is 4294967312, outside [1, 65536]"));
    CHECK_THROWS_WITH(m.integer_in("threads", 0, 1024), Catch::Contains("is 65536, outside [0, 1024]"));
}

TEST_CASE("doubles survive the text form of attributes bit for bit") {
    Message m(MessageType::setup);
    const double values[] = {0.1, 1.0 / 3.0, 6.02214076e23, -2.5e-300, 5e-324};
    for (double v : values) {
        m.set("v", v);
        CHECK(m.number("v") == v);
    }
}

TEST_CASE("arrays are named, shaped and typed") {
    Message m(MessageType::step, 1, 1.0);
    const std::vector<double> x{1, 2, 3, 4, 5, 6};
    m.add_f64("positions", x, 3);
    CHECK(m.array("positions").rows() == 2);
    CHECK(m.f64("positions", 2, 3)[5] == 6.0);
    CHECK_THROWS_WITH(m.f64("positions", 3, 3),
                      Catch::Contains("array 'positions' of step (step 1) is 2 x 3, "
                                      "expected 3 x 3"));
    CHECK_THROWS_WITH(m.array("positions").i32(), Catch::Contains("holds float64"));
    CHECK_THROWS_WITH(m.add_f64("positions", x, 3), Catch::Contains("already has an array 'positions'"));
    CHECK_THROWS_WITH(m.add_f64("odd", x, 4), Catch::Contains("not a multiple of 4 columns"));
    CHECK_THROWS_WITH(m.add_f64("a_name_far_too_long", x, 3), Catch::Contains("1 to 15 characters"));
    CHECK_THROWS_WITH(m.array("forces"), Catch::Contains("has no array 'forces'"));
}
