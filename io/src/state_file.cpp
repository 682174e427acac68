#include "capsim/io/state_file.hpp"

#include "atomic_file.hpp"
#include "hdf5_support.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/fingerprint.hpp"
#include "capsim/io/hdf5.hpp"

#include <bit>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <iostream>
#include <unistd.h>

namespace capsim::io {

using detail::check_status;
using detail::Hid;
using detail::owned;
using detail::QuietHdf5;

namespace {

/// fsync(2) of a file or a folder: what a rename commits must be on the disk before the rename is.
void sync_path(const std::string& path, bool folder) {
    const int fd = ::open(path.c_str(), (folder ? O_RDONLY | O_DIRECTORY : O_RDONLY) | O_CLOEXEC);
    const int open_error = errno;
    CAPSIM_VERIFY(fd >= 0, "cannot open '" << path << "' to sync it: " << std::strerror(open_error));
    const bool synced = ::fsync(fd) == 0;
    const int sync_error = errno;
    ::close(fd);
    CAPSIM_VERIFY(synced, "cannot sync '" << path << "' to the disk: " << std::strerror(sync_error));
}

// The checksum of a dataset is FNV-1a of its values' bytes in memory, which are the bytes the file stores
// (float64 and int64, little-endian) on the hosts capsim builds for.
static_assert(std::endian::native == std::endian::little, "the checksums hash little-endian values");

constexpr const char* checksum_key = "fnv1a";

std::string checksum_of(const void* data, std::size_t bytes) {
    return Fingerprint().add(std::span(static_cast<const std::byte*>(data), bytes)).hex();
}

/// Writes the string attribute `key` = `value` of the object `owner` (the file, or a dataset).
void write_string_attribute(hid_t owner, const std::string& key, const std::string& value,
                            const std::string& what) {
    const Hid type = owned(H5Tcopy(H5T_C_S1), H5Tclose, "make a string type");
    check_status(H5Tset_size(type.get(), H5T_VARIABLE), "make a variable-length string type");
    check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), "make a UTF-8 string type");
    const Hid space = owned(H5Screate(H5S_SCALAR), H5Sclose, "make a scalar dataspace");
    const Hid attribute =
        owned(H5Acreate2(owner, key.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
              "create " + what);
    const char* text = value.c_str();
    check_status(H5Awrite(attribute.get(), type.get(), &text), "write " + what);
}

std::string parent_folder(const std::string& path) {
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    return parent.empty() ? "." : parent.string();
}

} // namespace

// ---- writing --------------------------------------------------------------------------------------------

struct StateFileWriter::Impl {
    std::string path;
    std::string building;
    Hid file;
    bool committed = false;

