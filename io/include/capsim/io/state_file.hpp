#pragma once
// Checkpoint files (docs/architecture.md, checkpoints): a StateArchive (capsim/core/state_archive.hpp) in one
// HDF5 file, so that a checkpoint can be opened with h5py like every other file capsim writes. Each array,
// integer and number is a dataset under its name ("coarse/populations", "step"); the labels (which solver,
// which build, which setup, which step) are string attributes of the file. Each dataset carries the FNV-1a
// checksum of its values (capsim/core/fingerprint.hpp) as its string attribute "fnv1a": the reader refuses,
// naming the file, the dataset and both checksums, values that are not those written (a flipped bit).
//
// A checkpoint is never half there. The writer builds "<path>.tmp", and commit() syncs it to the disk and
// renames it onto <path>; a writer destroyed before commit() removes its .tmp. commit_folder() does the same
// for a folder of such files (a checkpoint of all three processes): a folder is either absent or complete.

#include "capsim/core/state_archive.hpp"

#include <map>
#include <memory>
#include <string>

namespace capsim::io {

class StateFileWriter final : public StateArchive {
public:
    /// Creates "<path>.tmp"; throws capsim::Error naming the path and HDF5's reason when it cannot.
    explicit StateFileWriter(std::string path);
    ~StateFileWriter() override;
    StateFileWriter(const StateFileWriter&) = delete;
    StateFileWriter& operator=(const StateFileWriter&) = delete;

    /// A string attribute of the file (what a reader checks before it restores).
    void label(const std::string& key, const std::string& value);
    /// Closes the file, syncs it to the disk and renames it onto the path.
    void commit();

    bool reading() const override { return false; }
    void array(std::string_view name, std::span<double> values) override;
    void vector(std::string_view name, std::vector<double>& values) override;
    void integer(std::string_view name, std::int64_t& value) override;
    void number(std::string_view name, double& value) override;
    using StateArchive::array;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

class StateFileReader final : public StateArchive {
public:
    /// Opens a committed state file; throws capsim::Error naming the path when it is missing or unreadable.
    /// Each read verifies the dataset's checksum and throws capsim::Error naming it when it does not match.
    explicit StateFileReader(std::string path);
    ~StateFileReader() override;
    StateFileReader(const StateFileReader&) = delete;
    StateFileReader& operator=(const StateFileReader&) = delete;

    const std::string& path() const;
    /// Every string attribute of the file.
    const std::map<std::string, std::string>& labels() const;
    /// One label; throws capsim::Error naming the file when it is missing.
    const std::string& label(const std::string& key) const;

    bool reading() const override { return true; }
    void array(std::string_view name, std::span<double> values) override;
    void vector(std::string_view name, std::vector<double>& values) override;
    void integer(std::string_view name, std::int64_t& value) override;
    void number(std::string_view name, double& value) override;
    using StateArchive::array;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Syncs every file in the folder `from`, renames it onto `to` (which must not exist) and syncs the parent
/// folder, so that `to` appears complete or not at all. Throws capsim::Error naming both paths on failure.
void commit_folder(const std::string& from, const std::string& to);

} // namespace capsim::io
