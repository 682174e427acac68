#include "capsim/io/time_series.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/names.hpp"

#include <algorithm>
#include <set>

namespace capsim::io {

std::span<const double> TimeSeriesTable::column(const std::string& name) const {
    const auto found = std::find(columns.begin(), columns.end(), name);
    if (found == columns.end()) {
        fail(unknown_name_message("time-series column", name, columns));
    }
    return values[static_cast<std::size_t>(found - columns.begin())];
}

bool TimeSeriesTable::has_column(const std::string& name) const {
    return std::find(columns.begin(), columns.end(), name) != columns.end();
}

std::span<const double> TimeSeriesTable::optional_column(const std::string& name) const {
    return has_column(name) ? column(name) : std::span<const double>{};
}

std::vector<double> TimeSeriesTable::row(std::size_t r) const {
    CAPSIM_VERIFY(r < row_count(),
                  "row " << r << " requested from a time series of " << row_count() << " rows");
    std::vector<double> out;
    out.reserve(values.size());
    for (const auto& column_values : values) {
        out.push_back(column_values[r]);
    }
    return out;
}

void verify_columns(std::span<const std::string> columns, const std::string& where) {
    CAPSIM_VERIFY(!columns.empty(), where << " needs at least one column");
    std::set<std::string> seen;
    for (std::size_t c = 0; c < columns.size(); ++c) {
        const std::string& name = columns[c];
        CAPSIM_VERIFY(!name.empty(), "column " << c << " of " << where << " has no name");
        CAPSIM_VERIFY(name.find_first_of(",\"/\n\r") == std::string::npos && name != ".",
                      "column name '" << name << "' of " << where
                                      << " holds one of , \" / or a line break (or is '.')");
        CAPSIM_VERIFY(seen.insert(name).second, where << " has two columns named '" << name << "'");
    }
}

} // namespace capsim::io

namespace capsim::io::detail {

void verify_row(std::span<const double> row, std::span<const std::string> columns, std::string_view kind,
                const std::string& path) {
    CAPSIM_VERIFY(row.size() == columns.size(), "a row of " << row.size() << " values appended to the "
                                                            << kind << " time series '" << path
                                                            << "', which has " << columns.size()
                                                            << " columns (" << join_names(columns) << ")");
}

TimeSeriesTable kept_rows(TimeSeriesTable table, std::span<const std::string> columns, double up_to,
                          const std::string& where) {
    CAPSIM_VERIFY(std::equal(table.columns.begin(), table.columns.end(), columns.begin(), columns.end()),
                  "cannot resume " << where << ": it has the columns (" << join_names(table.columns)
                                   << "), the writer has (" << join_names(columns) << ")");
    const auto& first = table.values.front();
    const auto end = std::find_if(first.begin(), first.end(), [&](double v) { return !(v <= up_to); });
    const auto keep = static_cast<std::size_t>(end - first.begin());
    for (auto& column_values : table.values) {
        column_values.resize(keep);
    }
    return table;
}

} // namespace capsim::io::detail
