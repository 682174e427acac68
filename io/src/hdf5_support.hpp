#pragma once
// Small RAII and error helpers over the HDF5 C API, shared by the writers and the reader.

#include <hdf5.h>

#include <string>

namespace capsim::io::detail {

/// Owns an HDF5 identifier and closes it with the matching H5?close.
class Hid {
public:
    using Closer = herr_t (*)(hid_t);
    Hid() = default;
    Hid(hid_t id, Closer closer)
        : id_(id)
        , closer_(closer) {}
    ~Hid() { reset(); }
    Hid(Hid&& other) noexcept
        : id_(other.id_)
        , closer_(other.closer_) {
        other.id_ = H5I_INVALID_HID;
    }
    Hid& operator=(Hid&& other) noexcept;
    Hid(const Hid&) = delete;
    Hid& operator=(const Hid&) = delete;

    hid_t get() const { return id_; }
    bool valid() const { return id_ >= 0; }
    /// Closes now and reports whether HDF5 succeeded.
    bool reset();

private:
    hid_t id_ = H5I_INVALID_HID;
    Closer closer_ = nullptr;
};

/// Turns off HDF5's automatic printing of its error stack (errors become capsim::Error messages instead):
/// for the whole process from the first use on, and, should a caller have turned it on again since, for
/// the lifetime of the object.
class QuietHdf5 {
public:
    QuietHdf5();
    ~QuietHdf5();
    QuietHdf5(const QuietHdf5&) = delete;
    QuietHdf5& operator=(const QuietHdf5&) = delete;

private:
    H5E_auto2_t function_ = nullptr;
    void* data_ = nullptr;
};

/// What HDF5's current error stack says: the system's reason when a read or write of the file failed (e.g.
/// "No space left on device"), else the outermost and the innermost descriptions; "no reason given" when
/// it is empty.
std::string hdf5_error_text();

/// Throws capsim::Error("HDF5 could not <what>: <HDF5's reasons>") when `id` is negative; returns it.
hid_t check_id(hid_t id, const std::string& what);
/// Throws capsim::Error as above when `status` is negative; returns it.
herr_t check_status(herr_t status, const std::string& what);

/// Wraps `id` with its closer after checking it.
inline Hid owned(hid_t id, Hid::Closer closer, const std::string& what) {
    return {check_id(id, what), closer};
}

} // namespace capsim::io::detail
