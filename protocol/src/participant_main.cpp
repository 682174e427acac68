#include "capsim/protocol/participant_main.hpp"

#include "capsim/core/process.hpp"
#include "capsim/core/stop_signal.hpp"

#include <charconv>
#include <cmath>
#include <iostream>
#include <string>

namespace capsim::protocol {

int participant_main(int argc, const char* const* argv, std::string_view program, Participant& participant) {
    const auto print_usage = [&](std::ostream& out) {
        out << "usage: " << program
            << " --endpoint ADDRESS [--receive-timeout SECONDS] [--curve-keys FILE]\n";
    };
    // The reason comes in pieces, printed one after the other (concatenating them trips a false
    // -Wrestrict of GCC 12 at -O3).
    const auto usage = [&](std::string_view why, std::string_view what = {}, std::string_view rest = {}) {
        std::cerr << program << ": " << why << what << rest << "\n";
        print_usage(std::cerr);
        return 64;
    };
    std::string endpoint, curve_keys;
    double timeout = 30.0;
    for (int i = 1; i < argc; i += 2) {
        const std::string_view arg = argv[i];
        if (arg == "--help" || arg == "-h") {
            print_usage(std::cout);
            std::cout
                << "Plays its role of the capsim protocol (protocol/PROTOCOL.md) for the coupler at "
                   "ADDRESS;\nthe launcher, ./capsim run, starts it.\n"
                   "  --endpoint ADDRESS         the coupler's endpoint (ipc://PATH or tcp://HOST:PORT)\n"
                   "  --receive-timeout SECONDS  how long a receive waits for the coupler (default 30)\n"
                   "  --curve-keys FILE          tcp with CURVE: the key file the coupler made for it\n"
                   "  -h, --help                 this text\n";
            return 0;
        }
        if (i + 1 >= argc) {
            return usage("'", arg, "' needs a value");
        }
        const std::string_view value = argv[i + 1];
        if (arg == "--endpoint") {
            endpoint = value;
        } else if (arg == "--curve-keys") {
            curve_keys = value;
        } else if (arg == "--receive-timeout") {
            const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), timeout);
            if (ec != std::errc{} || end != value.data() + value.size() || !(timeout > 0)) {
                return usage("--receive-timeout needs a positive number of seconds, not '", value, "'");
            }
        } else {
            return usage("unknown argument '", arg, "'");
        }
    }
    if (endpoint.empty()) {
        return usage("--endpoint is required");
    }
    install_stop_signal_handler();
    keep_freed_memory();
    stop_when_parent_dies();
    try {
        EndpointOptions options;
        options.receive_timeout = std::chrono::milliseconds(std::llround(timeout * 1000));
        // A stop signal reaches the coupler too (a terminal's Ctrl-C, a scheduler's SIGTERM): it finishes
        // the step under way, asks for a checkpoint and shuts the run down, so keep answering it a while.
        options.stop_grace = participant_stop_grace;
        if (!curve_keys.empty()) {
            options.curve = read_curve_key_file(curve_keys);
        }
        Endpoint link = Endpoint::connect(endpoint, "coupler", options);
        return serve(link, participant);
    } catch (const std::exception& e) {
        std::cerr << program << ": " << e.what() << '\n';
        return exit_failure;
    }
}

} // namespace capsim::protocol
