// The public HDF5 writers: thin forwards to detail::SwmrFile, which holds every HDF5 call.

#include "swmr_file.hpp"
#include "time_series_support.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/names.hpp"
#include "capsim/io/hdf5.hpp"

#include <filesystem>
#include <iostream>

namespace capsim::io {

Hdf5TimeSeries::Hdf5TimeSeries(const std::string& path, std::vector<std::string> columns,
                               std::optional<double> keep_rows_up_to)
    : path_(path)
    , columns_(std::move(columns)) {
    const std::string where = "HDF5 time series '" + path_ + "'";
    verify_columns(columns_, where);
    const bool resume = keep_rows_up_to && std::filesystem::exists(path_);
    TimeSeriesTable kept;
    std::map<std::string, double> numbers;
    std::map<std::string, std::string> strings;
    if (resume) {
        kept = detail::kept_rows(read_hdf5_time_series(path_), columns_, *keep_rows_up_to, where);
        const Hdf5Reader old(path_);
        numbers = old.number_attributes();
        strings = old.string_attributes();
    }
    using Existing = detail::SwmrFile::Existing;
    file_ = std::make_unique<detail::SwmrFile>(path_,
                                               resume ? Existing::keep_until_first_flush : Existing::remove);
    try {
        for (const auto& column : columns_) {
            file_->create_extendable(column, {});
        }
        for (const auto& [key, value] : numbers) {
            file_->set_attribute("/", key, value);
        }
        for (const auto& [key, value] : strings) {
            file_->set_attribute("/", key, value);
        }
        for (std::size_t r = 0; r < kept.row_count(); ++r) {
            append(kept.row(r));
        }
    } catch (...) {
        file_->abandon(); // no half-made file replaces the old one
        throw;
    }
}

Hdf5TimeSeries::~Hdf5TimeSeries() = default;

void Hdf5TimeSeries::set_attribute(const std::string& key, double value) {
    file_->set_attribute("/", key, value);
}

void Hdf5TimeSeries::set_attribute(const std::string& key, const std::string& value) {
    file_->set_attribute("/", key, value);
}

void Hdf5TimeSeries::append(std::span<const double> row) {
    detail::verify_row(row, columns_, "HDF5", path_);
    for (std::size_t c = 0; c < row.size(); ++c) {
        file_->append(c, row.subspan(c, 1));
    }
}

void Hdf5TimeSeries::flush() {
    file_->flush();
}

void Hdf5TimeSeries::close() {
    file_->close();
}

bool hdf5_thread_safe() {
    hbool_t safe = 0;
    return H5is_library_threadsafe(&safe) >= 0 && safe > 0;
}

Hdf5Recorder::Hdf5Recorder(const std::string& path)
    : path_(path)
    , file_(std::make_unique<detail::SwmrFile>(path, detail::SwmrFile::Existing::remove)) {}

Hdf5Recorder::~Hdf5Recorder() = default;

void Hdf5Recorder::create_group(const std::string& group) {
    file_->create_group(group);
}

void Hdf5Recorder::write_array(const std::string& dataset, std::span<const std::size_t> shape,
                               std::span<const double> values) {
    file_->write_array(dataset, shape, values.data(), values.size(), H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE);
}

void Hdf5Recorder::write_array(const std::string& dataset, std::span<const std::size_t> shape,
                               std::span<const std::int32_t> values) {
    file_->write_array(dataset, shape, values.data(), values.size(), H5T_NATIVE_INT32, H5T_STD_I32LE);
}

void Hdf5Recorder::set_attribute(const std::string& object, const std::string& key, double value) {
    file_->set_attribute(object, key, value);
}

void Hdf5Recorder::set_attribute(const std::string& object, const std::string& key,
                                 const std::string& value) {
    file_->set_attribute(object, key, value);
}

void Hdf5Recorder::create_extendable(const std::string& dataset, std::vector<std::size_t> row_shape) {
    CAPSIM_VERIFY(!extendable_.contains(dataset),
                  "the extendable dataset '" << dataset << "' of '" << path_ << "' exists already");
    extendable_[dataset] = file_->create_extendable(dataset, std::move(row_shape));
}

void Hdf5Recorder::append(const std::string& dataset, std::span<const double> row) {
    const auto found = extendable_.find(dataset);
    if (found == extendable_.end()) {
        std::vector<std::string> names;
        for (const auto& entry : extendable_) {
            names.push_back(entry.first);
        }
        fail(unknown_name_message("extendable dataset", dataset, names) + " (in the HDF5 file '" + path_ +
             "')");
    }
    file_->append(found->second, row);
}

void Hdf5Recorder::flush() {
    file_->flush();
}

void Hdf5Recorder::close() {
    file_->close();
}

} // namespace capsim::io
