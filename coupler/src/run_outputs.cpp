#include "capsim/coupler/run_outputs.hpp"

#include "capsim/io/vtk.hpp"

#include <cstdio>
#include <exception>
#include <initializer_list>
#include <iostream>

namespace capsim::coupler {

namespace {

std::string numbered(const char* stem, std::int64_t step, const char* extension) {
    char name[64];
    std::snprintf(name, sizeof name, "%s_%08lld.%s", stem, static_cast<long long>(step), extension);
    return name;
}

std::filesystem::path make_vtk_dir(const std::filesystem::path& run_dir) {
    const auto vtk = run_dir / "vtk";
    std::filesystem::create_directories(vtk);
    return vtk;
}

} // namespace

namespace {

/// The first lines of diagnostics.csv: what a row is and the unit of each column (docs/io.md).
std::vector<std::string> csv_comments(std::span<const std::string> capsule_names) {
    const auto columns = diagnostic_columns(capsule_names);
    const auto units = diagnostic_units(capsule_names);
    std::string line = "units:";
    for (std::size_t c = 0; c < columns.size(); ++c) {
        line += (c == 0 ? " " : ", ") + columns[c] + " [" + units[c] + "]";
    }
    return {
        "capsim diagnostics in fine lattice units (dx = dt = rho0 = 1); theta in radians here, in degrees "
        "in capsim's printed lines and plots. Each row is the state X^n at the start of coupling step n; a "
        "finished run's last row, step = the run's steps at kt = flow.kt_end, is the state after the last "
        "step (energy, pressure_jump, max_mach and mass_drift nan there). docs/io.md",
        line};
}

/// A restart at the start of step n keeps the rows (first column: the step) before n.
std::optional<double> kept_rows(const std::optional<ResumePoint>& resume) {
    return resume ? std::optional<double>(static_cast<double>(resume->step) - 0.5) : std::nullopt;
}

/// ... the surfaces before n (written at kt = step k, in the step's own record) ...
std::optional<double> kept_surfaces(const std::optional<ResumePoint>& resume) {
    return resume ? std::optional<double>((static_cast<double>(resume->step) - 0.5) * resume->shear_rate)
                  : std::nullopt;
}

/// ... and the fluid files up to time n (the fluid after step n - 1 belongs to time n).
std::optional<double> kept_fluid(const std::optional<ResumePoint>& resume) {
    return resume ? std::optional<double>((static_cast<double>(resume->step) + 0.5) * resume->shear_rate)
                  : std::nullopt;
}

} // namespace

RunOutputs::RunOutputs(const std::filesystem::path& run_dir,
                       const std::vector<std::pair<std::string, double>>& numbers,
                       const std::vector<std::pair<std::string, std::string>>& texts,
                       std::span<const std::string> capsule_names, std::optional<ResumePoint> resume)
    : run_dir_(run_dir)
    , vtk_dir_(make_vtk_dir(run_dir))
    , h5_((run_dir / "diagnostics.h5").string(), diagnostic_columns(capsule_names), kept_rows(resume))
    , csv_((run_dir / "diagnostics.csv").string(), diagnostic_columns(capsule_names), kept_rows(resume),
           csv_comments(capsule_names))
    , surface_series_((vtk_dir_ / "membrane.pvd").string(), kept_surfaces(resume))
    , keep_fluid_up_to_(kept_fluid(resume)) {
    // A restart takes up the fluid series it finds at once: they lose their entries after the restart's
    // time even if no fluid output comes before the run ends.
    for (std::size_t block = 0; resume && std::filesystem::exists(fluid_series_path(block)); ++block) {
        fluid_series_.push_back(std::make_unique<io::PvdSeries>(fluid_series_path(block), keep_fluid_up_to_));
    }
    for (const auto& [key, value] : numbers) {
        h5_.set_attribute(key, value);
    }
    for (const auto& [key, value] : texts) {
        h5_.set_attribute(key, value);
    }
}

void RunOutputs::append(std::span<const DiagnosticRow> rows, const SuspensionRow& contact) {
    const auto values = diagnostic_values(rows, contact);
    h5_.append(values);
    csv_.append(values);
}

void RunOutputs::flush() {
    h5_.flush();
    csv_.flush();
}

void RunOutputs::close() {
    if (closed_) {
        return;
    }
    closed_ = true;
    // Both are closed whatever happens to the first (each keeps what its last flush wrote); the first
    // failure is thrown.
    std::exception_ptr failure;
    try {
        if (before_close_) {
            before_close_();
        }
    } catch (...) {
        failure = std::current_exception();
    }
    for (io::TimeSeriesWriter* series : std::initializer_list<io::TimeSeriesWriter*>{&h5_, &csv_}) {
        try {
            series->close();
        } catch (...) {
            failure = failure ? failure : std::current_exception();
        }
    }
    if (failure) {
        std::rethrow_exception(failure);
    }
}

void RunOutputs::write_surface(std::int64_t step, double kt, std::span<const double> positions,
                               std::span<const std::int32_t> triangles, std::span<const double> velocities,
                               std::span<const double> forces, std::span<const double> tensions,
                               std::span<const double> area_change, std::span<const double> capsule) {
    const std::string name = numbered("membrane", step, "vtp");
    const io::FieldView point_fields[] = {{"velocity", 3, velocities}, {"force", 3, forces}};
    std::vector<io::FieldView> cell_fields{{"area_change", 1, area_change}};
    if (!tensions.empty()) {
        cell_fields.push_back({"tension", 2, tensions});
    }
    if (!capsule.empty()) {
        cell_fields.push_back({"capsule", 1, capsule});
    }
    io::write_surface_vtp((vtk_dir_ / name).string(), positions, triangles, point_fields, cell_fields);
    surface_series_.add(kt, name);
}

std::string RunOutputs::fluid_series_path(std::size_t block) const {
    // Block 0 (the coarse block, or the only one) in fluid.pvd, the fine block in fluid-fine.pvd.
    const std::string name = block == 0   ? "fluid.pvd"
                             : block == 1 ? "fluid-fine.pvd"
                                          : "fluid-block" + std::to_string(block) + ".pvd";
    return (vtk_dir_ / name).string();
}

std::filesystem::path RunOutputs::fluid_file(std::int64_t step) const {
    return vtk_dir_ / numbered("fluid", step, "vti");
}

void RunOutputs::add_fluid_file(double kt, const std::filesystem::path& file, std::size_t block) {
    if (fluid_series_.size() <= block) {
        fluid_series_.resize(block + 1);
    }
    if (!fluid_series_[block]) {
        fluid_series_[block] = std::make_unique<io::PvdSeries>(fluid_series_path(block), keep_fluid_up_to_);
    }
    fluid_series_[block]->add(kt, std::filesystem::relative(file, vtk_dir_).string());
}

} // namespace capsim::coupler
