// capsim-replay: one participant alone against an exchange recording (protocol/RECORDING.md).
//   capsim-replay drive --recording FILE --role ROLE [--command CMD | --endpoint ADDRESS] [--rtol R]
//                       [--atol A] [--perturb KEY=FACTOR]... [--all-steps] [--receive-timeout S]
//   capsim-replay serve --recording FILE --role ROLE [--rtol R] [--atol A] --endpoint ADDRESS
//                       [--receive-timeout S]
#include "capsim/protocol/participant_main.hpp"
#include "capsim/protocol/role.hpp"
#include "capsim/replay/drive.hpp"
#include "capsim/replay/serve.hpp"

#include <iostream>
#include <optional>
#include <string>
#include <vector>

namespace {

constexpr const char* usage_text =
    "usage: capsim-replay drive --recording FILE --role membrane|fluid [--command CMD | --endpoint ADDRESS]\n"
    "                           [--rtol R] [--atol A] [--perturb KEY=FACTOR]... [--all-steps]\n"
    "                           [--receive-timeout SECONDS]\n"
    "       capsim-replay serve --recording FILE --role membrane|fluid [--rtol R] [--atol A]\n"
    "                           --endpoint ADDRESS [--receive-timeout SECONDS]\n";

constexpr const char* options_text =
    "drive: plays the coupler towards one participant (capsim's own for ROLE, or --command) and compares\n"
    "each reply with the recorded one; serve: answers a coupler from the recording (protocol/RECORDING.md).\n"
    "  --recording FILE           the exchange recording, RUN/exchange.h5\n"
    "  --role membrane|fluid      the role replayed against (drive) or played (serve)\n"
    "  --command CMD              drive: the participant's program and arguments (it gets --endpoint)\n"
    "  --endpoint ADDRESS         drive: bind here and wait for a participant started by hand;\n"
    "                             serve: the coupler's endpoint\n"
    "  --rtol R, --atol A         a value differs when |got - recorded| > A + R |recorded| (default 0, 0)\n"
    "  --perturb KEY=FACTOR       drive: multiply the setup attribute KEY by FACTOR (repeatable)\n"
    "  --all-steps                drive: compare at every recorded step, not up to the first gap\n"
    "  --receive-timeout SECONDS  how long a receive waits for the peer (default 30)\n"
    "  -h, --help                 this text\n";

int usage(const std::string& why) {
    std::cerr << "capsim-replay: " << why << "\n" << usage_text;
    return 64;
}

/// The whole of `text` as a number into `value` (protocol::parse_number).
bool parse_number(const std::string& text, double& value) {
    const std::optional<double> number = capsim::protocol::parse_number(text);
    value = number.value_or(0.0);
    return number.has_value();
}

} // namespace

int main(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
        if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
            std::cout << usage_text << options_text;
            return 0;
        }
    }
    if (argc < 2) {
        return usage("drive or serve?");
    }
    const std::string mode = argv[1];
    if (mode != "drive" && mode != "serve") {
        return usage("unknown mode '" + mode + "'");
    }
    capsim::replay::DriveOptions options;
    std::vector<std::string> participant_args{"capsim-replay serve"}; // what participant_main parses
    for (int i = 2; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--all-steps") {
            options.all_steps = true;
            continue;
        }
        if (i + 1 >= argc) {
            return usage("'" + arg + "' needs a value");
        }
        const std::string value = argv[++i];
        double number = 0.0;
        if (arg == "--recording") {
            options.recording = value;
        } else if (arg == "--role") {
            options.role = value;
        } else if (arg == "--command") {
            options.command = value;
        } else if (arg == "--endpoint") {
            options.endpoint = value;
            participant_args.insert(participant_args.end(), {arg, value});
        } else if (arg == "--receive-timeout" && parse_number(value, number) && number > 0) {
            options.receive_timeout = number;
            participant_args.insert(participant_args.end(), {arg, value});
        } else if (arg == "--rtol" && parse_number(value, number) && number >= 0) {
            options.tolerance.rtol = number;
        } else if (arg == "--atol" && parse_number(value, number) && number >= 0) {
            options.tolerance.atol = number;
        } else if (arg == "--perturb" && value.find('=') != std::string::npos &&
                   parse_number(value.substr(value.find('=') + 1), number)) {
            options.perturb.emplace_back(value.substr(0, value.find('=')), number);
        } else {
            return usage("bad argument '" + arg + " " + value + "'");
        }
    }
    // Any role a run may have: "membrane", "membrane-2", ... (one per membrane participant), "fluid".
    if (options.recording.empty() || !capsim::protocol::role_of_instance(options.role)) {
        return usage("--recording and --role membrane|membrane-K|fluid are required");
    }
    if (mode == "drive") {
        return capsim::replay::drive(options, std::cout, std::cerr);
    }
    try {
        capsim::replay::ReplayedParticipant participant(options.recording, options.role, options.tolerance);
        std::vector<const char*> args;
        for (const auto& a : participant_args) {
            args.push_back(a.c_str());
        }
        return capsim::protocol::participant_main(static_cast<int>(args.size()), args.data(),
                                                  "capsim-replay serve", participant);
    } catch (const std::exception& e) {
        std::cerr << "capsim-replay serve: " << e.what() << "\n";
        return 2;
    }
}
