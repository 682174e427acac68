#include "swmr_file.hpp"

#include "atomic_file.hpp"

#include "capsim/core/error.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <iostream>
#include <limits>
#include <numeric>

namespace capsim::io::detail {

namespace {

// Chunks of about 8 KiB (at least one row): small enough that a flush after every few steps rewrites
// little of the last, partly filled chunk, large enough to keep the chunk index short.
constexpr std::size_t chunk_bytes = 8192;

std::string shape_text(std::span<const hsize_t> shape) {
    std::string text = "(";
    for (std::size_t i = 0; i < shape.size(); ++i) {
        text += (i > 0 ? ", " : "") + std::to_string(shape[i]);
    }
    return text + ")";
}

/// A link-creation property list that creates missing parent groups.
Hid parents_created() {
    Hid lcpl = owned(H5Pcreate(H5P_LINK_CREATE), H5Pclose, "make a link-creation property list");
    check_status(H5Pset_create_intermediate_group(lcpl.get(), 1), "ask for parent groups to be created");
    return lcpl;
}

/// A group- or file-creation property list whose group tracks and indexes the creation order of its
/// links, so readers list columns in the order they were made.
Hid creation_order_tracked(hid_t property_class) {
    Hid plist = owned(H5Pcreate(property_class), H5Pclose, "make a creation property list");
    check_status(H5Pset_link_creation_order(plist.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
                 "track the creation order of links");
    return plist;
}

} // namespace

SwmrFile::SwmrFile(std::string path, Existing existing)
    : path_(std::move(path))
    , building_path_(temporary_path(path_)) {
    if (existing == Existing::remove) {
        std::error_code error;
        std::filesystem::remove(path_, error);
        CAPSIM_VERIFY(!error, "cannot replace the HDF5 file '" << path_ << "': " << error.message());
    }
    QuietHdf5 quiet;
    const Hid fcpl = creation_order_tracked(H5P_FILE_CREATE);
    const Hid fapl = owned(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "make a file-access property list");
    // SWMR needs the newest file format.
    check_status(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST),
                 "select the latest file format");
    file_ = owned(H5Fcreate(building_path_.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), H5Fclose,
                  "create '" + building_path_ + "' (built there before it becomes '" + path_ + "')");
}

SwmrFile::~SwmrFile() {
    try {
        close();
    } catch (const std::exception& e) {
        std::cerr << "capsim: closing the HDF5 file '" << path_ << "' failed: " << e.what() << '\n';
    }
}

void SwmrFile::verify_open(const std::string& what) const {
    CAPSIM_VERIFY(file_.valid(), "cannot " << what << " in the HDF5 file " << where() << ": it is closed");
}

void SwmrFile::verify_setup_phase(const std::string& what) const {
    verify_open(what);
    CAPSIM_VERIFY(!swmr_, "cannot " << what << " in the HDF5 file " << where()
                                    << " after its first flush(): the file is in SWMR mode since then, which "
                                       "takes no new groups, datasets or attributes; create them before the "
                                       "first flush()");
}

void SwmrFile::create_group(const std::string& group) {
    verify_setup_phase("create the group '" + group + "'");
    QuietHdf5 quiet;
    const Hid lcpl = parents_created();
    const Hid gcpl = creation_order_tracked(H5P_GROUP_CREATE);
    owned(H5Gcreate2(file_.get(), group.c_str(), lcpl.get(), gcpl.get(), H5P_DEFAULT), H5Gclose,
          "create the group '" + group + "' in " + where());
}

void SwmrFile::write_array(const std::string& dataset, std::span<const std::size_t> shape, const void* values,
                           std::size_t count, hid_t memory_type, hid_t file_type) {
    verify_setup_phase("write the array '" + dataset + "'");
    const std::vector<hsize_t> dims(shape.begin(), shape.end());
    const std::size_t expected =
        std::accumulate(shape.begin(), shape.end(), std::size_t{1}, std::multiplies<>());
    CAPSIM_VERIFY(count == expected, "array '" << dataset << "' for " << where() << " has " << count
                                               << " values; its shape " << shape_text(dims) << " holds "
                                               << expected);
    QuietHdf5 quiet;
    const Hid space = dims.empty()
                          ? owned(H5Screate(H5S_SCALAR), H5Sclose, "make a scalar dataspace")
                          : owned(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                                  H5Sclose, "make the dataspace of '" + dataset + "'");
    const Hid lcpl = parents_created();
    const Hid data = owned(H5Dcreate2(file_.get(), dataset.c_str(), file_type, space.get(), lcpl.get(),
                                      H5P_DEFAULT, H5P_DEFAULT),
                           H5Dclose, "create the dataset '" + dataset + "' in " + where());
    if (count > 0) {
        check_status(H5Dwrite(data.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values),
                     "write the dataset '" + dataset + "' in " + where());
    }
}

namespace {

/// Opens `object` and creates its attribute `key` (replacing an old one) of `type`, scalar.
Hid fresh_attribute(hid_t file, const std::string& object, const std::string& key, hid_t type,
                    const std::string& where) {
    const Hid target = owned(H5Oopen(file, object.c_str(), H5P_DEFAULT), H5Oclose,
                             "open '" + object + "' in " + where + " to set its attribute '" + key + "'");
    if (check_status(H5Aexists(target.get(), key.c_str()), "look up the attribute '" + key + "'") > 0) {
        check_status(H5Adelete(target.get(), key.c_str()), "replace the attribute '" + key + "'");
    }
    const Hid space = owned(H5Screate(H5S_SCALAR), H5Sclose, "make a scalar dataspace");
    return owned(H5Acreate2(target.get(), key.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                 "create the attribute '" + key + "' of '" + object + "' in " + where);
}

} // namespace

void SwmrFile::set_attribute(const std::string& object, const std::string& key, double value) {
    verify_setup_phase("set the attribute '" + key + "'");
    QuietHdf5 quiet;
    const Hid attribute = fresh_attribute(file_.get(), object, key, H5T_IEEE_F64LE, where());
    check_status(H5Awrite(attribute.get(), H5T_NATIVE_DOUBLE, &value), "write the attribute '" + key + "'");
}

void SwmrFile::set_attribute(const std::string& object, const std::string& key, const std::string& value) {
    verify_setup_phase("set the attribute '" + key + "'");
    QuietHdf5 quiet;
    // A variable-length UTF-8 string: h5py reads it as a Python str.
    const Hid type = owned(H5Tcopy(H5T_C_S1), H5Tclose, "make a string type");
    check_status(H5Tset_size(type.get(), H5T_VARIABLE), "make a variable-length string type");
    check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), "make a UTF-8 string type");
    const Hid attribute = fresh_attribute(file_.get(), object, key, type.get(), where());
    const char* text = value.c_str();
    check_status(H5Awrite(attribute.get(), type.get(), &text), "write the attribute '" + key + "'");
}

