#include "capsim/coupler/checkpoints.hpp"

#include "capsim/core/build_info.hpp"
#include "capsim/core/error.hpp"
#include "capsim/core/fingerprint.hpp"
#include "capsim/io/state_file.hpp"
#include "capsim/protocol/control_messages.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <iostream>
#include <vector>

namespace capsim::coupler {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view prefix = "step-";
constexpr std::string_view partial = ".partial";

/// The step of a complete checkpoint's folder name, or nothing for any other name.
std::optional<std::int64_t> step_of(const std::string& name) {
    if (!name.starts_with(prefix) || name.size() == prefix.size()) {
        return std::nullopt;
    }
    std::int64_t step = -1;
    const char* first = name.data() + prefix.size();
    const char* last = name.data() + name.size();
    const auto [end, ec] = std::from_chars(first, last, step);
    if (ec != std::errc{} || end != last || step < 0) {
        return std::nullopt;
    }
    return step;
}

std::vector<CheckpointFolder> complete_checkpoints(const fs::path& root) {
    std::vector<CheckpointFolder> found;
    std::error_code error;
    if (!fs::is_directory(root, error)) {
        return found;
    }
    for (const auto& entry : fs::directory_iterator(root)) {
        if (const auto step = step_of(entry.path().filename().string()); step && entry.is_directory()) {
            found.push_back({*step, entry.path()});
        }
    }
    std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.step < b.step; });
    return found;
}

} // namespace

std::string checkpoint_name(std::int64_t n) {
    char name[32];
    std::snprintf(name, sizeof name, "step-%012lld", static_cast<long long>(n));
    return name;
}

std::optional<CheckpointFolder> latest_checkpoint(const fs::path& run_dir) {
    const auto found = complete_checkpoints(run_dir / "checkpoint");
    if (found.empty()) {
        return std::nullopt;
    }
    return found.back();
}

Checkpoints::Checkpoints(fs::path run_dir, std::int64_t every, int keep)
    : root_(std::move(run_dir) / "checkpoint")
    , every_(every)
    , keep_(std::max(keep, 1)) {}

fs::path Checkpoints::begin(std::int64_t n) {
    const fs::path folder = root_ / (checkpoint_name(n) + std::string(partial));
    std::error_code error;
    fs::remove_all(folder, error);
    fs::create_directories(folder, error);
    CAPSIM_VERIFY(!error, "cannot make the checkpoint folder " << folder << ": " << error.message());
    return folder;
}

fs::path Checkpoints::commit(std::int64_t n) {
    const fs::path done = root_ / checkpoint_name(n);
    std::error_code error;
    fs::remove_all(done, error); // a checkpoint of the same step from before a restart
    io::commit_folder((root_ / (checkpoint_name(n) + std::string(partial))).string(), done.string());
    const auto found = complete_checkpoints(root_);
    for (std::size_t i = 0; i + static_cast<std::size_t>(keep_) < found.size(); ++i) {
        fs::remove_all(found[i].folder, error);
    }
    for (const auto& entry : fs::directory_iterator(root_)) {
        if (entry.path().filename().string().ends_with(partial)) {
            fs::remove_all(entry.path(), error);
        }
    }
    return done;
}

namespace {

constexpr const char* coupler_kind = "capsim-coupler checkpoint";
constexpr const char* step_dataset = "checkpoint_step";

std::string input_label(const RunInput& input) {
    return "input:" + input.name;
}

/// How a participant's state is kept: "checkpoint" (its own file), "stateless" (it needs none), "none".
std::string state_kind(const protocol::ParticipantIdentity& identity) {
    if (protocol::has_capability(identity, protocol::capability_checkpoint)) {
        return "checkpoint";
    }
    return protocol::has_capability(identity, protocol::capability_stateless) ? "stateless" : "none";
}

std::string solver_of(const protocol::ParticipantIdentity& identity) {
    return identity.solver + " " + identity.version;
}

} // namespace

CheckpointOrigin make_origin(const std::vector<std::pair<RunInput, std::string>>& inputs) {
    CheckpointOrigin origin;
    origin.build = std::string(build_version()) + " (" + std::string(build_commit()) + ")";
    Fingerprint all;
    for (const auto& [input, bytes] : inputs) {
        // Each input's name and length first, so that no two different lists of inputs hash the same bytes.
        all.add(input.name).add(std::string_view("\0", 1)).add(std::to_string(bytes.size()));
        all.add(std::string_view("\0", 1)).add(bytes);
        RunInput kept = input;
        kept.fingerprint = Fingerprint().add(bytes).hex();
        origin.inputs.push_back(std::move(kept));
    }
    origin.case_fingerprint = all.hex();
    return origin;
}

