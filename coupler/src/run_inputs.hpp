#pragma once
// The inputs of a run (docs/io.md, the run folder): the case file as run and each file it names, kept in
// RUN/inputs/ at the first start and read from there by the run and by every restart.

#include "capsim/coupler/case_config.hpp"
#include "capsim/coupler/checkpoints.hpp"

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace capsim::coupler::detail {

/// A file's bytes: every input's go into the fingerprint.
std::string read_text(const std::filesystem::path& path);

/// The inputs of a run: the case file as run, then each file it names (read from the run's copies, which
/// `config`'s paths are set to).
std::vector<std::pair<RunInput, std::string>> run_inputs(CaseConfig& config,
                                                         const std::filesystem::path& run_dir, bool restart);

} // namespace capsim::coupler::detail
