#include "atomic_file.hpp"
#include "hdf5_support.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/names.hpp"
#include "capsim/io/hdf5.hpp"

#include <cmath>

namespace capsim::io {

using detail::check_status;
using detail::Hid;
using detail::owned;
using detail::QuietHdf5;

struct Hdf5Reader::Impl {
    Hid file;
};

namespace {

herr_t collect_link(hid_t /*group*/, const char* name, const H5L_info_t* /*info*/, void* data) {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
}

herr_t collect_attribute(hid_t /*object*/, const char* name, const H5A_info_t* /*info*/, void* data) {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
}

std::string parent_of(const std::string& object) {
    const auto slash = object.find_last_of('/');
    return slash == std::string::npos || slash == 0 ? "/" : object.substr(0, slash);
}

std::string leaf_of(const std::string& object) {
    const auto slash = object.find_last_of('/');
    return slash == std::string::npos ? object : object.substr(slash + 1);
}

/// The value of a scalar (one-element) attribute as a double, or nothing for a non-numeric one.
std::optional<double> number_value(hid_t attribute) {
    const Hid type = owned(H5Aget_type(attribute), H5Tclose, "get an attribute's type");
    const H5T_class_t type_class = H5Tget_class(type.get());
    const Hid space = owned(H5Aget_space(attribute), H5Sclose, "get an attribute's dataspace");
    if ((type_class != H5T_FLOAT && type_class != H5T_INTEGER) ||
        H5Sget_simple_extent_npoints(space.get()) != 1) {
        return std::nullopt;
    }
    double value = 0.0;
    check_status(H5Aread(attribute, H5T_NATIVE_DOUBLE, &value), "read a number attribute");
    return value;
}

/// The value of a scalar string attribute (variable or fixed length), or nothing for another kind.
std::optional<std::string> string_value(hid_t attribute) {
    const Hid type = owned(H5Aget_type(attribute), H5Tclose, "get an attribute's type");
    const Hid space = owned(H5Aget_space(attribute), H5Sclose, "get an attribute's dataspace");
    if (H5Tget_class(type.get()) != H5T_STRING || H5Sget_simple_extent_npoints(space.get()) != 1) {
        return std::nullopt;
    }
    if (H5Tis_variable_str(type.get()) > 0) {
        char* text = nullptr;
        check_status(H5Aread(attribute, type.get(), &text), "read a string attribute");
        std::string value = text != nullptr ? text : "";
        H5free_memory(text);
        return value;
    }
    std::string value(H5Tget_size(type.get()), '\0');
    check_status(H5Aread(attribute, type.get(), value.data()), "read a string attribute");
    value.resize(value.find('\0') == std::string::npos ? value.size() : value.find('\0'));
    return value;
}

} // namespace

Hdf5Reader::Hdf5Reader(const std::string& path)
    : path_(path)
    , impl_(std::make_unique<Impl>()) {
    detail::verify_file_exists(path_, "HDF5 file");
    QuietHdf5 quiet;
    hid_t file = H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0) {
        // A file whose SWMR writer was killed is still marked as open for writing; HDF5 lets a SWMR reader
        // in, and SWMR's ordered writes make what it finds consistent.
        file = H5Fopen(path_.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, H5P_DEFAULT);
    }
    impl_->file = owned(file, H5Fclose, "open '" + path_ + "' for reading");
}

Hdf5Reader::~Hdf5Reader() = default;

std::vector<std::string> Hdf5Reader::members(const std::string& group) const {
    QuietHdf5 quiet;
    CAPSIM_VERIFY(contains(group), "HDF5 file '" << path_ << "' has no group '" << group << "'");
    const Hid handle = owned(H5Gopen2(impl_->file.get(), group.c_str(), H5P_DEFAULT), H5Gclose,
                             "open the group '" + group + "' of '" + path_ + "'");
    const Hid gcpl = owned(H5Gget_create_plist(handle.get()), H5Pclose, "get a group's creation properties");
    unsigned order_flags = 0;
    check_status(H5Pget_link_creation_order(gcpl.get(), &order_flags), "get a group's creation-order flags");
    const H5_index_t index = (order_flags & H5P_CRT_ORDER_INDEXED) != 0 ? H5_INDEX_CRT_ORDER : H5_INDEX_NAME;
    std::vector<std::string> names;
    check_status(H5Literate(handle.get(), index, H5_ITER_INC, nullptr, collect_link, &names),
                 "list the group '" + group + "' of '" + path_ + "'");
    return names;
}

