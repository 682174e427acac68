#pragma once
// The state of a solver for checkpoint and exact restart (docs/architecture.md, checkpoints): each object
// that keeps state between steps writes one function, serialize(StateArchive&), that names its arrays and
// numbers; the same function saves the state into a writing archive and restores it from a reading one, so
// that what is saved and what is restored can never drift apart (the idea of waLBerla's pack/unpack pairs and
// Boost's serialize, in one function). Arrays travel as they are, every bit: a restored solver continues
// exactly as the saved one.
//
// A reading archive refuses a name it does not hold and an array of another length, naming both; the file
// format is the archive's (io/state_file.hpp: HDF5), the objects never see it.

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace capsim {

class StateArchive {
public:
    virtual ~StateArchive() = default;
    /// True when this archive restores (fills the arguments), false when it saves them.
    virtual bool reading() const = 0;
    /// An array of fixed length: saved, or filled from a saved array of the same length.
    virtual void array(std::string_view name, std::span<double> values) = 0;
    /// An array whose length is part of the state (e.g. an integrator's history, empty at the start).
    virtual void vector(std::string_view name, std::vector<double>& values) = 0;
    virtual void integer(std::string_view name, std::int64_t& value) = 0;
    virtual void number(std::string_view name, double& value) = 0;

    void flag(std::string_view name, bool& value) {
        std::int64_t v = value ? 1 : 0;
        integer(name, v);
        value = v != 0;
    }
    /// A saved array the caller only reads from (writing only; reading fills `values`).
    void array(std::string_view name, std::span<const double> values) {
        array(name, std::span<double>(const_cast<double*>(values.data()), values.size()));
    }
};

/// An archive held in memory: for tests, and to compare two states.
class MemoryStateArchive final : public StateArchive {
public:
    /// Starts empty and saving; rewind() turns it to restoring what was saved.
    MemoryStateArchive() = default;
    void rewind() { reading_ = true; }

    bool reading() const override { return reading_; }
    void array(std::string_view name, std::span<double> values) override;
    void vector(std::string_view name, std::vector<double>& values) override;
    void integer(std::string_view name, std::int64_t& value) override;
    void number(std::string_view name, double& value) override;
    using StateArchive::array;

    const std::map<std::string, std::vector<double>, std::less<>>& arrays() const { return arrays_; }

private:
    const std::vector<double>& saved(std::string_view name) const;
    bool reading_ = false;
    std::map<std::string, std::vector<double>, std::less<>> arrays_;
    std::map<std::string, std::int64_t, std::less<>> integers_;
};

} // namespace capsim
