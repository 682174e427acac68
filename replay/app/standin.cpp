// capsim-standin: a stand-in participant (replay/standins.hpp).
//   capsim-standin fluid --flow shear|rotation|strain [--rate K] --endpoint ADDRESS [--receive-timeout S]
//   capsim-standin membrane [--pressure P] --endpoint ADDRESS [--receive-timeout S]
#include "capsim/protocol/participant_main.hpp"
#include "capsim/replay/standins.hpp"

#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

int main(int argc, char** argv) {
    const auto usage = [](const std::string& why) {
        std::cerr
            << "capsim-standin: " << why
            << "\nusage: capsim-standin fluid --flow shear|rotation|strain [--rate K] --endpoint ADDRESS\n"
               "       capsim-standin membrane [--pressure P] --endpoint ADDRESS\n";
        return 64;
    };
    for (int i = 1; i < argc; ++i) {
        if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
            std::cout
                << "usage: capsim-standin fluid --flow shear|rotation|strain [--rate K] --endpoint ADDRESS\n"
                   "       capsim-standin membrane [--pressure P] --endpoint ADDRESS\n"
                   "A stand-in participant (replay/standins.hpp); both take --receive-timeout SECONDS.\n";
            return 0;
        }
    }
    if (argc < 2 || (std::string(argv[1]) != "fluid" && std::string(argv[1]) != "membrane")) {
        return usage("fluid or membrane?");
    }
    const std::string role = argv[1];
    std::string flow = "shear";
    double rate = -1.0, pressure = 0.0;
    std::vector<std::string> rest{"capsim-standin"};
    for (int i = 2; i < argc; ++i) {
        const std::string arg = argv[i];
        if (i + 1 >= argc) {
            return usage("'" + arg + "' needs a value");
        }
        const std::string value = argv[++i];
        double* number = arg == "--rate" ? &rate : arg == "--pressure" ? &pressure : nullptr;
        if (arg == "--flow") {
            flow = value;
        } else if (number != nullptr) {
            const std::optional<double> parsed = capsim::protocol::parse_number(value);
            if (!parsed) {
                return usage(arg + " needs a number, not '" + value + "'");
            }
            *number = *parsed;
        } else {
            rest.insert(rest.end(), {arg, value}); // --endpoint, --receive-timeout
        }
    }
    try {
        std::unique_ptr<capsim::protocol::Participant> participant;
        if (role == "fluid") {
            participant = std::make_unique<capsim::replay::LinearFlowFluid>(
                capsim::replay::linear_flow_from_name(flow), rate);
        } else {
            participant = std::make_unique<capsim::replay::PrescribedForceMembrane>(pressure);
        }
        std::vector<const char*> args;
        for (const auto& a : rest) {
            args.push_back(a.c_str());
        }
        return capsim::protocol::participant_main(static_cast<int>(args.size()), args.data(),
                                                  "capsim-standin", *participant);
    } catch (const std::exception& e) {
        std::cerr << "capsim-standin: " << e.what() << "\n";
        return 64;
    }
}
