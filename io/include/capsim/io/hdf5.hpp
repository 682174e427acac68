#pragma once
// HDF5 files that survive a killed writer: the diagnostics time series and the exchange recording.
//
// Crash safety. The writers use HDF5's single-writer/multiple-reader mode (SWMR, file format "latest",
// HDF5 >= 1.10): the library then writes its metadata in an order that keeps the file consistent on disk at
// every moment, so a writer killed with SIGKILL leaves a file holding everything up to its last flush().
// SWMR forbids creating objects (groups, datasets, attributes) once it is on, hence the two phases:
//   1. set-up: the file is built under "<path>.tmp": groups, fixed arrays, attributes, extendable datasets;
//   2. the first flush() switches SWMR on and renames the file onto <path>; from then on only append() and
//      flush() are allowed (a set-up call throws capsim::Error saying so).
// Any file found at <path> is therefore readable. A file whose writer was killed still carries HDF5's
// "open for writing" mark: open it for SWMR reading (h5py: h5py.File(path, "r", swmr=True); Hdf5Reader
// does this by itself) or clear the mark with `h5clear -s`. A cleanly closed file opens in any HDF5 >= 1.10
// reader. Rows appended but not yet flushed are lost in a crash. Each flush writes the first extendable
// dataset (the first column; for a recording, make it the step index) last, after everything else is on
// disk, so its length counts the complete rows; rows of a flush cut short by a kill may read as NaN (the
// fill value). A flush that fails (a full disk: it takes its room first, docs/io.md) leaves every dataset
// at its length after the last complete flush: whole rows or none.
//
// No HDF5 header is included here: the HDF5 state lives behind pointers to implementation.

#include "capsim/io/time_series.hpp"

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace capsim::io {

namespace detail {
class SwmrFile;
} // namespace detail

/// The HDF5 back end of the diagnostics (diagnostics.h5): one extendable, chunked 1-D float64 dataset per
/// column at the root, in column order (the root group tracks creation order), and file attributes for
/// the derived parameters. See TimeSeriesWriter for the contract. On a restart (keep_rows_up_to) the kept
/// rows and the attributes of the old file are copied into the new one, which replaces the old file at the
/// first flush.
class Hdf5TimeSeries final : public TimeSeriesWriter {
public:
    Hdf5TimeSeries(const std::string& path, std::vector<std::string> columns,
                   std::optional<double> keep_rows_up_to = std::nullopt);
    ~Hdf5TimeSeries() override;
    Hdf5TimeSeries(const Hdf5TimeSeries&) = delete;
    Hdf5TimeSeries& operator=(const Hdf5TimeSeries&) = delete;

    /// A file attribute (a derived parameter); set-up phase only (before the first flush). Setting a key
    /// again replaces its value.
    void set_attribute(const std::string& key, double value);
    void set_attribute(const std::string& key, const std::string& value);

    const std::vector<std::string>& columns() const override { return columns_; }
    void append(std::span<const double> row) override;
    void flush() override;
    void close() override;

private:
    std::string path_;
    std::vector<std::string> columns_;
    std::unique_ptr<detail::SwmrFile> file_;
};

/// A general HDF5 file in the same two phases, for the exchange recording (exchange.h5): groups, fixed
/// arrays (the set-up messages) and extendable float64 datasets of a fixed row shape (e.g. N x 3 per
/// step) that grow along a new first axis. Object names are paths ("setup/membrane/nodes"); missing
/// parent groups are created.
class Hdf5Recorder {
public:
    explicit Hdf5Recorder(const std::string& path);
    ~Hdf5Recorder();
    Hdf5Recorder(const Hdf5Recorder&) = delete;
    Hdf5Recorder& operator=(const Hdf5Recorder&) = delete;

    // Set-up phase (before the first flush).
    void create_group(const std::string& group);
    /// A fixed array of the given shape (row-major, last index fastest); an empty shape is a scalar.
    void write_array(const std::string& dataset, std::span<const std::size_t> shape,
                     std::span<const double> values);
    void write_array(const std::string& dataset, std::span<const std::size_t> shape,
                     std::span<const std::int32_t> values);
    /// An attribute on a group or dataset ("/" is the file); setting a key again replaces its value.
    void set_attribute(const std::string& object, const std::string& key, double value);
    void set_attribute(const std::string& object, const std::string& key, const std::string& value);
    /// An extendable dataset of shape (rows, row_shape...), starting with 0 rows.
    void create_extendable(const std::string& dataset, std::vector<std::size_t> row_shape);

    // Either phase.
    /// Buffers one row (product of row_shape values, row-major) for `dataset`.
    void append(const std::string& dataset, std::span<const double> row);
    /// Writes every buffered row (the first call also ends the set-up phase) and flushes the file.
    void flush();
    /// flush() and close; the destructor does the same, reporting a failure on stderr.
    void close();

private:
    std::string path_;
    std::unique_ptr<detail::SwmrFile> file_;
    std::map<std::string, std::size_t> extendable_;
};

/// A dataset read back: its shape and its values converted to double, row-major.
struct Hdf5Array {
    std::vector<std::size_t> shape;
    std::vector<double> values;
};

/// Read access to any HDF5 file, including one whose SWMR writer was killed (it is then opened for SWMR
/// reading). Throws capsim::Error naming the path and the object for anything missing or unreadable.
class Hdf5Reader {
public:
    explicit Hdf5Reader(const std::string& path);
    ~Hdf5Reader();
    Hdf5Reader(const Hdf5Reader&) = delete;
    Hdf5Reader& operator=(const Hdf5Reader&) = delete;

    /// The names of the members of a group, in creation order where the group tracks it, else by name.
    std::vector<std::string> members(const std::string& group = "/") const;
    bool contains(const std::string& object) const;
    bool is_dataset(const std::string& object) const;
    std::vector<std::size_t> shape(const std::string& dataset) const;
    Hdf5Array read(const std::string& dataset) const;
    /// Entry `row` along the first axis of a dataset (e.g. step n of an N x 3 recording), row-major.
    std::vector<double> read_row(const std::string& dataset, std::size_t row) const;
    /// An integer dataset (e.g. triangles); throws for a floating-point one.
    std::vector<std::int32_t> read_int32(const std::string& dataset) const;
    /// True when the dataset's values are integers (read them with read_int32), false for floating point.
    bool holds_integers(const std::string& dataset) const;

    /// Scalar numeric and string attributes of an object ("/" is the file); other kinds are skipped.
    std::map<std::string, double> number_attributes(const std::string& object = "/") const;
    std::map<std::string, std::string> string_attributes(const std::string& object = "/") const;
    double number_attribute(const std::string& key, const std::string& object = "/") const;
    std::string string_attribute(const std::string& key, const std::string& object = "/") const;

    const std::string& path() const { return path_; }

private:
    struct Impl;
    std::string path_;
    std::unique_ptr<Impl> impl_;
};

/// Whether the HDF5 library was built thread-safe (Debian's is): only then may two threads call it at once,
/// even on different files; the library then takes one lock around each call.
bool hdf5_thread_safe();

/// Reads a time series written by Hdf5TimeSeries: the 1-D datasets at the root, in creation order, cut
/// to the complete rows: the length of the first column, less trailing rows where it is NaN (the fill
/// value of a flush the writer did not finish).
TimeSeriesTable read_hdf5_time_series(const std::string& path);

} // namespace capsim::io
