#include "capsim/core/state_archive.hpp"

#include "capsim/core/error.hpp"

#include <algorithm>

namespace capsim {

const std::vector<double>& MemoryStateArchive::saved(std::string_view name) const {
    const auto it = arrays_.find(name);
    CAPSIM_VERIFY(it != arrays_.end(), "the saved state has no array '" << name << "'");
    return it->second;
}

void MemoryStateArchive::array(std::string_view name, std::span<double> values) {
    if (!reading_) {
        arrays_[std::string(name)].assign(values.begin(), values.end());
        return;
    }
    const auto& v = saved(name);
    CAPSIM_VERIFY(v.size() == values.size(), "the saved array '" << name << "' has " << v.size()
                                                                 << " values; this solver needs "
                                                                 << values.size());
    std::copy(v.begin(), v.end(), values.begin());
}

void MemoryStateArchive::vector(std::string_view name, std::vector<double>& values) {
    if (!reading_) {
        arrays_[std::string(name)] = values;
        return;
    }
    values = saved(name);
}

void MemoryStateArchive::integer(std::string_view name, std::int64_t& value) {
    if (!reading_) {
        integers_[std::string(name)] = value;
        return;
    }
    const auto it = integers_.find(name);
    CAPSIM_VERIFY(it != integers_.end(), "the saved state has no integer '" << name << "'");
    value = it->second;
}

void MemoryStateArchive::number(std::string_view name, double& value) {
    // Kept as a one-value array: every bit, NaN and signed zero included.
    array(name, std::span<double>(&value, 1));
}

} // namespace capsim
