#include "capsim/coupler/capsule_setup.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/process.hpp"
#include "capsim/membrane/law.hpp"
#include "capsim/protocol/setup_messages.hpp"

namespace capsim::coupler {

membrane::TriangleMesh make_unit_capsule(const CaseConfig& config) {
    const auto& c = config.capsule;
    membrane::TriangleMesh mesh;
    if (c.shape == "sphere") {
        mesh = membrane::make_sphere(membrane::base_polyhedron_from_name(c.mesh_base), c.mesh_level, 1.0);
    } else if (c.shape == "oblate") {
        mesh = membrane::make_oblate_spheroid(membrane::base_polyhedron_from_name(c.mesh_base), c.mesh_level,
                                              1.0, c.aspect_ratio);
    } else if (c.shape == "mesh") {
        try {
            mesh = membrane::read_mesh(c.mesh_file);
            membrane::verify_closed_surface(mesh);
        } catch (const Error& e) {
            fail("capsule.mesh_file " + c.mesh_file +
                 " (a relative path is read from the case file's folder): " + e.what());
        }
    } else {
        fail("unknown capsule shape '" + c.shape + "' (the case file allows sphere, oblate, mesh)");
    }
    membrane::verify_closed_surface(mesh);
    return mesh;
}

CaseGeometry prepare_case(const CaseConfig& config) {
    try {
        CaseGeometry g;
        g.unit = make_unit_capsule(config);
        g.derived = derive_parameters(config, g.unit);
        check_memory(config, g.derived, available_memory_bytes());
        return g;
    } catch (const Error& e) {
        throw Error("case file " + config.path + ": " + e.what());
    }
}

void check_memory(const CaseConfig& config, DerivedParameters& derived, std::optional<double> available) {
    // The launcher starts capsim's fluid on this host whatever the transport (a tcp host that is not loopback
    // only makes the endpoints reachable from elsewhere): its memory is this machine's. Another program in
    // [fluid] command may run anywhere and allocate anything: not judged.
    if (!config.fluid.command.empty() || !available) {
        return;
    }
    const double gib = 1024.0 * 1024.0 * 1024.0;
    const double need = derived.fluid_memory_bytes;
    char text[512];
    std::snprintf(
        text, sizeof text,
        "the fluid needs %.3g GiB for its lattice (%.4g million nodes, %.0f bytes each), and this machine "
        "has %.3g GiB available now (MemAvailable)",
        need / gib, (derived.coarse_cells + derived.fine_cells) / 1e6, derived.fluid_bytes_per_node,
        *available / gib);
    CAPSIM_VERIFY(need <= *available,
                  text << ": lower numerics.radius or flow.box, or run the fluid on a larger "
                          "host (transport.kind = \"tcp\")");
    if (need > 0.5 * *available) {
        derived.warnings.push_back(std::string(text) +
                                   ": more than half of it; the run may swap or be killed");
    }
}

membrane::TriangleMesh place_in_box(const membrane::TriangleMesh& unit, const DerivedParameters& derived) {
    membrane::TriangleMesh placed = unit;
    const double centre[3] = {derived.nx / 2.0, derived.ny / 2.0, derived.nz / 2.0};
    for (std::size_t i = 0; i < placed.nodes.size(); ++i) {
        placed.nodes[i] = centre[i % 3] + derived.radius * unit.nodes[i];
    }
    return placed;
}

protocol::Conventions expected_conventions(const CaseConfig& config, const std::string& role) {
    protocol::Conventions conventions;
    conventions.kernel = role == "fluid" ? config.numerics.kernel : "none";
    return conventions;
}

protocol::Message membrane_setup(const CaseConfig& config, const DerivedParameters& derived,
                                 const membrane::TriangleMesh& reference, std::int64_t start_step) {
    protocol::MembraneSetup setup;
    setup.node_count = static_cast<std::int64_t>(reference.node_count());
    setup.topology_hash = membrane::topology_hash_text(reference);
    setup.start_step = start_step;
    setup.threads = config.numerics.membrane_threads;
    setup.law = config.capsule.law;
    setup.modulus_E = derived.modulus_E;
    setup.area_ratio_C = config.capsule.C;
    if (config.membrane_solver.solver == "spring-network") {
        // The reduced moduli of the case in lattice units: G_s from the law, a the capsule's radius.
        const double G_s =
            membrane::make_law(config.capsule.law, {derived.modulus_E, config.capsule.C})->shear_modulus();
        const double a = derived.radius;
        const MembraneSolverConfig& s = config.membrane_solver;
        setup.bending_modulus = s.bending * G_s * a * a;
        setup.global_area_modulus = s.global_area_modulus * G_s;
        setup.volume_modulus = s.volume_modulus * G_s / a;
        setup.spring_x0 = s.spring_x0;
    }
    setup.reference_nodes = reference.nodes;
    setup.triangles = reference.triangles;
    return setup.write();
}

protocol::Message fluid_setup(const CaseConfig& config, const DerivedParameters& derived,
                              const membrane::TriangleMesh& reference, std::int64_t start_step) {
    protocol::FluidSetup setup;
    setup.node_count = static_cast<std::int64_t>(reference.node_count());
    setup.topology_hash = membrane::topology_hash_text(reference);
    setup.start_step = start_step;
    setup.threads = config.numerics.fluid_threads;
    setup.nx = derived.nx;
    setup.ny = derived.ny;
    setup.nz = derived.nz;
    setup.tau = config.numerics.tau;
    setup.shear_rate = derived.shear_rate;
    setup.ib_kernel = config.numerics.kernel;
    setup.work_ahead = config.numerics.fluid_works_ahead;
    if (config.numerics.precision != protocol::default_population_precision) {
        setup.precision = config.numerics.precision;
    }
    if (derived.refined) {
        const double lo = derived.refinement_lower;
        const double hi = derived.refinement_upper;
        setup.refinement_box = std::array<double, 6>{lo, lo, lo, hi, hi, hi}; // lower corner, upper corner
    }
    return setup.write();
}

} // namespace capsim::coupler
