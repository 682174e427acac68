// The JSON writer of the run's machine-readable files: what Python's json module reads back.
#include "capsim/core/json.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

using capsim::JsonObject;

TEST_CASE("JSON objects keep their order, nest, and write doubles that read back exactly", "[core][json]") {
    JsonObject inner;
    inner.number("D", 0.1).integer("rows", 12);
    JsonObject outer;
    outer.text("case", "sphere \"G\"\n").object("motion", inner).flag("judged", false).null("theory");
    outer.numbers("window", {0.5, 2.0});
    REQUIRE(outer.str() == "{\n"
                           "  \"case\": \"sphere \\\"G\\\"\\n\",\n"
                           "  \"motion\": {\n"
                           "    \"D\": 0.10000000000000001,\n"
                           "    \"rows\": 12\n"
                           "  },\n"
                           "  \"judged\": false,\n"
                           "  \"theory\": null,\n"
                           "  \"window\": [0.5, 2]\n"
                           "}");
}

TEST_CASE("JSON has no NaN or infinity: they are written as null", "[core][json]") {
    JsonObject object;
    object.number("nan", std::nan("")).number("inf", std::numeric_limits<double>::infinity());
    REQUIRE(object.str(0) == "{\n\"nan\": null,\n\"inf\": null\n}");
    REQUIRE(capsim::json_string(std::string("a\x01z")) == "\"a\\u0001z\"");
}
