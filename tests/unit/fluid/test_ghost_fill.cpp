// The ghost-fill interface (ghost_fill.hpp): the periodic wrap as a ghost layer against the kernel's index
// arithmetic, and the immersed boundary's ghost cells (forward fill for interpolation, reverse summing fill
// for spreading) against the wrapped stencils.

#include "capsim/fluid/ghost_fill.hpp"
#include "capsim/fluid/immersed_boundary.hpp"
#include "capsim/fluid/lattice_boltzmann.hpp"
#include "capsim/fluid/refinement.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

using namespace capsim::fluid;

namespace {

/// A ghost-layer PeriodicFill for every periodic face of `faces`, and the block's fills pointing at them.
struct GhostLayerFills {
    explicit GhostLayerFills(const BlockFaces& faces) {
        for (int f = 0; f < 6; ++f) {
            if (faces[f].kind == FaceKind::periodic) {
                owned.push_back(
                    std::make_unique<PeriodicFill>(static_cast<FaceSide>(f), PeriodicLayout::ghost_layer));
                fills[f] = owned.back().get();
            }
        }
    }
    std::vector<std::unique_ptr<PeriodicFill>> owned;
    FaceFills fills{};
};

/// A moving flow in the box [0, n): a wave in each component (so that every face sees populations cross
/// it in every direction), with its gradient for the non-equilibrium part.
FlowState wave(const std::array<double, 3>& x, const std::array<int, 3>& n) {
    const double tau = 2.0 * std::numbers::pi;
    const double kx = tau / n[0];
    const double ky = tau / n[1];
    const double kz = tau / n[2];
    FlowState s;
    s.density = 1.0 + 0.01 * std::cos(kx * x[0] + ky * x[1]);
    s.velocity = {0.03 * std::sin(kz * x[2]) + 0.01, 0.02 * std::cos(kx * x[0]), 0.015 * std::sin(ky * x[1])};
    s.velocity_gradient[0][2] = 0.03 * kz * std::cos(kz * x[2]);
    s.velocity_gradient[1][0] = -0.02 * kx * std::sin(kx * x[0]);
    s.velocity_gradient[2][1] = 0.015 * ky * std::cos(ky * x[1]);
    return s;
}

/// A block's faces with a ghost layer in place of each periodic face.
BlockFaces with_ghost_layers(BlockFaces faces) {
    for (Face& f : faces) {
        if (f.kind == FaceKind::periodic) {
            f.kind = FaceKind::interface;
        }
    }
    return faces;
}

} // namespace

TEST_CASE("The periodic wrap as a ghost layer gives the kernel's wrap to the last bit (one grid)") {
    const bool walls = GENERATE(false, true);
    const auto precision =
        GENERATE(PopulationPrecision::double_precision, PopulationPrecision::single_precision);
    const std::array<int, 3> n{12, 10, 9};
    const BlockFaces faces = walls ? shear_faces({-0.02, 0.01, 0.0}, {0.03, 0.0, 0.0}) : periodic_faces();
    const BlockGeometry g{n, {0.0, 0.0, 0.0}, 1.0};
    Block wrapped(g, faces, 0.8, 2, precision);
    // The same box with one ghost node beyond every periodic face.
    BlockGeometry gg = g;
    std::array<int, 3> lift{0, 0, 0}; // ghost block index of owned node 0
    for (int a = 0; a < 3; ++a) {
        if (faces[2 * a].kind == FaceKind::periodic) {
            gg.extent[a] += 2;
            gg.origin[a] -= 1.0;
            lift[a] = 1;
        }
    }
    Block ghosted(gg, with_ghost_layers(faces), 0.8, 2, precision);
    const auto state = [&n](const std::array<double, 3>& x) { return wave(x, n); };
    initialize_flow(wrapped, state);
    initialize_flow(ghosted, state);
    GhostLayerFills ghost_layers(faces);
    FaceFills& fills = ghost_layers.fills;
    // A body force that varies over the box, the same on the owned nodes of both.
    for (int k = 0; k < n[2]; ++k) {
        for (int j = 0; j < n[1]; ++j) {
            for (int i = 0; i < n[0]; ++i) {
                const std::int64_t c = g.cell_index(i, j, k);
                const std::int64_t cg = gg.cell_index(i + lift[0], j + lift[1], k + lift[2]);
                const double f = 1e-4 * std::sin(0.7 * i + 0.3 * j - 0.5 * k);
                wrapped.force()[c] = ghosted.force()[cg] = f;
                wrapped.force()[g.cells() + c] = ghosted.force()[gg.cells() + cg] = -0.5 * f;
                wrapped.force()[2 * g.cells() + c] = ghosted.force()[2 * gg.cells() + cg] = 0.25 * f;
            }
        }
    }
    int differing = 0;
    for (int step = 0; step < 30; ++step) {
        collide_stream(wrapped, true);
        const StepFill given = fill_before_step(fills, ghosted);
        REQUIRE(given.overlay == nullptr);
        collide_stream(ghosted, true);
        const auto fw = wrapped.populations();
        const auto fg = ghosted.populations();
        for (int k = 0; k < n[2]; ++k) {
            for (int j = 0; j < n[1]; ++j) {
                for (int i = 0; i < n[0]; ++i) {
                    const std::int64_t p = wrapped.population_index(i, j, k);
                    const std::int64_t pg = ghosted.population_index(i + lift[0], j + lift[1], k + lift[2]);
                    for (int q = 0; q < d3q19::Q; ++q) {
                        differing += fw.get(q, p) != fg.get(q, pg);
                    }
                    const std::int64_t c = g.cell_index(i, j, k);
                    const std::int64_t cg = gg.cell_index(i + lift[0], j + lift[1], k + lift[2]);
                    for (int a = 0; a < 3; ++a) {
                        differing +=
                            wrapped.velocity()[a * g.cells() + c] != ghosted.velocity()[a * gg.cells() + cg];
                    }
                }
            }
        }
    }
    CHECK(differing == 0);
    // The flow did move: the populations are not the initial ones.
    CHECK(summarize(wrapped).max_speed2 > 1e-4);
}

