#pragma once
// A ParaView collection (.pvd): the list of (time, part, file) that makes a series of .vtp/.vti files one
// animation. Every change rewrites the whole file to "<path>.tmp" and renames it onto <path> (an atomic
// replacement on POSIX), so the .pvd on disk is always a complete, valid collection: after a crash it
// lists every dataset added before the crash, and a leftover .tmp file is ignored and later overwritten.

#include <optional>
#include <string>
#include <vector>

namespace capsim::io {

/// One <DataSet> of a collection: `file` is relative to the folder of the .pvd.
struct PvdEntry {
    double time = 0.0;
    int part = 0;
    std::string file;
};

class PvdSeries {
public:
    /// Starts the collection at `path` and writes it (empty) at once, so an unwritable path fails here.
    /// Without `keep_entries_up_to` an existing file is replaced. With it (a restart at that time), the
    /// entries of an existing file with time <= keep_entries_up_to are kept and the rest dropped; a
    /// missing file starts empty.
    explicit PvdSeries(std::string path, std::optional<double> keep_entries_up_to = std::nullopt);

    /// Adds a dataset and rewrites the collection. `relative_dataset_path` is relative to the folder of
    /// the .pvd and must exist already (write the dataset first, then add it: the collection never names
    /// a missing file). Times must not decrease; several parts (e.g. the coarse and the fine lattice
    /// block) may share a time.
    void add(double time, const std::string& relative_dataset_path, int part = 0);

    const std::vector<PvdEntry>& entries() const { return entries_; }
    const std::string& path() const { return path_; }

private:
    void write() const;

    std::string path_;
    std::vector<PvdEntry> entries_;
};

/// Parses a .pvd (with VTK's XML parser) into its entries, in file order. Throws capsim::Error naming the
/// path for a missing file, malformed XML, or a <DataSet> without a valid timestep or file.
std::vector<PvdEntry> read_pvd(const std::string& path);

} // namespace capsim::io