std::size_t SwmrFile::create_extendable(const std::string& dataset, std::vector<std::size_t> row_shape) {
    verify_setup_phase("create the dataset '" + dataset + "'");
    Extendable extendable;
    extendable.name = dataset;
    extendable.row_shape.assign(row_shape.begin(), row_shape.end());
    extendable.row_size =
        std::accumulate(row_shape.begin(), row_shape.end(), std::size_t{1}, std::multiplies<>());
    CAPSIM_VERIFY(extendable.row_size > 0, "extendable dataset '" << dataset << "' for " << where()
                                                                  << " has the empty row shape "
                                                                  << shape_text(extendable.row_shape));
    std::vector<hsize_t> dims{0};
    std::vector<hsize_t> max_dims{H5S_UNLIMITED};
    std::vector<hsize_t> chunk{std::max<hsize_t>(1, chunk_bytes / (sizeof(double) * extendable.row_size))};
    extendable.chunk_rows = chunk.front();
    for (const hsize_t extent : extendable.row_shape) {
        dims.push_back(extent);
        max_dims.push_back(extent);
        chunk.push_back(extent);
    }
    QuietHdf5 quiet;
    const Hid space = owned(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max_dims.data()),
                            H5Sclose, "make the dataspace of '" + dataset + "'");
    const Hid dcpl = owned(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "make a dataset-creation property list");
    check_status(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()),
                 "set the chunk shape");
    // Lossless compression where the library has zlib (Debian's has): byte shuffling then deflate at its
    // fastest level, which halves recordings of node arrays; the values read back are the same bits.
    if (H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
        check_status(H5Pset_shuffle(dcpl.get()), "set the shuffle filter");
        check_status(H5Pset_deflate(dcpl.get(), 1), "set the deflate filter");
    }
    // NaN marks rows that a flush cut short by a crash extended but did not fill.
    const double fill = std::numeric_limits<double>::quiet_NaN();
    check_status(H5Pset_fill_value(dcpl.get(), H5T_NATIVE_DOUBLE, &fill), "set the fill value");
    const Hid lcpl = parents_created();
    extendable.dataset = owned(H5Dcreate2(file_.get(), dataset.c_str(), H5T_IEEE_F64LE, space.get(),
                                          lcpl.get(), dcpl.get(), H5P_DEFAULT),
                               H5Dclose, "create the dataset '" + dataset + "' in " + where());
    extendables_.push_back(std::move(extendable));
    return extendables_.size() - 1;
}

