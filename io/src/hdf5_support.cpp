#include "hdf5_support.hpp"

#include "capsim/core/error.hpp"

#include <vector>

namespace capsim::io::detail {

Hid& Hid::operator=(Hid&& other) noexcept {
    if (this != &other) {
        reset();
        id_ = other.id_;
        closer_ = other.closer_;
        other.id_ = H5I_INVALID_HID;
    }
    return *this;
}

bool Hid::reset() {
    bool ok = true;
    if (id_ >= 0 && closer_ != nullptr) {
        ok = closer_(id_) >= 0;
    }
    id_ = H5I_INVALID_HID;
    return ok;
}

QuietHdf5::QuietHdf5() {
    // The first use turns HDF5's printing off for the whole process: every failure capsim sees becomes a
    // capsim::Error naming the file, and a handle closed later (a destructor after a failed flush on a full
    // disk) would otherwise print a stack of 20 frames on the terminal (docs/running.md, a full disk). It
    // also keeps HDF5 from closing its files again at exit: after a close that failed for a full disk,
    // HDF5 1.10's exit handler crashed in H5F__close_cb, which turned a named write failure into a
    // segmentation fault. capsim closes every file itself (the writers' close() and destructors), so the
    // handler has nothing to do; H5dont_atexit only works before the library's first call, and is harmless
    // after it.
    static const bool silenced = [] {
        H5dont_atexit();
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
        return true;
    }();
    (void)silenced;
    H5Eget_auto2(H5E_DEFAULT, &function_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

QuietHdf5::~QuietHdf5() {
    H5Eset_auto2(H5E_DEFAULT, function_, data_);
}

namespace {

herr_t collect_description(unsigned /*n*/, const H5E_error2_t* error, void* data) {
    auto* descriptions = static_cast<std::vector<std::string>*>(data);
    if (error->desc != nullptr && *error->desc != '\0') {
        descriptions->emplace_back(error->desc);
    }
    return 0;
}

} // namespace

/// The system's reason from the description of HDF5's file driver, "... errno = 28, error message = 'No
/// space left on device', ...", or "" when the description has none.
std::string system_reason(const std::string& description) {
    const std::string key = "error message = '";
    const std::size_t begin = description.find(key);
    if (begin == std::string::npos) {
        return "";
    }
    const std::size_t end = description.find('\'', begin + key.size());
    return end == std::string::npos ? "" : description.substr(begin + key.size(), end - begin - key.size());
}

std::string hdf5_error_text() {
    std::vector<std::string> descriptions;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_description, &descriptions);
    if (descriptions.empty()) {
        return "no reason given";
    }
    // A failed read or write of the file itself: the system's reason is the one sentence a user needs (the
    // driver's description around it lists the buffer address, the offset and the byte counts).
    if (const std::string reason = system_reason(descriptions.back()); !reason.empty()) {
        return reason;
    }
    // The outermost description says what failed, the innermost why (e.g. the errno text); the ones in
    // between repeat them.
    std::string text = descriptions.front();
    if (descriptions.size() > 1 && descriptions.back() != text) {
        text += ": " + descriptions.back();
    }
    for (auto& c : text) {
        c = c == '\n' ? ' ' : c;
    }
    return text;
}

hid_t check_id(hid_t id, const std::string& what) {
    if (id < 0) {
        fail("HDF5 could not " + what + ": " + hdf5_error_text());
    }
    return id;
}

herr_t check_status(herr_t status, const std::string& what) {
    if (status < 0) {
        fail("HDF5 could not " + what + ": " + hdf5_error_text());
    }
    return status;
}

} // namespace capsim::io::detail