    void write(std::string_view name, hid_t file_type, hid_t memory_type, const void* data, std::size_t count,
               bool scalar) {
        QuietHdf5 quiet;
        const std::string key(name);
        const hsize_t dims[] = {count};
        const Hid space = scalar ? owned(H5Screate(H5S_SCALAR), H5Sclose, "make a scalar dataspace")
                                 : owned(H5Screate_simple(1, dims, nullptr), H5Sclose,
                                         "make the dataspace of '" + key + "'");
        const Hid lcpl = owned(H5Pcreate(H5P_LINK_CREATE), H5Pclose, "make a link-creation property list");
        check_status(H5Pset_create_intermediate_group(lcpl.get(), 1), "ask for parent groups");
        const Hid dataset = owned(
            H5Dcreate2(file.get(), key.c_str(), file_type, space.get(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT),
            H5Dclose, "create '" + key + "' in the checkpoint '" + building + "'");
        if (count > 0) {
            check_status(H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
                         "write '" + key + "' to the checkpoint '" + building + "'");
        }
        write_string_attribute(dataset.get(), checksum_key, checksum_of(data, count * 8),
                               "the checksum of '" + key + "' in the checkpoint '" + building + "'");
    }
};

StateFileWriter::StateFileWriter(std::string path)
    : impl_(std::make_unique<Impl>()) {
    impl_->path = std::move(path);
    impl_->building = detail::temporary_path(impl_->path);
    QuietHdf5 quiet;
    impl_->file = owned(H5Fcreate(impl_->building.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
                        "create the checkpoint '" + impl_->building + "'");
}

StateFileWriter::~StateFileWriter() {
    if (!impl_->committed) { // abandoned: a torn file must never look like a checkpoint
        impl_->file.reset();
        std::error_code ignored;
        std::filesystem::remove(impl_->building, ignored);
    }
}

void StateFileWriter::label(const std::string& key, const std::string& value) {
    QuietHdf5 quiet;
    write_string_attribute(impl_->file.get(), key, value,
                           "the label '" + key + "' of the checkpoint '" + impl_->building + "'");
}

void StateFileWriter::array(std::string_view name, std::span<double> values) {
    impl_->write(name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, values.data(), values.size(), false);
}

void StateFileWriter::vector(std::string_view name, std::vector<double>& values) {
    array(name, std::span<double>(values));
}

void StateFileWriter::integer(std::string_view name, std::int64_t& value) {
    impl_->write(name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value, 1, true);
}

void StateFileWriter::number(std::string_view name, double& value) {
    impl_->write(name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value, 1, true);
}

void StateFileWriter::commit() {
    CAPSIM_VERIFY(!impl_->committed, "the checkpoint '" << impl_->path << "' is committed already");
    {
        QuietHdf5 quiet;
        CAPSIM_VERIFY(impl_->file.reset(), "HDF5 could not close the checkpoint '"
                                               << impl_->building << "': " << detail::hdf5_error_text());
    }
    sync_path(impl_->building, false);
    detail::rename_file(impl_->building, impl_->path);
    sync_path(parent_folder(impl_->path), true);
    impl_->committed = true;
}

// ---- reading --------------------------------------------------------------------------------------------

struct StateFileReader::Impl {
    explicit Impl(std::string path_)
        : path(std::move(path_))
        , reader(path) {} // names a missing or unreadable file

    std::string path;
    Hdf5Reader reader; // for contains() and the labels: the file opened once, not once per array
    Hid file;
    std::map<std::string, std::string> labels;

    /// The dataset `name` and its number of values; refuses a missing one naming the file.
    std::pair<Hid, hssize_t> open(std::string_view name) const {
        const std::string key(name);
        CAPSIM_VERIFY(reader.contains(key), "the checkpoint '" << path << "' has no '" << key
                                                               << "': it was written by another "
                                                               << "kind of solver or setup");
        QuietHdf5 quiet;
        Hid dataset = owned(H5Dopen2(file.get(), key.c_str(), H5P_DEFAULT), H5Dclose,
                            "open '" + key + "' in the checkpoint '" + path + "'");
        const Hid space = owned(H5Dget_space(dataset.get()), H5Sclose, "get the dataspace of '" + key + "'");
        const hssize_t count = H5Sget_simple_extent_npoints(space.get());
        return {std::move(dataset), count};
    }

    /// Reads `count` values of 8 bytes and refuses them, naming the dataset and both checksums, when they
    /// are not the values that were written (a flipped bit, a dataset rewritten without its checksum).
    void read(const Hid& dataset, hid_t memory_type, void* data, std::size_t count,
              std::string_view name) const {
        const std::string key(name);
        const auto stored = reader.string_attributes(key);
        const auto checksum = stored.find(checksum_key);
        CAPSIM_VERIFY(checksum != stored.end(), "the checkpoint '" << path << "' has no checksum of '" << key
                                                                   << "' (attribute " << checksum_key
                                                                   << "): it is damaged or was written "
                                                                      "by a build that wrote none");
        QuietHdf5 quiet;
        if (count > 0) {
            check_status(H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
                         "read '" + key + "' from the checkpoint '" + path + "'");
        }
        const std::string found = checksum_of(data, count * 8);
        CAPSIM_VERIFY(found == checksum->second,
                      "the dataset '" << key << "' of the checkpoint '" << path << "' has the checksum "
                                      << found << ", but was written with " << checksum->second
                                      << ": the file is damaged");
    }
};

StateFileReader::StateFileReader(std::string path)
    : impl_(std::make_unique<Impl>(std::move(path))) {
    impl_->labels = impl_->reader.string_attributes("/");
    QuietHdf5 quiet;
    impl_->file = owned(H5Fopen(impl_->path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose,
                        "open the checkpoint '" + impl_->path + "'");
}

StateFileReader::~StateFileReader() = default;

const std::string& StateFileReader::path() const {
    return impl_->path;
}

const std::map<std::string, std::string>& StateFileReader::labels() const {
    return impl_->labels;
}

const std::string& StateFileReader::label(const std::string& key) const {
    const auto it = impl_->labels.find(key);
    CAPSIM_VERIFY(it != impl_->labels.end(), "the checkpoint '" << impl_->path << "' has no label '" << key
                                                                << "': it is not a capsim checkpoint");
    return it->second;
}

void StateFileReader::array(std::string_view name, std::span<double> values) {
    const auto [dataset, count] = impl_->open(name);
    CAPSIM_VERIFY(count == static_cast<hssize_t>(values.size()),
                  "the checkpoint '" << impl_->path << "' holds " << count << " values of '" << name
                                     << "'; this solver needs " << values.size());
    impl_->read(dataset, H5T_NATIVE_DOUBLE, values.data(), values.size(), name);
}

void StateFileReader::vector(std::string_view name, std::vector<double>& values) {
    const auto [dataset, count] = impl_->open(name);
    values.assign(static_cast<std::size_t>(count), 0.0);
    impl_->read(dataset, H5T_NATIVE_DOUBLE, values.data(), values.size(), name);
}

void StateFileReader::integer(std::string_view name, std::int64_t& value) {
    const auto [dataset, count] = impl_->open(name);
    CAPSIM_VERIFY(count == 1, "the checkpoint '" << impl_->path << "' holds " << count << " values of '"
                                                 << name << "'; one integer expected");
    impl_->read(dataset, H5T_NATIVE_INT64, &value, 1, name);
}

void StateFileReader::number(std::string_view name, double& value) {
    array(name, std::span<double>(&value, 1));
}

// ---- folders --------------------------------------------------------------------------------------------

void commit_folder(const std::string& from, const std::string& to) {
    CAPSIM_VERIFY(!std::filesystem::exists(to),
                  "cannot commit the checkpoint '" << from << "' as '" << to << "': that exists already");
    for (const auto& entry : std::filesystem::directory_iterator(from)) {
        if (entry.is_regular_file()) {
            sync_path(entry.path().string(), false);
        }
    }
    sync_path(from, true);
    detail::rename_file(from, to);
    sync_path(parent_folder(to), true);
}

} // namespace capsim::io
