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

std::string hdf5_error_text() {
    std::vector<std::string> descriptions;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_description, &descriptions);
    if (descriptions.empty()) {
        return "no reason given";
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