void SwmrFile::append(std::size_t dataset, std::span<const double> row) {
    CAPSIM_ASSERT(dataset < extendables_.size());
    Extendable& extendable = extendables_[dataset];
    CAPSIM_VERIFY(file_.valid(), "cannot append to '" << extendable.name << "' in the HDF5 file " << where()
                                                      << ": it is closed");
    CAPSIM_VERIFY(row.size() == extendable.row_size,
                  "a row of " << row.size() << " values appended to '" << extendable.name << "' in "
                              << where() << ", whose rows have the shape " << shape_text(extendable.row_shape)
                              << " = " << extendable.row_size << " values");
    extendable.pending.insert(extendable.pending.end(), row.begin(), row.end());
}

void SwmrFile::write_pending(Extendable& extendable) {
    if (extendable.pending.empty()) {
        return;
    }
    const hsize_t new_rows = extendable.pending.size() / extendable.row_size;
    std::vector<hsize_t> dims{extendable.rows_written + new_rows};
    std::vector<hsize_t> start{extendable.rows_written};
    std::vector<hsize_t> count{new_rows};
    for (const hsize_t extent : extendable.row_shape) {
        dims.push_back(extent);
        start.push_back(0);
        count.push_back(extent);
    }
    const std::string what = " '" + extendable.name + "' in " + where();
    extendable.extended = true; // from here on a failure must shrink it back (roll_back)
    check_status(H5Dset_extent(extendable.dataset.get(), dims.data()), "extend" + what);
    const Hid file_space =
        owned(H5Dget_space(extendable.dataset.get()), H5Sclose, "get the dataspace of" + what);
    check_status(
        H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
        "select the new rows of" + what);
    const Hid memory_space = owned(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                                   H5Sclose, "make the memory dataspace for" + what);
    check_status(H5Dwrite(extendable.dataset.get(), H5T_NATIVE_DOUBLE, memory_space.get(), file_space.get(),
                          H5P_DEFAULT, extendable.pending.data()),
                 "write rows to" + what);
}

void SwmrFile::commit() noexcept {
    for (Extendable& extendable : extendables_) {
        if (extendable.extended) {
            extendable.rows_written += extendable.pending.size() / extendable.row_size;
            extendable.pending.clear();
            extendable.extended = false;
        }
    }
}

void SwmrFile::roll_back() noexcept {
    // Every dataset this flush extended goes back to the rows its last complete flush wrote, so that a
    // reader finds whole rows or none (io.md, "HDF5 time series"); the rows stay pending for a next flush.
    // Each step is tried even when one before it failed: shrinking frees space rather than taking it.
    bool shrunk = false;
    for (Extendable& extendable : extendables_) {
        if (!extendable.extended) {
            continue;
        }
        std::vector<hsize_t> dims{extendable.rows_written};
        dims.insert(dims.end(), extendable.row_shape.begin(), extendable.row_shape.end());
        shrunk = H5Dset_extent(extendable.dataset.get(), dims.data()) >= 0 || shrunk;
        extendable.extended = false;
    }
    if (shrunk) {
        H5Fflush(file_.get(), H5F_SCOPE_GLOBAL);
    }
}

