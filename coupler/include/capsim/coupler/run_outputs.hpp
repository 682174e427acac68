#pragma once
// What a run leaves in its folder besides the logs (docs/running.md): diagnostics.h5 and diagnostics.csv (the
// same rows), the membrane surface as vtk/membrane_<step>.vtp with vtk/membrane.pvd, and the fluid block
// series vtk/fluid.pvd over the .vti files the fluid writes. Each file stays readable after a crash: the
// diagnostics up to the last flush, the .pvd series up to the last file written.

#include "capsim/coupler/capsule_diagnostics.hpp"
#include "capsim/io/hdf5.hpp"
#include "capsim/io/pvd.hpp"
#include "capsim/io/time_series.hpp"

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace capsim::coupler {

/// Where a restarted run takes up its outputs: at the start of `step`, with k = shear_rate per step.
struct ResumePoint {
    std::int64_t step = 0;
    double shear_rate = 0;
};

class RunOutputs {
public:
    /// Creates vtk/ and the writers in `run_dir` for the capsules `capsule_names` (diagnostic_columns());
    /// `numbers` and `texts` are stored in diagnostics.h5 as attributes. With `resume`
    /// (a restart from a checkpoint at that step) the files of the run so far keep what was written before
    /// the step, and drop what the stopped run wrote after it (which the restarted run writes again): the
    /// diagnostic rows of earlier steps, the surfaces of earlier steps, the fluid files up to the step's
    /// time.
    RunOutputs(const std::filesystem::path& run_dir,
               const std::vector<std::pair<std::string, double>>& numbers,
               const std::vector<std::pair<std::string, std::string>>& texts,
               std::span<const std::string> capsule_names, std::optional<ResumePoint> resume = std::nullopt);

    /// One line of the diagnostics: a row per capsule, in the order of the names, and what several do to
    /// each other.
    void append(std::span<const DiagnosticRow> rows, const SuspensionRow& contact = {});
    void flush();
    /// Flushes and closes the diagnostics; safe to call more than once. The first call runs `before_close`
    /// first (a last row the run's end adds).
    void close();
    void set_before_close(std::function<void()> before_close) { before_close_ = std::move(before_close); }

    /// Writes vtk/membrane_<step>.vtp (positions, velocity and force per node; tensions and area change
    /// per element where given, and with several capsules each element's capsule, its index in the case's
    /// list) and adds it to vtk/membrane.pvd at time kt.
    void write_surface(std::int64_t step, double kt, std::span<const double> positions,
                       std::span<const std::int32_t> triangles, std::span<const double> velocities,
                       std::span<const double> forces, std::span<const double> tensions,
                       std::span<const double> area_change, std::span<const double> capsule = {});

    /// The path the fluid should write its block to for `step` (vtk/fluid_<step>.vti).
    std::filesystem::path fluid_file(std::int64_t step) const;
    /// Adds a file the fluid wrote for `block` at time kt: block 0 (coarse, or the only one) to
    /// vtk/fluid.pvd, block 1 (fine) to vtk/fluid-fine.pvd.
    void add_fluid_file(double kt, const std::filesystem::path& file, std::size_t block = 0);

    const std::filesystem::path& run_dir() const { return run_dir_; }

private:
    std::string fluid_series_path(std::size_t block) const;

    std::filesystem::path run_dir_;
    std::filesystem::path vtk_dir_;
    io::Hdf5TimeSeries h5_;
    io::CsvTimeSeries csv_;
    io::PvdSeries surface_series_;
    std::vector<std::unique_ptr<io::PvdSeries>> fluid_series_; // one per block
    std::optional<double> keep_fluid_up_to_;                   // a restart: the fluid entries to keep
    std::function<void()> before_close_;
    bool closed_ = false;
};

} // namespace capsim::coupler
