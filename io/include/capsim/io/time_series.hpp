#pragma once
// Time series of rows (the diagnostics: step, kt, D, theta, ...): one interface, TimeSeriesWriter, and its
// back ends, Hdf5TimeSeries (capsim/io/hdf5.hpp) and CsvTimeSeries (here). The coupler feeds every back
// end the same rows and never sees a file format (after MFEM's DataCollection).
//
// Contract shared by the back ends:
//  - columns are fixed at construction: names non-empty, unique, without , " / or line breaks;
//  - append(row) takes exactly one value per column and only buffers it;
//  - flush() writes every buffered row; a process killed after flush() returns leaves a file that holds
//    every row up to that flush (rows of a flush cut short by the kill may be missing);
//  - close() flushes and closes (errors throw); the destructor does the same but cannot throw, so it
//    reports a failure on stderr;
//  - restart: with keep_rows_up_to = t an existing file keeps its rows whose first column (the step or the
//    time, increasing) is <= t and the writer appends after them; the file must have the same columns.

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace capsim::io {

class TimeSeriesWriter {
public:
    virtual ~TimeSeriesWriter() = default;
    virtual const std::vector<std::string>& columns() const = 0;
    virtual void append(std::span<const double> row) = 0;
    virtual void flush() = 0;
    virtual void close() = 0;
};

/// A time series read back from a file: one vector per column, all of the same length.
struct TimeSeriesTable {
    std::vector<std::string> columns;
    std::vector<std::vector<double>> values; // values[c][r]: column c, row r

    std::size_t row_count() const { return values.empty() ? 0 : values.front().size(); }
    /// The column called `name`; throws capsim::Error with the closest name and the columns present.
    std::span<const double> column(const std::string& name) const;
    bool has_column(const std::string& name) const;
    /// The column called `name`, or an empty span where the table has none (a column added in a later
    /// version, read from an older file).
    std::span<const double> optional_column(const std::string& name) const;
    /// The row r, one value per column.
    std::vector<double> row(std::size_t r) const;
};

/// Checks a column list (see the contract above); `where` names the file in the error.
void verify_columns(std::span<const std::string> columns, const std::string& where);

/// The CSV twin of the diagnostics: the `comments`, each a line of its own starting with "# " (e.g. the
/// columns' units), a header line with the column names, then one line per row with every value printed as
/// %.17g (so it reads back bit for bit). flush() hands the buffered lines to the operating system in one
/// write(2); no fsync.
class CsvTimeSeries final : public TimeSeriesWriter {
public:
    CsvTimeSeries(const std::string& path, std::vector<std::string> columns,
                  std::optional<double> keep_rows_up_to = std::nullopt,
                  std::vector<std::string> comments = {});
    ~CsvTimeSeries() override;
    CsvTimeSeries(const CsvTimeSeries&) = delete;
    CsvTimeSeries& operator=(const CsvTimeSeries&) = delete;

    const std::vector<std::string>& columns() const override { return columns_; }
    void append(std::span<const double> row) override;
    void flush() override;
    void close() override;

private:
    std::string path_;
    std::vector<std::string> columns_;
    std::string pending_;
    int fd_ = -1;
};

/// Reads a CSV time series; comment lines ('#' first) before the header are skipped. A last line without its
/// line break (cut short by a killed writer) is dropped; any other malformed line throws capsim::Error
/// naming the path and the line number.
TimeSeriesTable read_csv_time_series(const std::string& path);

} // namespace capsim::io
