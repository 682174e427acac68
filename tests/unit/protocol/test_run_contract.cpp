// The run's contract as the launcher reads it (protocol/run_contract.env): one shell assignment per value,
// equal to the constants the programs use (run_contract.hpp), and a launcher that takes them from there
// instead of restating them.

#include "capsim/protocol/run_contract.hpp"
#include "capsim/protocol/session.hpp"

#include <catch2/catch.hpp>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

namespace rc = capsim::protocol::run_contract;

namespace {

std::string text_of(const std::string& path) {
    std::ifstream in(path);
    REQUIRE(in);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

std::map<std::string, std::string> assignments() {
    std::map<std::string, std::string> out;
    std::istringstream lines(text_of(CAPSIM_TEST_SOURCE_DIR "/protocol/run_contract.env"));
    for (std::string line; std::getline(lines, line);) {
        if (line.empty() || line[0] == '#') {
            continue;
        }
        const auto eq = line.find('=');
        REQUIRE(eq != std::string::npos);
        REQUIRE(std::regex_match(line, std::regex("capsim_[a-z_]+=[A-Za-z0-9_]+"))); // safe for eval
        out[line.substr(0, eq)] = line.substr(eq + 1);
    }
    return out;
}

} // namespace

TEST_CASE("the run contract's shell assignments are the programs' constants", "[protocol][run_contract]") {
    const auto a = assignments();
    REQUIRE(a.at("capsim_exit_done") == std::to_string(capsim::protocol::exit_shutdown));
    REQUIRE(a.at("capsim_exit_failure") == std::to_string(capsim::protocol::exit_failure));
    REQUIRE(a.at("capsim_exit_coupler_failed") == std::to_string(capsim::protocol::exit_coupler_failed));
    REQUIRE(a.at("capsim_failure_file") == std::string(rc::failure_file));
    REQUIRE(a.at("capsim_stop_grace") == std::to_string(rc::launcher_stop_grace_seconds));
    REQUIRE(a.at("capsim_end_wait") == std::to_string(rc::launcher_end_wait_seconds));
    REQUIRE(a.at("capsim_participant_stop_grace_ms") == std::to_string(rc::participant_stop_grace.count()));
}

TEST_CASE("the launcher takes the exit statuses, the failure file and the graces from the contract",
          "[protocol][run_contract]") {
    const std::string launcher = text_of(CAPSIM_TEST_SOURCE_DIR "/tools/launch.sh");
    REQUIRE(launcher.find("protocol/run_contract.env") != std::string::npos);
    for (const char* used : {"$capsim_exit_done", "$capsim_failure_file", "$capsim_exit_coupler_failed",
                             "$capsim_exit_failure", "$capsim_stop_grace", "$capsim_end_wait"}) {
        INFO(used);
        REQUIRE(launcher.find(used) != std::string::npos);
    }
    // None of them restated: no failure file by name, no grace or status as a bare number.
    REQUIRE(launcher.find("/failure\"") == std::string::npos);
    REQUIRE_FALSE(std::regex_search(launcher, std::regex(R"(stop_all [1-9])")));
    REQUIRE_FALSE(std::regex_search(launcher, std::regex(R"(\]:-\}" = [0-9])")));
}
