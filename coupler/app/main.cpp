// capsim-coupler: owns the membrane nodes and the time loop of a run.
//   capsim-coupler --case FILE --run-dir DIR [--restart] [--case-folder DIR] [--case-name NAME]
//                                            (--restart: from the newest checkpoint in DIR)
//   capsim-coupler --case-reference          prints every case-file key
//   capsim-coupler --check FILE              validates a case file and prints its derived numbers
//   capsim-coupler --motion RUN_DIR          the motion mode of a run from its diagnostics.h5
//   capsim-coupler --summary RUN_DIR         the run's summary.json, computed from its diagnostics.h5
//   capsim-coupler --run-folder-prefix FILE  the safe prefix of a run folder for the case's name
//   capsim-coupler --value KEY FILE          one key's value in the case file (./capsim run --slurm)
#include "capsim/core/error.hpp"
#include "capsim/core/process.hpp"
#include "capsim/core/stop_signal.hpp"
#include "capsim/coupler/capsule_setup.hpp"
#include "capsim/coupler/case_config.hpp"
#include "capsim/coupler/coupler_run.hpp"
#include "capsim/coupler/derived_parameters.hpp"
#include "capsim/coupler/motion_mode.hpp"
#include "capsim/coupler/run_summary.hpp"
#include "capsim/protocol/run_contract.hpp"
#include "capsim/recording/last_steps.hpp"

#include <filesystem>
#include <iostream>
#include <string>

namespace {

constexpr const char* usage_text =
    "usage: capsim-coupler --case FILE --run-dir DIR [--restart] [--case-folder DIR] [--case-name NAME]\n"
    "                      [--case-origin FILE] |\n"
    "                      --check FILE |\n"
    "                      --motion RUN_DIR | --summary RUN_DIR | --run-folder-prefix FILE | "
    "--case-reference |\n"
    "                      --value KEY FILE |\n"
    "                      --help\n";

constexpr const char* options_text =
    "The coupler of a run (the launcher, ./capsim run, starts it with the membrane and the fluid).\n"
    "  --case FILE --run-dir DIR  runs the case FILE in the run folder DIR\n"
    "  --restart                  with --case: goes on from the newest checkpoint in DIR\n"
    "  --case-folder DIR          with --case: read the case's relative paths (capsule.mesh_file) from DIR,\n"
    "                             not from FILE's folder (a restart of RUN/case.toml: the original's "
    "folder)\n"
    "  --case-name NAME           with --case: the case's name when it has no [case] name (RUN/case.toml: "
    "the\n"
    "                             original file's stem)\n"
    "  --case-origin FILE         with --case: the case file the run's copy was made from, named in a "
    "refusal\n"
    "  --check FILE               validates a case file and prints its derived numbers; runs nothing\n"
    "  --motion RUN_DIR           the motion mode of a run, from RUN_DIR/diagnostics.h5\n"
    "  --summary RUN_DIR          a run's summary as JSON (summary.json), from RUN_DIR/diagnostics.h5 and\n"
    "                             RUN_DIR/case.toml, for a run that is unfinished or stopped too\n"
    "  --run-folder-prefix FILE   the safe prefix of a run folder for the case's name\n"
    "  --case-reference           the reference of every case-file key (docs/case-file.md)\n"
    "  --value KEY FILE           the value of the key KEY (fluid.ranks) in the case file FILE, once FILE "
    "is\n"
    "                             read and its keys checked, as the reference writes it\n"
    "  -h, --help                 this text\n";

int usage(const char* why) {
    std::cerr << "capsim-coupler: " << why << "\n" << usage_text;
    return capsim::protocol::run_contract::exit_usage;
}

} // namespace

int main(int argc, char** argv) {
    std::string case_path, run_dir, check_path, motion_dir, summary_dir, prefix_path, case_folder, case_name,
        case_origin, value_key, value_path;
    bool restart = false;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto value = [&](std::string& into) {
            if (i + 1 >= argc) {
                return false;
            }
            into = argv[++i];
            return true;
        };
        if (arg == "--restart") {
            restart = true;
            continue;
        }
        if (arg == "--help" || arg == "-h") {
            std::cout << usage_text << options_text;
            return 0;
        }
        if (arg == "--case-reference") {
            std::cout << capsim::coupler::case_reference();
            return 0;
        }
        if (!((arg == "--case" && value(case_path)) || (arg == "--run-dir" && value(run_dir)) ||
              (arg == "--case-folder" && value(case_folder)) || (arg == "--case-name" && value(case_name)) ||
              (arg == "--case-origin" && value(case_origin)) || (arg == "--check" && value(check_path)) ||
              (arg == "--motion" && value(motion_dir)) || (arg == "--summary" && value(summary_dir)) ||
              (arg == "--run-folder-prefix" && value(prefix_path)) ||
              (arg == "--value" && value(value_key) && value(value_path)))) {
            return usage(("unknown or incomplete argument '" + arg + "'").c_str());
        }
    }
    try {
        if (!prefix_path.empty()) {
            std::cout << capsim::coupler::run_folder_prefix(capsim::coupler::read_case_file(prefix_path).name)
                      << '\n';
            return 0;
        }
        if (!value_path.empty()) {
            std::cout << capsim::coupler::case_value(capsim::coupler::read_case_file(value_path), value_key)
                      << '\n';
            return 0;
        }
        if (!motion_dir.empty()) {
            std::cout << capsim::coupler::describe(capsim::coupler::classify_run(
                (std::filesystem::path(motion_dir) / "diagnostics.h5").string()));
            return 0;
        }
        if (!summary_dir.empty()) {
            const std::filesystem::path run(summary_dir);
            std::cout << capsim::coupler::to_json(capsim::coupler::summarize_run(
                run / "diagnostics.h5", capsim::coupler::read_case_file((run / "case.toml").string())));
            return 0;
        }
        if (!check_path.empty()) {
            const auto config = capsim::coupler::read_case_file(check_path);
            const auto derived = capsim::coupler::prepare_case(config).derived;
            capsim::recording::verify_last_steps_fit(
                config.record, static_cast<std::int64_t>(derived.node_count), std::nullopt);
            std::cout << capsim::coupler::describe(derived);
            return 0;
        }
        if (case_path.empty() || run_dir.empty()) {
            return usage("--case and --run-dir are required");
        }
        capsim::install_stop_signal_handler();
        capsim::keep_freed_memory();
        capsim::stop_when_parent_dies();
        CAPSIM_VERIFY(std::filesystem::is_directory(run_dir), "run folder " << run_dir << " does not exist");
        capsim::coupler::CouplerRun run(
            capsim::coupler::read_case_file(case_path, case_folder, case_name, case_origin), run_dir,
            restart);
        return run.run();
    } catch (const std::exception& e) {
        std::cerr << "capsim-coupler: " << e.what() << '\n';
        return capsim::protocol::run_contract::exit_failure;
    }
}
