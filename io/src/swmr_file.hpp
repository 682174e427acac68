#pragma once
// The HDF5 writer behind Hdf5TimeSeries and Hdf5Recorder: an HDF5 file in the "latest" format built under
// a temporary name (set-up phase), switched to SWMR writing and renamed into place at the first flush
// (append phase). See capsim/io/hdf5.hpp for what this guarantees.

#include "hdf5_support.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace capsim::io::detail {

class SwmrFile {
public:
    /// What to do with a file already at `path` until the first flush replaces it.
    enum class Existing { remove, keep_until_first_flush };

    SwmrFile(std::string path, Existing existing);
    ~SwmrFile();
    SwmrFile(const SwmrFile&) = delete;
    SwmrFile& operator=(const SwmrFile&) = delete;

    // Set-up phase.
    void create_group(const std::string& group);
    void write_array(const std::string& dataset, std::span<const std::size_t> shape, const void* values,
                     std::size_t count, hid_t memory_type, hid_t file_type);
    void set_attribute(const std::string& object, const std::string& key, double value);
    void set_attribute(const std::string& object, const std::string& key, const std::string& value);
    /// Returns the index that append() takes.
    std::size_t create_extendable(const std::string& dataset, std::vector<std::size_t> row_shape);

    // Either phase.
    void append(std::size_t dataset, std::span<const double> row);
    /// Writes the buffered rows: every extendable dataset but the first, an HDF5 flush, then the first
    /// one and another flush (so the first one's length counts complete rows). When a step fails (a full
    /// disk), every dataset goes back to its length after the last complete flush, and the rows stay
    /// buffered: whole rows or none, in every dataset.
    void flush();
    /// Flushes and closes. When the flush fails (a full or read-only disk) the handles are let go all the
    /// same and the error is thrown: the file holds what the last successful flush wrote.
    void close();
    /// Closes without flushing and removes the file still being built: for a writer whose set-up failed.
    void abandon() noexcept;

private:
    struct Extendable {
        std::string name;
        Hid dataset;
        std::vector<hsize_t> row_shape;
        std::size_t row_size = 1;
        std::size_t chunk_rows = 1;
        hsize_t rows_written = 0; ///< by the last complete flush
        std::vector<double> pending;
        bool extended = false; ///< by the flush under way, beyond rows_written
    };

    /// Closes every handle without flushing (HDF5 quiet).
    void release() noexcept;
    void verify_setup_phase(const std::string& what) const;
    void verify_open(const std::string& what) const;
    /// Extends `extendable` by its pending rows and writes them (kept pending until commit()).
    void write_pending(Extendable& extendable);
    /// After a complete flush: the rows written count, and are no longer pending.
    void commit() noexcept;
    /// After a failed flush: every dataset it extended shrinks back to its rows of the last complete one.
    void roll_back() noexcept;
    void flush_file();
    /// An upper bound of the bytes the next flush adds to the file.
    std::size_t bytes_to_reserve() const;
    /// Takes that room on the disk (the file's blocks past HDF5's end of allocation) before the flush.
    void reserve_space();
    /// After close: cuts the file back to the end HDF5 recorded, past which lies unused reserve.
    void trim_reserve() const noexcept;
    std::string where() const { return "'" + path_ + "'"; }

    std::string path_;
    std::string building_path_;
    Hid file_;
    bool swmr_ = false;
    std::vector<Extendable> extendables_;
};

} // namespace capsim::io::detail