bool Hdf5Reader::contains(const std::string& object) const {
    QuietHdf5 quiet;
    // H5Lexists needs every parent to exist, so walk the path one link at a time.
    std::string prefix;
    std::size_t start = object.starts_with('/') ? 1 : 0;
    while (start < object.size()) {
        const std::size_t slash = object.find('/', start);
        const std::size_t end = slash == std::string::npos ? object.size() : slash;
        prefix.push_back('/');
        prefix.append(object, start, end - start);
        if (H5Lexists(impl_->file.get(), prefix.c_str(), H5P_DEFAULT) <= 0) {
            return false;
        }
        start = end + 1;
    }
    return true;
}

bool Hdf5Reader::is_dataset(const std::string& object) const {
    if (!contains(object)) {
        return false;
    }
    QuietHdf5 quiet;
    const Hid handle = owned(H5Oopen(impl_->file.get(), object.c_str(), H5P_DEFAULT), H5Oclose,
                             "open '" + object + "' of '" + path_ + "'");
    return H5Iget_type(handle.get()) == H5I_DATASET;
}

namespace {

/// Opens a dataset, or throws naming the path, the closest member and the members present.
Hid open_dataset(const Hdf5Reader& reader, hid_t file, const std::string& dataset) {
    if (!reader.contains(dataset)) {
        const std::string parent = parent_of(dataset);
        std::vector<std::string> present =
            reader.contains(parent) ? reader.members(parent) : std::vector<std::string>{};
        fail(unknown_name_message("dataset", leaf_of(dataset), present) + " (in the group '" + parent +
             "' of the HDF5 file '" + reader.path() + "')");
    }
    return owned(H5Dopen2(file, dataset.c_str(), H5P_DEFAULT), H5Dclose,
                 "open the dataset '" + dataset + "' of '" + reader.path() + "'");
}

std::vector<hsize_t> dims_of(hid_t dataset) {
    const Hid space = owned(H5Dget_space(dataset), H5Sclose, "get a dataset's dataspace");
    const int rank = H5Sget_simple_extent_ndims(space.get());
    std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
    check_status(H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr), "get a dataset's shape");
    return dims;
}

H5T_class_t class_of(hid_t dataset) {
    const Hid type = owned(H5Dget_type(dataset), H5Tclose, "get a dataset's type");
    return H5Tget_class(type.get());
}

std::size_t product(const std::vector<hsize_t>& dims) {
    std::size_t count = 1;
    for (const hsize_t d : dims) {
        count *= static_cast<std::size_t>(d);
    }
    return count;
}

} // namespace

std::vector<std::size_t> Hdf5Reader::shape(const std::string& dataset) const {
    QuietHdf5 quiet;
    const Hid handle = open_dataset(*this, impl_->file.get(), dataset);
    const auto dims = dims_of(handle.get());
    return {dims.begin(), dims.end()};
}

Hdf5Array Hdf5Reader::read(const std::string& dataset) const {
    QuietHdf5 quiet;
    const Hid handle = open_dataset(*this, impl_->file.get(), dataset);
    const H5T_class_t type_class = class_of(handle.get());
    CAPSIM_VERIFY(type_class == H5T_FLOAT || type_class == H5T_INTEGER,
                  "dataset '" << dataset << "' of '" << path_ << "' is not numeric");
    const auto dims = dims_of(handle.get());
    Hdf5Array array{{dims.begin(), dims.end()}, std::vector<double>(product(dims))};
    if (!array.values.empty()) {
        check_status(
            H5Dread(handle.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, array.values.data()),
            "read the dataset '" + dataset + "' of '" + path_ + "'");
    }
    return array;
}

std::vector<double> Hdf5Reader::read_row(const std::string& dataset, std::size_t row) const {
    QuietHdf5 quiet;
    const Hid handle = open_dataset(*this, impl_->file.get(), dataset);
    const auto dims = dims_of(handle.get());
    CAPSIM_VERIFY(!dims.empty() && row < dims[0], "row " << row << " of the dataset '" << dataset << "' of '"
                                                         << path_ << "', which has "
                                                         << (dims.empty() ? 0 : dims[0]) << " rows");
    std::vector<hsize_t> start(dims.size(), 0);
    std::vector<hsize_t> count = dims;
    start[0] = row;
    count[0] = 1;
    const Hid file_space = owned(H5Dget_space(handle.get()), H5Sclose, "get a dataset's dataspace");
    check_status(
        H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
        "select a row");
    const Hid memory_space = owned(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                                   H5Sclose, "make a row's dataspace");
    std::vector<double> values(product(count));
    if (!values.empty()) {
        check_status(H5Dread(handle.get(), H5T_NATIVE_DOUBLE, memory_space.get(), file_space.get(),
                             H5P_DEFAULT, values.data()),
                     "read row " + std::to_string(row) + " of '" + dataset + "' of '" + path_ + "'");
    }
    return values;
}

