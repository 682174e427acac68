#include "atomic_file.hpp"
#include "time_series_support.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/names.hpp"
#include "capsim/io/time_series.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <iostream>
#include <unistd.h>

namespace capsim::io {

namespace {

std::string header_line(std::span<const std::string> columns) {
    return join_names(columns, ",") + "\n";
}

void append_row_text(std::string& text, std::span<const double> row) {
    char number[32];
    for (std::size_t c = 0; c < row.size(); ++c) {
        std::snprintf(number, sizeof number, "%.17g", row[c]);
        if (c > 0) {
            text += ',';
        }
        text += number;
    }
    text += '\n';
}

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = line.find(',', start);
        parts.push_back(line.substr(start, comma - start));
        if (comma == std::string::npos) {
            return parts;
        }
        start = comma + 1;
    }
}

} // namespace

CsvTimeSeries::CsvTimeSeries(const std::string& path, std::vector<std::string> columns,
                             std::optional<double> keep_rows_up_to, std::vector<std::string> comments)
    : path_(path)
    , columns_(std::move(columns)) {
    verify_columns(columns_, "CSV time series '" + path_ + "'");
    // The file is first made complete (comments, header and any kept rows) under a temporary name and
    // renamed into place, so a restart that dies here leaves the previous file untouched.
    std::string initial;
    for (const std::string& comment : comments) {
        CAPSIM_VERIFY(comment.find('\n') == std::string::npos, "a comment of CSV time series '"
                                                                   << path_ << "' holds a line break: '"
                                                                   << comment << "'");
        initial += "# " + comment + "\n";
    }
    initial += header_line(columns_);
    if (keep_rows_up_to && std::filesystem::exists(path_)) {
        const TimeSeriesTable kept = detail::kept_rows(read_csv_time_series(path_), columns_,
                                                       *keep_rows_up_to, "CSV time series '" + path_ + "'");
        for (std::size_t r = 0; r < kept.row_count(); ++r) {
            append_row_text(initial, kept.row(r));
        }
    }
    detail::write_file_atomically(path_, initial);
    fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    const int error = errno;
    CAPSIM_VERIFY(fd_ >= 0,
                  "cannot open CSV time series '" << path_ << "' to append: " << std::strerror(error));
}

CsvTimeSeries::~CsvTimeSeries() {
    try {
        close();
    } catch (const std::exception& e) {
        std::cerr << "capsim: closing CSV time series '" << path_ << "' failed: " << e.what() << '\n';
    }
}

void CsvTimeSeries::append(std::span<const double> row) {
    CAPSIM_VERIFY(fd_ >= 0, "append to CSV time series '" << path_ << "' after close()");
    detail::verify_row(row, columns_, "CSV", path_);
    append_row_text(pending_, row);
}

void CsvTimeSeries::flush() {
    CAPSIM_VERIFY(fd_ >= 0, "flush of CSV time series '" << path_ << "' after close()");
    if (pending_.empty()) {
        return;
    }
    // Where the file's whole lines end now: a write cut short (a full disk) is cut back to its last whole
    // line, so that a reader finds whole rows or none (io.md, "CSV time series").
    const off_t start = ::lseek(fd_, 0, SEEK_END);
    const int seek_error = errno;
    CAPSIM_VERIFY(start >= 0,
                  "cannot find the end of CSV time series '" << path_ << "': " << std::strerror(seek_error));
    std::size_t done = 0;
    while (done < pending_.size()) {
        const ssize_t written = ::write(fd_, pending_.data() + done, pending_.size() - done);
        if (written < 0 && errno == EINTR) {
            continue;
        }
        if (written < 0) {
            const int error = errno;
            std::size_t kept = 0; // the whole lines written
            if (done > 0) {
                const std::size_t last = pending_.rfind('\n', done - 1);
                kept = last == std::string::npos ? 0 : last + 1;
            }
            const bool cut = ::ftruncate(fd_, start + static_cast<off_t>(kept)) == 0;
            pending_.erase(0, kept); // the rows not written stay for a later flush
            std::string text = "cannot write CSV time series '";
            text.append(path_).append("': ").append(std::strerror(error));
            fail(cut ? text : text.append(" (and cannot cut its last, partly written line)"));
        }
        done += static_cast<std::size_t>(written);
    }
    pending_.clear();
}

void CsvTimeSeries::close() {
    if (fd_ < 0) {
        return;
    }
    flush();
    const int result = ::close(fd_);
    const int error = errno;
    fd_ = -1;
    CAPSIM_VERIFY(result == 0, "cannot close CSV time series '" << path_ << "': " << std::strerror(error));
}

TimeSeriesTable read_csv_time_series(const std::string& path) {
    const std::string text = detail::read_file(path, "CSV time series");
    const std::string where = "CSV time series '" + path + "'";
    std::size_t header_start = 0;
    std::size_t line_number = 1;
    while (header_start < text.size() && text[header_start] == '#') { // comments before the header
        const std::size_t end = text.find('\n', header_start);
        CAPSIM_VERIFY(end != std::string::npos, where << " has no complete header line");
        header_start = end + 1;
        ++line_number;
    }
    const std::size_t header_end = text.find('\n', header_start);
    CAPSIM_VERIFY(header_end != std::string::npos, where << " has no complete header line");
    TimeSeriesTable table;
    table.columns = split(text.substr(header_start, header_end - header_start));
    verify_columns(table.columns, where);
    table.values.resize(table.columns.size());

    for (std::size_t start = header_end + 1; start < text.size(); ++line_number) {
        const std::size_t end = text.find('\n', start);
        if (end == std::string::npos) {
            break; // the unfinished last line of a writer killed mid-write
        }
        const std::vector<std::string> fields = split(text.substr(start, end - start));
        CAPSIM_VERIFY(fields.size() == table.columns.size(),
                      where << " line " << line_number + 1 << " has " << fields.size()
                            << " values; the header has " << table.columns.size() << " columns");
        for (std::size_t c = 0; c < fields.size(); ++c) {
            char* parsed_end = nullptr;
            const double value = std::strtod(fields[c].c_str(), &parsed_end);
            CAPSIM_VERIFY(!fields[c].empty() && *parsed_end == '\0',
                          where << " line " << line_number + 1 << " column '" << table.columns[c] << "': '"
                                << fields[c] << "' is not a number");
            table.values[c].push_back(value);
        }
        start = end + 1;
    }
    return table;
}

} // namespace capsim::io