std::size_t SwmrFile::bytes_to_reserve() const {
    // The most a flush can add to the file: every chunk it writes, whole (the new rows, and the rows
    // already in the last chunk, which is written again and moves when its compressed size grows), with
    // deflate's worst-case growth of incompressible bits, and the metadata (chunk indices, object headers,
    // the superblock), which HDF5 allocates in blocks of 2 KiB.
    constexpr std::size_t metadata_bytes = 32 * 1024;
    constexpr std::size_t metadata_bytes_per_dataset = 1024;
    std::size_t bytes = 0;
    for (const Extendable& extendable : extendables_) {
        if (extendable.pending.empty()) {
            continue;
        }
        const std::size_t end = extendable.rows_written + extendable.pending.size() / extendable.row_size;
        const std::size_t first = extendable.rows_written / extendable.chunk_rows * extendable.chunk_rows;
        const std::size_t chunks = (end - first + extendable.chunk_rows - 1) / extendable.chunk_rows;
        const std::size_t raw = (end - first) * extendable.row_size * sizeof(double);
        bytes += raw + raw / 64 + chunks * 64 + metadata_bytes_per_dataset;
    }
    return bytes == 0 ? 0 : bytes + metadata_bytes;
}

void SwmrFile::reserve_space() {
    // The room for the whole flush is taken from the disk before any of it is written: on a full disk the
    // flush fails here, with the file as its last flush left it, instead of part-way through HDF5's writes,
    // which can leave columns of different lengths or a superblock that counts bytes never written.
    const std::size_t bytes = bytes_to_reserve();
    if (bytes == 0) {
        return;
    }
    haddr_t eoa = 0;
    void* handle = nullptr;
    check_status(H5Fget_eoa(file_.get(), &eoa), "find the end of " + where());
    check_status(H5Fget_vfd_handle(file_.get(), H5P_DEFAULT, &handle), "find the descriptor of " + where());
    const int fd = *static_cast<int*>(handle); // the sec2 driver, the default
    const int error = ::posix_fallocate(fd, static_cast<off_t>(eoa), static_cast<off_t>(bytes));
    CAPSIM_VERIFY(error == 0 || error == EINVAL || error == EOPNOTSUPP,
                  "HDF5 could not flush " << where() << ": " << std::strerror(error) << " (no room for the "
                                          << bytes << " bytes the flush may need)");
}

void SwmrFile::flush_file() {
    check_status(H5Fflush(file_.get(), H5F_SCOPE_GLOBAL), "flush " + where());
}

void SwmrFile::flush() {
    verify_open("flush");
    QuietHdf5 quiet;
    if (!swmr_) {
        check_status(H5Fstart_swmr_write(file_.get()), "switch " + where() + " to SWMR writing");
        swmr_ = true;
    }
    reserve_space();
    try {
        for (std::size_t d = 1; d < extendables_.size(); ++d) {
            write_pending(extendables_[d]);
        }
        flush_file();
        if (!extendables_.empty() && !extendables_.front().pending.empty()) {
            write_pending(extendables_.front());
            flush_file();
        }
    } catch (...) {
        roll_back();
        throw;
    }
    commit();
    if (!building_path_.empty()) {
        rename_file(building_path_, path_);
        building_path_.clear();
    }
}

void SwmrFile::release() noexcept {
    QuietHdf5 quiet;
    for (auto& extendable : extendables_) {
        extendable.dataset.reset();
    }
    file_.reset();
}

void SwmrFile::abandon() noexcept {
    release();
    if (!building_path_.empty()) {
        std::error_code ignored;
        std::filesystem::remove(building_path_, ignored);
    }
}

void SwmrFile::close() {
    if (!file_.valid()) {
        return;
    }
    try {
        flush();
    } catch (...) {
        // A full or read-only disk: the file keeps what its last flush wrote (SWMR), the handles are let go
        // here, so that the destructor does not try again and report the same failure twice.
        release();
        throw;
    }
    QuietHdf5 quiet;
    bool closed = true;
    for (auto& extendable : extendables_) {
        closed = extendable.dataset.reset() && closed;
    }
    closed = file_.reset() && closed;
    CAPSIM_VERIFY(closed, "HDF5 could not close " << where() << ": " << hdf5_error_text());
    trim_reserve();
}

void SwmrFile::trim_reserve() const noexcept {
    // The room reserve_space() took and the last flushes did not use lies past the end the closed file
    // records: it is given back to the disk (a recording's last reserve can be many MB).
    QuietHdf5 quiet;
    const hid_t file = H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0) {
        return;
    }
    haddr_t eoa = 0;
    const bool known = H5Fget_eoa(file, &eoa) >= 0;
    H5Fclose(file);
    std::error_code error;
    if (known && eoa > 0 && std::filesystem::file_size(path_, error) > eoa && !error) {
        std::filesystem::resize_file(path_, eoa, error);
    }
}

} // namespace capsim::io::detail
