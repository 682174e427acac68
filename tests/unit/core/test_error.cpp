#include "capsim/core/error.hpp"

#include <catch2/catch.hpp>

namespace {
void check_tau(double tau) {
    CAPSIM_VERIFY(tau > 0.5, "tau = " << tau << " must be greater than 1/2");
}
} // namespace

TEST_CASE("CAPSIM_VERIFY throws capsim::Error with the values at full precision and the place") {
    REQUIRE_NOTHROW(check_tau(0.8));
    try {
        check_tau(0.1);
        FAIL("no exception");
    } catch (const capsim::Error& e) {
        const std::string what = e.what();
        CHECK_THAT(what, Catch::Contains("tau = 0.10000000000000001 must be greater than 1/2"));
        CHECK_THAT(what, Catch::Contains("tests/unit/core/test_error.cpp:"));
    }
}

TEST_CASE("capsim::fail throws with the given message") {
    CHECK_THROWS_WITH(capsim::fail("broken"), Catch::StartsWith("broken ["));
}
