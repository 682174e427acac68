// The fluid block written as VTK ImageData through the VTK library and read back: geometry and every
// array, value for value (float64 and lossless compression, so the comparison is exact).
#include "capsim/fluid/participant.hpp"
#include "capsim/io/vtk.hpp"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace capsim;

TEST_CASE("the fluid block is written as a VTK image and reads back exactly") {
    fluid::ShearFlowConfig config;
    config.nx = 8;
    config.ny = 6;
    config.nz = 10;
    config.tau = 0.9;
    config.shear_rate = 1e-3;
    fluid::ShearFlowSolver solver(config);
    // Two nodes pushing the fluid, so that the force field and the velocity are not trivial.
    const std::vector<double> X{3.2, 2.5, 4.7, 5.1, 3.3, 6.2};
    const std::vector<double> F{1e-3, -2e-3, 5e-4, -1e-3, 2e-3, -5e-4};
    std::vector<double> U(6);
    for (int n = 0; n < 3; ++n) {
        solver.advance(X, F, U);
    }

    const auto path = std::filesystem::temp_directory_path() / "capsim-test-fluid-block.vti";
    fluid::write_block_vti(solver, path.string());
    const io::ImageData image = io::read_image_vti(path.string());
    std::filesystem::remove(path);

    CHECK(image.geometry.dims == std::array<int, 3>{8, 6, 10});
    CHECK(image.geometry.origin == std::array<double, 3>{0.5, 0.5, 0.5}); // cell-centred nodes
    CHECK(image.geometry.spacing == 1.0);

    const std::size_t cells = 8 * 6 * 10;
    const auto& density = io::find_field(image.point_fields, "density", "point field");
    const auto& velocity = io::find_field(image.point_fields, "velocity", "point field");
    const auto& force = io::find_field(image.point_fields, "force", "point field");
    REQUIRE(density.count() == cells);
    REQUIRE(velocity.components == 3);
    REQUIRE(force.components == 3);
    const std::vector<double> rho = solver.density();
    const auto u = solver.velocity();
    const auto f = solver.force();
    double largest_force = 0.0;
    for (std::size_t c = 0; c < cells; ++c) {
        CHECK(density.values[c] == rho[c]);
        for (std::size_t k = 0; k < 3; ++k) {
            CHECK(velocity.values[3 * c + k] == u[k * cells + c]);
            CHECK(force.values[3 * c + k] == f[k * cells + c]);
            largest_force = std::max(largest_force, std::abs(f[k * cells + c]));
        }
    }
    CHECK(largest_force > 0.0); // the spread forces made it into the file
}
