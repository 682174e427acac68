#include "capsim/core/names.hpp"

#include <catch2/catch.hpp>

#include <array>

TEST_CASE("edit distance counts single-character edits") {
    CHECK(capsim::edit_distance("", "") == 0);
    CHECK(capsim::edit_distance("abc", "") == 3);
    CHECK(capsim::edit_distance("kitten", "sitting") == 3);
    CHECK(capsim::edit_distance("tau", "tua") == 1); // a transposition
    CHECK(capsim::edit_distance("abcd", "badc") == 2);
}

TEST_CASE("the closest name is suggested only when it is a plausible typo") {
    const std::array<std::string, 3> laws{"neo-hookean", "skalak", "mooney-rivlin"};
    CHECK(capsim::closest_name("neohookean", laws) == "neo-hookean");
    CHECK(capsim::closest_name("skalac", laws) == "skalak");
    CHECK(capsim::closest_name("xyz", laws).empty());
}

TEST_CASE("an unknown name is refused with the suggestion and the allowed values") {
    const std::array<std::string, 2> laws{"neo-hookean", "skalak"};
    CHECK(capsim::unknown_name_message("membrane law", "skalack", laws) ==
          "unknown membrane law 'skalack'; did you mean 'skalak'? allowed: neo-hookean, skalak");
    CHECK(capsim::unknown_name_message("membrane law", "qqq", laws) ==
          "unknown membrane law 'qqq'; allowed: neo-hookean, skalak");
}
