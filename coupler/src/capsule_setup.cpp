#include "capsim/coupler/capsule_setup.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/process.hpp"
#include "capsim/membrane/law.hpp"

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
    const std::string& host = config.transport.host;
    const bool here = config.transport.kind == "ipc" || host == "localhost" || host.rfind("127.", 0) == 0;
    if (!here || !available) {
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
    protocol::Message setup(protocol::MessageType::setup, start_step, static_cast<double>(start_step));
    setup.set("node_count", static_cast<std::int64_t>(reference.node_count()))
        .set("topology_hash", membrane::topology_hash_text(reference))
        .set("law", config.capsule.law)
        .set("modulus_E", derived.modulus_E)
        .set("area_ratio_C", config.capsule.C)
        .set("start_step", start_step)
        .set("threads", config.numerics.membrane_threads);
    if (config.membrane_solver.solver == "spring-network") {
        // The reduced moduli of the case in lattice units: G_s from the law, a the capsule's radius.
        const double G_s =
            membrane::make_law(config.capsule.law, {derived.modulus_E, config.capsule.C})->shear_modulus();
        const double a = derived.radius;
        const MembraneSolverConfig& s = config.membrane_solver;
        setup.set("bending_modulus", s.bending * G_s * a * a)
            .set("global_area_modulus", s.global_area_modulus * G_s)
            .set("volume_modulus", s.volume_modulus * G_s / a)
            .set("spring_x0", s.spring_x0);
    }
    setup.add_f64("reference_nodes", reference.nodes, 3);
    setup.add_i32("triangles", reference.triangles, 3);
    return setup;
}

protocol::Message fluid_setup(const CaseConfig& config, const DerivedParameters& derived,
                              const membrane::TriangleMesh& reference, std::int64_t start_step) {
    protocol::Message setup(protocol::MessageType::setup, start_step, static_cast<double>(start_step));
    setup.set("node_count", static_cast<std::int64_t>(reference.node_count()))
        .set("topology_hash", membrane::topology_hash_text(reference))
        .set("nx", derived.nx)
        .set("ny", derived.ny)
        .set("nz", derived.nz)
        .set("tau", config.numerics.tau)
        .set("shear_rate", derived.shear_rate)
        .set("ib_kernel", config.numerics.kernel)
        .set("start_step", start_step)
        .set("threads", config.numerics.fluid_threads);
    if (config.numerics.fluid_works_ahead) {
        setup.set("work_ahead", 1); // optional: a setup without it asks the fluid not to work ahead
    }
    if (config.numerics.precision != protocol::default_population_precision) {
        setup.set("precision", config.numerics.precision); // optional: a setup without it means double
    }
    if (derived.refined) {
        const double lo = derived.refinement_lower;
        const double hi = derived.refinement_upper;
        const double box[6] = {lo, lo, lo, hi, hi, hi}; // lower corner, upper corner
        setup.add_f64("refinement_box", box, 3);
    }
    return setup;
}

} // namespace capsim::coupler
