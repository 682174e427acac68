// Which steps exchange.h5 records: the first steps, every k-th, a window; off records none.
#include "capsim/recording/schedule.hpp"

#include <catch2/catch.hpp>

using RecordConfig = capsim::recording::RecordSchedule;
using capsim::recording::recorded_step;

TEST_CASE("the record schedule takes the first steps, every k-th step and a window") {
    RecordConfig s; // the default: the first 100 steps and every 1000th
    CHECK(recorded_step(s, 0));
    CHECK(recorded_step(s, 99));
    CHECK_FALSE(recorded_step(s, 100));
    CHECK(recorded_step(s, 3000));
    CHECK_FALSE(recorded_step(s, 3001));
    s.every = 0;
    CHECK_FALSE(recorded_step(s, 3000));
    s.window = {true, 5000.0, 5002.0};
    CHECK_FALSE(recorded_step(s, 4999));
    CHECK(recorded_step(s, 5000));
    CHECK(recorded_step(s, 5002));
    CHECK_FALSE(recorded_step(s, 5003));
    s.enabled = false;
    CHECK_FALSE(recorded_step(s, 0));
    CHECK_FALSE(recorded_step(s, 5001));
}