bool Hdf5Reader::holds_integers(const std::string& dataset) const {
    QuietHdf5 quiet;
    const Hid handle = open_dataset(*this, impl_->file.get(), dataset);
    return class_of(handle.get()) == H5T_INTEGER;
}

std::vector<std::int32_t> Hdf5Reader::read_int32(const std::string& dataset) const {
    QuietHdf5 quiet;
    const Hid handle = open_dataset(*this, impl_->file.get(), dataset);
    CAPSIM_VERIFY(class_of(handle.get()) == H5T_INTEGER,
                  "dataset '" << dataset << "' of '" << path_ << "' does not hold integers");
    std::vector<std::int32_t> values(product(dims_of(handle.get())));
    if (!values.empty()) {
        check_status(H5Dread(handle.get(), H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
                     "read the dataset '" + dataset + "' of '" + path_ + "'");
    }
    return values;
}

namespace {

/// Calls `visit(name, attribute)` for every attribute of `object`.
template <class Visit>
void for_each_attribute(hid_t file, const std::string& object, const std::string& path, Visit visit) {
    const Hid target = owned(H5Oopen(file, object.c_str(), H5P_DEFAULT), H5Oclose,
                             "open '" + object + "' of '" + path + "'");
    std::vector<std::string> names;
    check_status(H5Aiterate2(target.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_attribute, &names),
                 "list the attributes of '" + object + "' of '" + path + "'");
    for (const auto& name : names) {
        const Hid attribute =
            owned(H5Aopen(target.get(), name.c_str(), H5P_DEFAULT), H5Aclose,
                  "open the attribute '" + name + "' of '" + object + "' of '" + path + "'");
        visit(name, attribute.get());
    }
}

} // namespace

std::map<std::string, double> Hdf5Reader::number_attributes(const std::string& object) const {
    QuietHdf5 quiet;
    std::map<std::string, double> out;
    for_each_attribute(impl_->file.get(), object, path_, [&](const std::string& name, hid_t attribute) {
        if (const auto value = number_value(attribute)) {
            out[name] = *value;
        }
    });
    return out;
}

std::map<std::string, std::string> Hdf5Reader::string_attributes(const std::string& object) const {
    QuietHdf5 quiet;
    std::map<std::string, std::string> out;
    for_each_attribute(impl_->file.get(), object, path_, [&](const std::string& name, hid_t attribute) {
        if (auto value = string_value(attribute)) {
            out[name] = std::move(*value);
        }
    });
    return out;
}

namespace {

template <class Map>
const typename Map::mapped_type& lookup(const Map& map, const std::string& key, const std::string& what,
                                        const std::string& where) {
    const auto found = map.find(key);
    if (found == map.end()) {
        std::vector<std::string> keys;
        for (const auto& entry : map) {
            keys.push_back(entry.first);
        }
        fail(unknown_name_message(what, key, keys) + " (" + where + ")");
    }
    return found->second;
}

} // namespace

double Hdf5Reader::number_attribute(const std::string& key, const std::string& object) const {
    return lookup(number_attributes(object), key, "number attribute",
                  "of '" + object + "' in the HDF5 file '" + path_ + "'");
}

std::string Hdf5Reader::string_attribute(const std::string& key, const std::string& object) const {
    return lookup(string_attributes(object), key, "string attribute",
                  "of '" + object + "' in the HDF5 file '" + path_ + "'");
}

TimeSeriesTable read_hdf5_time_series(const std::string& path) {
    const Hdf5Reader reader(path);
    TimeSeriesTable table;
    for (const auto& name : reader.members("/")) {
        if (reader.is_dataset("/" + name) && reader.shape("/" + name).size() == 1) {
            table.columns.push_back(name);
            table.values.push_back(reader.read("/" + name).values);
        }
    }
    CAPSIM_VERIFY(!table.columns.empty(),
                  "HDF5 file '" << path << "' holds no 1-D datasets (time-series columns)");
    // The first column is written last in each flush, so its length counts the complete rows; trailing NaN
    // there are rows a killed writer extended but never filled.
    std::size_t rows = table.values.front().size();
    for (const auto& column : table.values) {
        rows = std::min(rows, column.size());
    }
    while (rows > 0 && std::isnan(table.values.front()[rows - 1])) {
        --rows;
    }
    for (auto& column : table.values) {
        column.resize(rows);
    }
    return table;
}

} // namespace capsim::io
