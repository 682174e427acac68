#pragma once
// The checkpoints of a run folder (docs/architecture.md, Checkpoints; docs/running.md): checkpoint/step-<n>/
// holds one file per process, the state of the whole run at the start of step n (after n steps):
//   coupler.h5   the nodes, the integrator's history, the volume budget, the diagnostics' unwrapping state
//                and the time split so far, labelled with the case's and the builds' fingerprints;
//   fluid.h5     the fluid's own state (PROTOCOL.md `checkpoint`), and likewise for any participant that
//                lists the checkpoint capability; a stateless participant (capsim's membrane) has none.
// A checkpoint is built in checkpoint/step-<n>.partial/ and renamed to step-<n> only when every file is
// complete and on the disk (io::commit_folder), so a folder named step-<n> is always whole: a process killed
// while writing leaves a .partial folder, which no restart reads and the next checkpoint removes. The newest
// `keep` checkpoints are kept.

#include "capsim/core/state_archive.hpp"
#include "capsim/io/state_file.hpp"
#include "capsim/protocol/session.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace capsim::coupler {

/// A complete checkpoint: its step and folder.
struct CheckpointFolder {
    std::int64_t step = 0;
    std::filesystem::path folder;
};

/// The newest complete checkpoint of a run folder, or nothing.
std::optional<CheckpointFolder> latest_checkpoint(const std::filesystem::path& run_dir);

class Checkpoints {
public:
    /// Checkpoints every `every` steps (0: only when asked, on a stop signal), keeping the newest `keep`.
    Checkpoints(std::filesystem::path run_dir, std::int64_t every, int keep);

    /// True when step n (n > the first step of this process's run) is on the schedule.
    bool due(std::int64_t n, std::int64_t first_step) const {
        return every_ > 0 && n > first_step && n % every_ == 0;
    }
    /// Starts the checkpoint of step n: an empty checkpoint/step-<n>.partial/ (a stale one removed).
    std::filesystem::path begin(std::int64_t n);
    /// Makes the checkpoint of step n complete (renames its .partial folder), then removes the checkpoints
    /// beyond the newest `keep` and any other .partial folder. Returns its folder.
    std::filesystem::path commit(std::int64_t n);

private:
    std::filesystem::path root_;
    std::int64_t every_;
    int keep_;
};

/// "step-000000012345", the name of step n's checkpoint folder.
std::string checkpoint_name(std::int64_t n);

/// One input of a run: its name ("case.toml", "capsule.mesh_file"), the file read, and its bytes'
/// fingerprint.
struct RunInput {
    std::string name;
    std::string file;
    std::string fingerprint;
};

/// What a checkpoint must match to be restored: the inputs it was made from (the fingerprint of all of them,
/// the case file's text and every file it names, and each one's) and the coupler's build. The participants'
/// builds are in the checkpoint too, compared after their hellos.
struct CheckpointOrigin {
    std::string case_fingerprint;
    std::string build;
    std::vector<RunInput> inputs;
};

/// The origin of a run on `inputs` (name, file, bytes), in their order, by the coupler's build.
CheckpointOrigin make_origin(const std::vector<std::pair<RunInput, std::string>>& inputs);

/// Writes the checkpoint of step n (the state after n steps): each participant that lists the checkpoint
/// capability writes <role>.h5 (a `checkpoint` request), `save` writes the coupler's own state to coupler.h5
/// with the labels of `origin` and of the participants, and the step as the dataset `checkpoint_step`; then
/// the folder is committed. Each participant's request carries the case fingerprint. Returns the folder.
std::filesystem::path write_checkpoint(Checkpoints& checkpoints, std::int64_t n,
                                       const CheckpointOrigin& origin,
                                       std::span<protocol::ParticipantLink* const> links,
                                       const std::function<void(StateArchive&)>& save);

/// A checkpoint opened for a restart: its folder and the coupler's file in it.
struct CheckpointReader {
    /// Opens the coupler's file of `checkpoint` and refuses, naming both values, one of another case (the
    /// input that differs), of another coupler build, or whose step label or step dataset is not the step
    /// of its folder's name.
    CheckpointReader(CheckpointFolder checkpoint, const CheckpointOrigin& expected);
    CheckpointFolder checkpoint;
    io::StateFileReader coupler;
};

/// After the handshake of a restart: refuses participants of other builds than those that wrote the
/// checkpoint, or whose capabilities no longer fit it; asks each checkpointing participant to restore its
/// file (`restore` to the checkpoint's step); and restores the coupler's state with `restore`. A participant
/// that neither checkpoints nor says it is stateless is restarted from its setup alone, said in the log.
void restore_checkpoint(CheckpointReader& checkpoint, std::span<protocol::ParticipantLink* const> links,
                        const std::function<void(StateArchive&)>& restore);

} // namespace capsim::coupler