TEST_CASE(
    "The periodic wrap as a ghost layer of the coarse block gives the kernel's wrap to the last bit (two "
    "grids)") {
    const bool walls = GENERATE(false, true);
    const std::array<int, 3> n{10, 10, 10}; // coarse nodes of the periodic box (20 fine spacings)
    const BlockFaces faces = walls ? shear_faces({-0.02, 0.0, 0.0}, {0.02, 0.0, 0.0}) : periodic_faces();
    const RefinementBox box{{6, 4, 6}, {14, 16, 14}};
    TwoLevelLattice wrapped(BlockGeometry{n, {0.0, 0.0, 0.0}, 2.0}, faces, 0.9, box, 2);
    // The coarse block with one ghost node beyond every periodic face (origin -2 along those axes).
    BlockGeometry gg{n, {0.0, 0.0, 0.0}, 2.0};
    std::array<int, 3> lift{0, 0, 0};
    GhostLayerFills ghost_layers(faces);
    FaceFills& fills = ghost_layers.fills;
    for (int a = 0; a < 3; ++a) {
        if (faces[2 * a].kind == FaceKind::periodic) {
            gg.extent[a] += 2;
            gg.origin[a] = -2.0;
            lift[a] = 1;
        }
    }
    TwoLevelLattice ghosted(gg, with_ghost_layers(faces), 0.9, box, 2, PopulationPrecision::double_precision,
                            &fills);
    const std::array<int, 3> fine_extent{2 * n[0], 2 * n[1], 2 * n[2]};
    const auto state = [&fine_extent](const std::array<double, 3>& x) { return wave(x, fine_extent); };
    wrapped.initialize(state);
    ghosted.initialize(state);
    // A force in the fine block, the same in both (the immersed boundary's place).
    std::vector<double> force(wrapped.fine().force().size());
    for (std::size_t c = 0; c < force.size(); ++c) {
        force[c] = 1e-4 * std::sin(0.37 * static_cast<double>(c));
    }
    std::copy(force.begin(), force.end(), wrapped.fine().force().begin());
    std::copy(force.begin(), force.end(), ghosted.fine().force().begin());
    int differing = 0;
    for (int step = 0; step < 24; ++step) {
        if (step % 3 == 0) {
            ghosted.prepare_even_step(); // the coarse step done ahead: through the fills too
        }
        wrapped.advance(true);
        ghosted.advance(true);
        differing += wrapped.fine().copy_populations() != ghosted.fine().copy_populations();
        const auto fw = wrapped.coarse().populations();
        const auto fg = ghosted.coarse().populations();
        for (int k = 0; k < n[2]; ++k) {
            for (int j = 0; j < n[1]; ++j) {
                for (int i = 0; i < n[0]; ++i) {
                    const std::int64_t p = wrapped.coarse().population_index(i, j, k);
                    const std::int64_t pg =
                        ghosted.coarse().population_index(i + lift[0], j + lift[1], k + lift[2]);
                    for (int q = 0; q < d3q19::Q; ++q) {
                        differing += fw.get(q, p) != fg.get(q, pg);
                    }
                }
            }
        }
    }
    CHECK(differing == 0);
}