fs::path write_checkpoint(Checkpoints& checkpoints, std::int64_t n, const CheckpointOrigin& origin,
                          std::span<protocol::ParticipantLink* const> links,
                          const std::function<void(StateArchive&)>& save) {
    const fs::path folder = checkpoints.begin(n);
    io::StateFileWriter coupler((folder / "coupler.h5").string());
    coupler.label("kind", coupler_kind);
    coupler.label("case", origin.case_fingerprint);
    coupler.label("build", origin.build);
    coupler.label("step", std::to_string(n));
    for (const RunInput& input : origin.inputs) {
        coupler.label(input_label(input), input.fingerprint);
    }
    for (protocol::ParticipantLink* link : links) {
        const auto& identity = link->identity();
        coupler.label(link->role() + ".solver", solver_of(identity));
        coupler.label(link->role() + ".state", state_kind(identity));
        if (state_kind(identity) == "checkpoint") {
            link->control(protocol::ControlRequest{protocol::MessageType::checkpoint, n,
                                                   (folder / (link->role() + ".h5")).string(),
                                                   origin.case_fingerprint}
                              .write());
        }
    }
    std::int64_t step = n;
    coupler.integer(step_dataset, step);
    save(coupler);
    coupler.commit();
    return checkpoints.commit(n);
}

namespace {

/// Refuses a checkpoint of other inputs, naming the inputs whose fingerprints differ.
void verify_inputs(const CheckpointReader& reader, const CheckpointOrigin& expected) {
    const std::string saved = reader.coupler.label("case");
    if (saved == expected.case_fingerprint) {
        return;
    }
    const std::string folder = reader.checkpoint.folder.string();
    const auto& labels = reader.coupler.labels();
    for (const RunInput& input : expected.inputs) {
        const auto then = labels.find(input_label(input));
        if (then == labels.end() || then->second == input.fingerprint) {
            continue;
        }
        CAPSIM_VERIFY(input.name != "case.toml",
                      "the checkpoint "
                          << folder << " belongs to another case: its case file has the fingerprint "
                          << then->second << ", this case file " << input.fingerprint << " (" << input.file
                          << "; a restart must run the case file as it was run)");
        CAPSIM_VERIFY(false, "the checkpoint " << folder << " was made with another " << input.name << ": "
                                               << input.file << " has the fingerprint " << input.fingerprint
                                               << ", the checkpoint's was " << then->second
                                               << " (a restart must read the inputs it was started with)");
    }
    CAPSIM_VERIFY(false, "the checkpoint "
                             << folder << " belongs to another case: its case file and inputs have the "
                             << "fingerprint " << saved << ", this case file " << expected.case_fingerprint
                             << " (a restart must run the case file as it was run)");
}

} // namespace

CheckpointReader::CheckpointReader(CheckpointFolder where, const CheckpointOrigin& expected)
    : checkpoint(std::move(where))
    , coupler((checkpoint.folder / "coupler.h5").string()) {
    const std::string file = coupler.path();
    CAPSIM_VERIFY(coupler.label("kind") == coupler_kind,
                  "'" << file << "' is a " << coupler.label("kind") << ", not a " << coupler_kind);
    verify_inputs(*this, expected);
    CAPSIM_VERIFY(coupler.label("build") == expected.build,
                  "the checkpoint " << checkpoint.folder.string() << " was written by capsim-coupler "
                                    << coupler.label("build") << "; this is capsim-coupler " << expected.build
                                    << " (a checkpoint is restored only by the build that wrote it)");
    CAPSIM_VERIFY(coupler.label("step") == std::to_string(checkpoint.step),
                  "the checkpoint " << checkpoint.folder.string() << " says it is of step "
                                    << coupler.label("step") << ", its folder's name says "
                                    << checkpoint.step);
    std::int64_t step = -1;
    coupler.integer(step_dataset, step);
    CAPSIM_VERIFY(step == checkpoint.step, "the checkpoint '" << file << "' holds the state of step " << step
                                                              << " (dataset " << step_dataset
                                                              << "), but its label and folder say step "
                                                              << checkpoint.step);
}

void restore_checkpoint(CheckpointReader& reader, std::span<protocol::ParticipantLink* const> links,
                        const std::function<void(StateArchive&)>& restore) {
    const std::int64_t n = reader.checkpoint.step;
    for (protocol::ParticipantLink* link : links) {
        const std::string& role = link->role();
        const auto& identity = link->identity();
        const std::string saved = reader.coupler.label(role + ".solver");
        CAPSIM_VERIFY(saved == solver_of(identity), "the checkpoint " << reader.checkpoint.folder.string()
                                                                      << " was made with the " << role << " "
                                                                      << saved << "; this " << role << " is "
                                                                      << solver_of(identity));
        const std::string kind = reader.coupler.label(role + ".state");
        CAPSIM_VERIFY(kind == state_kind(identity),
                      "the checkpoint " << reader.checkpoint.folder.string() << " keeps the " << role
                                        << "'s state as '" << kind << "', but this " << role
                                        << "'s capabilities make it '" << state_kind(identity) << "'");
        if (kind == "checkpoint") {
            link->control(protocol::ControlRequest{protocol::MessageType::restore, n,
                                                   (reader.checkpoint.folder / (role + ".h5")).string(),
                                                   reader.coupler.label("case")}
                              .write());
        } else if (kind == "none") {
            std::cout << "capsim-coupler: the " << role << " (" << solver_of(identity)
                      << ") keeps no checkpoints and does not say it is stateless: it restarts from its "
                         "setup at step "
                      << n << " alone, which continues the run exactly only if it keeps no state between "
                      << "steps\n";
        }
    }
    restore(reader.coupler);
}

} // namespace capsim::coupler
