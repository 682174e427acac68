#include "run_inputs.hpp"

#include "capsim/core/error.hpp"
#include "capsim/io/text_file.hpp"

#include <algorithm>
#include <fstream>
#include <iostream>
#include <sstream>

namespace capsim::coupler::detail {

namespace fs = std::filesystem;

std::string read_text(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    CAPSIM_VERIFY(in, "cannot read the input '" << path.string() << "'");
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

namespace {

/// The run folder keeps a copy of every file the case names (RUN/inputs/<name>), made at the first start;
/// the run reads the copy, and so does a restart, whatever became of the original since. Returns the copy.
fs::path keep_input(const fs::path& run_dir, const std::string& original, bool restart) {
    const fs::path kept = run_dir / "inputs" / fs::path(original).filename();
    if (!restart || !fs::exists(kept)) {
        if (!fs::is_regular_file(original)) {
            return original; // the case's check names it (prepare_case)
        }
        std::error_code error;
        fs::create_directories(kept.parent_path(), error);
        CAPSIM_VERIFY(!error,
                      "cannot make the folder " << kept.parent_path().string() << ": " << error.message());
        io::write_text_file(kept.string(), read_text(original));
        return kept;
    }
    std::error_code error;
    if (!fs::exists(original, error) || read_text(original) != read_text(kept)) {
        std::cout << "capsim-coupler: " << original << " is not as it was when the run started; the restart "
                  << "reads the run's copy " << kept.string() << "\n";
    }
    return kept;
}

} // namespace

std::vector<std::pair<RunInput, std::string>> run_inputs(CaseConfig& config, const fs::path& run_dir,
                                                         bool restart) {
    std::vector<std::pair<RunInput, std::string>> inputs;
    inputs.push_back({{"case.toml", config.path, ""}, config.text});
    const std::string original_template = config.capsule.mesh_file;
    for (std::size_t i = 0; i < config.capsules.size(); ++i) {
        CapsuleConfig& capsule = config.capsules[i];
        if (capsule.mesh_file.empty()) {
            continue;
        }
        const std::string original = capsule.mesh_file;
        const fs::path kept = keep_input(run_dir, original, restart);
        if (fs::is_regular_file(kept)) {
            capsule.mesh_file = kept.string();
            if (original == original_template) {
                config.capsule.mesh_file = kept.string();
            }
            // Each file once, however many capsules share it; named as the case names it.
            const std::string key = config.capsules.size() == 1
                                        ? "capsule.mesh_file"
                                        : "capsules[" + std::to_string(i) + "].mesh_file";
            const bool seen = std::any_of(inputs.begin(), inputs.end(), [&](const auto& input) {
                return input.first.file == kept.string();
            });
            if (!seen) {
                inputs.push_back({{key, kept.string(), ""}, read_text(kept)});
            }
        }
    }
    return inputs;
}

} // namespace capsim::coupler::detail