namespace {

struct Spread {
    std::vector<NodeStencil> stencils;
    std::vector<double> field;
};

/// Random nodes in [lo, hi) per axis with random forces.
void random_nodes(std::mt19937& rng, int count, const std::array<double, 3>& lo,
                  const std::array<double, 3>& hi, std::vector<double>& X, std::vector<double>& F) {
    for (int m = 0; m < count; ++m) {
        for (int a = 0; a < 3; ++a) {
            X.push_back(std::uniform_real_distribution<double>(lo[a], hi[a])(rng));
            F.push_back(std::uniform_real_distribution<double>(-1.0, 1.0)(rng));
        }
    }
}

/// Spreads with the stencils resolved in the block (the periodic fill's same_block_cell: the wrap).
std::vector<double> spread_wrapped(const BlockGeometry& g, const FaceFills& fills,
                                   const std::vector<double>& X, const std::vector<double>& F, int threads) {
    std::vector<NodeStencil> stencils;
    compute_stencils(g, fills, DeltaKernel::cosine, X, stencils, threads);
    std::vector<double> field(3 * g.cells(), 0.0);
    spread_forces(g, stencils, F, field, threads);
    return field;
}

/// Spreads into the ghost cells of a frame, sums them back with the reverse fill, returns the block field.
std::vector<double> spread_framed(const BlockGeometry& g, const FaceFills& fills,
                                  const std::vector<double>& X, const std::vector<double>& F, int threads) {
    const GhostFrame frame(g, fills);
    std::vector<NodeStencil> stencils;
    compute_stencils(g, fills, DeltaKernel::cosine, X, stencils, threads, &frame);
    std::vector<double> framed(3 * frame.cells(), 0.0);
    spread_forces(frame, stencils, F, framed, threads);
    frame.sum(fills, framed);
    std::vector<double> field(3 * g.cells(), 0.0);
    frame.copy_out(framed, field);
    return field;
}

} // namespace

TEST_CASE(
    "Spreading into ghost cells and the reverse summing fill give the wrapped spreading to the last bit") {
    const int threads = GENERATE(1, 2);
    const BlockGeometry g{{12, 10, 14}, {0.0, 0.0, 0.0}, 1.0};
    const BlockFaces faces = shear_faces({0, 0, 0}, {0, 0, 0});
    const FaceFills fills = default_fills(faces);
    std::mt19937 rng(5);
    std::vector<double> X;
    std::vector<double> F;
    // Nodes that reach across x_high, y_high and their edge (their cells beyond lie at i = 0, 1 and j = 0, 1,
    // which no other node reaches directly), and nodes in the middle: every cell then takes its sum in node
    // order in both ways, whether directly or, for the cells across, in the ghost cells then into the owner.
    random_nodes(rng, 60, {10.6, 4.0, 3.0}, {12.0, 7.0, 11.0}, X, F);
    random_nodes(rng, 60, {4.0, 8.6, 3.0}, {8.0, 10.0, 11.0}, X, F);
    random_nodes(rng, 60, {10.6, 8.6, 3.0}, {12.0, 10.0, 11.0}, X, F);
    random_nodes(rng, 60, {4.0, 4.0, 3.0}, {8.0, 6.0, 11.0}, X, F);
    const std::vector<double> wrapped = spread_wrapped(g, fills, X, F, threads);
    const std::vector<double> framed = spread_framed(g, fills, X, F, threads);
    CHECK(framed == wrapped);

    // Nodes on both sides of a periodic face: a cell beside it takes contributions directly and through
    // the ghost cells, and the two partial sums are added at the end instead of in node order. Floating-point
    // addition is not associative, so the two ways agree to rounding, not to the bit: why the solver's
    // periodic fill resolves its cells in the block (same_block_cell), where spreading adds in node order.
    std::vector<double> Xs;
    std::vector<double> Fs;
    random_nodes(rng, 200, {0.0, 0.0, 3.0}, {12.0, 10.0, 11.0}, Xs, Fs);
    const std::vector<double> a = spread_wrapped(g, fills, Xs, Fs, threads);
    const std::vector<double> b = spread_framed(g, fills, Xs, Fs, threads);
    double largest = 0.0;
    double error = 0.0;
    for (std::size_t c = 0; c < a.size(); ++c) {
        largest = std::max(largest, std::abs(a[c]));
        error = std::max(error, std::abs(a[c] - b[c]));
    }
    CHECK(error <= 1e-15 * largest * 200);
}

