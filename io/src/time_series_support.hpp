#pragma once
// Pieces shared by the time-series back ends.

#include "capsim/io/time_series.hpp"

#include <optional>
#include <string>
#include <string_view>

namespace capsim::io::detail {

/// Throws unless `row` has one value per column of `columns`; `kind` ("CSV", "HDF5") and `path` name the
/// file in the error (the message is only built on failure: this runs for every row).
void verify_row(std::span<const double> row, std::span<const std::string> columns, std::string_view kind,
                const std::string& path);

/// The rows of `table` to keep on a restart: those before the first row whose first column exceeds
/// `up_to`. Throws unless the table has exactly `columns` (the file was written by the same run).
TimeSeriesTable kept_rows(TimeSeriesTable table, std::span<const std::string> columns, double up_to,
                          const std::string& where);

} // namespace capsim::io::detail