TEST_CASE("Interpolation from filled ghost cells gives the wrapped interpolation to the last bit") {
    const int threads = GENERATE(1, 2);
    const BlockGeometry g{{12, 10, 14}, {0.0, 0.0, 0.0}, 1.0};
    const FaceFills fills = default_fills(shear_faces({0, 0, 0}, {0, 0, 0}));
    std::mt19937 rng(8);
    std::vector<double> X;
    std::vector<double> unused;
    random_nodes(rng, 400, {0.0, 0.0, 3.0}, {12.0, 10.0, 11.0}, X, unused);
    std::vector<double> velocity(3 * g.cells());
    for (double& u : velocity) {
        u = std::uniform_real_distribution<double>(-0.1, 0.1)(rng);
    }
    std::vector<NodeStencil> stencils;
    compute_stencils(g, fills, DeltaKernel::peskin4, X, stencils, threads);
    std::vector<double> wrapped(X.size());
    interpolate_velocity(g, stencils, velocity, wrapped, threads);

    const GhostFrame frame(g, fills);
    CHECK(frame.geometry().extent == std::array<int, 3>{16, 14, 14}); // no ghost cells beyond a wall
    std::vector<double> framed_velocity(3 * frame.cells());
    frame.copy_in(velocity, framed_velocity);
    frame.fill(fills, framed_velocity);
    compute_stencils(g, fills, DeltaKernel::peskin4, X, stencils, threads, &frame);
    std::vector<double> framed(X.size());
    interpolate_velocity(frame, stencils, framed_velocity, framed, threads);
    CHECK(framed == wrapped);
}

TEST_CASE("A face whose cells another block owns needs a ghost frame") {
    // A fill that lets stencils cross but owns no cell of the block (as a neighbour on another rank).
    class Neighbour final : public GhostFill {
    public:
        std::string name() const override { return "neighbour"; }
        StepFill before_step(Block&) override { return {}; }
        void after_step(Block&) override {}
        bool stencils_cross() const override { return true; }
        int same_block_cell(int, int) const override { return -1; }
        void fill_cells(const GhostFrame&, FaceSide, std::span<double>) const override {}
        void sum_cells(const GhostFrame&, FaceSide, std::span<double>) const override {}
    } neighbour;
    const BlockGeometry g{{12, 10, 14}, {0.0, 0.0, 0.0}, 1.0};
    FaceFills fills = default_fills(shear_faces({0, 0, 0}, {0, 0, 0}));
    fills[static_cast<int>(FaceSide::x_high)] = &neighbour;
    fills[static_cast<int>(FaceSide::x_low)] = nullptr; // a wall
    std::vector<NodeStencil> stencils;
    const std::vector<double> middle = {6.0, 5.0, 7.0};
    compute_stencils(g, fills, DeltaKernel::cosine, middle, stencils);
    CHECK(stencils[0].ix == std::array<std::int32_t, 4>{4, 5, 6, 7});
    const std::vector<double> across = {11.5, 5.0, 7.0};
    CHECK_THROWS_WITH(compute_stencils(g, fills, DeltaKernel::cosine, across, stencils),
                      Catch::Contains("another block owns") && Catch::Contains("ghost frame"));
    const GhostFrame frame(g, fills);
    CHECK(frame.margin(FaceSide::x_high) == 2);
    CHECK(frame.margin(FaceSide::x_low) == 0);
    compute_stencils(g, fills, DeltaKernel::cosine, across, stencils, 0, &frame);
    CHECK(stencils[0].ix == std::array<std::int32_t, 4>{10, 11, 12, 13}); // 12, 13: the ghost cells
    const std::vector<double> near_wall = {1.5, 5.0, 7.0};
    CHECK_THROWS_WITH(compute_stencils(g, fills, DeltaKernel::cosine, near_wall, stencils, 0, &frame),
                      Catch::Contains("from the face x_low"));
}
