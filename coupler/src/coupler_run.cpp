#include "capsim/coupler/coupler_run.hpp"

#include "capsim/core/error.hpp"
#include "capsim/core/stop_signal.hpp"
#include "capsim/coupler/capsule_diagnostics.hpp"
#include "capsim/coupler/capsule_setup.hpp"
#include "capsim/coupler/derived_parameters.hpp"
#include "capsim/coupler/integrator.hpp"
#include "capsim/coupler/progress.hpp"
#include "capsim/coupler/run_outputs.hpp"
#include "capsim/membrane/diagnostics.hpp"
#include "capsim/membrane/fem.hpp"
#include "capsim/membrane/law.hpp"
#include "capsim/protocol/session.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <numbers>
#include <optional>
#include <sstream>

namespace capsim::coupler {

namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

/// BGK's compressibility error grows as Ma^2; past this the run is stopped (DESIGN §7 guards). Healthy
/// capsule runs stay near the wall Mach number, a few hundredths.
constexpr double max_mach_allowed = 0.3;

double seconds_between(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
}

/// The address the coupler binds for `role`, and the one a participant connects to.
std::pair<std::string, std::string> endpoint_for(const TransportConfig& t, const fs::path& run_dir,
                                                 const std::string& role) {
    if (t.kind == "ipc") {
        const std::string address = "ipc://" + (run_dir / "ipc" / (role + ".sock")).string();
        return {address, address};
    }
    const int offset = role == "membrane" ? 0 : 1;
    const std::string port = t.port == 0 ? "*" : std::to_string(t.port + offset);
    return {"tcp://" + t.host + ":" + port, ""};
}

std::string connect_address(const std::string& bound) {
    // A wildcard host cannot be connected to; the participants on this host use loopback.
    const std::string any = "tcp://0.0.0.0:";
    return bound.rfind(any, 0) == 0 ? "tcp://127.0.0.1:" + bound.substr(any.size()) : bound;
}

void write_text(const fs::path& path, const std::string& text) {
    std::ofstream out(path);
    out << text;
    CAPSIM_VERIFY(out.good(), "cannot write " << path.string());
}

void verify_finite(std::span<const double> values, const char* what, std::int64_t step) {
    for (std::size_t i = 0; i < values.size(); ++i) {
        CAPSIM_VERIFY(std::isfinite(values[i]), what << " of node " << i / 3 << " (component " << i % 3
                                                     << ") is " << values[i] << " at step " << step);
    }
}

/// Per-step time split (DESIGN §2): what the participants report as their own compute time, the rest of
/// each round trip (messages, waiting), and the coupler's own work.
struct StepTimes {
    double membrane = 0, fluid = 0, exchange = 0, coupler = 0;
    std::int64_t steps = 0;

    std::string report() const {
        const double total = membrane + fluid + exchange + coupler;
        char text[512];
        const auto ms = [&](double s) {
            return 1e3 * s / static_cast<double>(std::max<std::int64_t>(steps, 1));
        };
        const auto pct = [&](double s) { return total > 0 ? 100.0 * s / total : 0.0; };
        std::snprintf(text, sizeof text,
                      "time per step: %.3f ms = membrane %.3f ms (%.1f%%) + fluid %.3f ms (%.1f%%) + "
                      "exchange wait %.3f ms (%.1f%%) + coupler %.3f ms (%.1f%%), over %lld steps",
                      ms(total), ms(membrane), pct(membrane), ms(fluid), pct(fluid), ms(exchange),
                      pct(exchange), ms(coupler), pct(coupler), static_cast<long long>(steps));
        return text;
    }
};

std::string theory_line(const CaseConfig& c) {
    if (c.capsule.shape != "sphere") {
        return {};
    }
    char text[256];
    // Barthes-Biesel & Rallison (1981), in the paper's E: NH D = 25 G / 4; SK D = G (5/2)(2 + 3C)/(1 + 2C).
    const double D = c.capsule.law == "skalak"
                         ? c.capsule.G * 2.5 * (2 + 3 * c.capsule.C) / (1 + 2 * c.capsule.C)
                         : 6.25 * c.capsule.G;
    std::snprintf(text, sizeof text,
                  "small-deformation theory (Barthes-Biesel & Rallison): D = %.4f, theta -> 45 deg as G -> 0",
                  D);
    return text;
}

} // namespace

struct CouplerRun::Impl {
    CaseConfig config;
    fs::path run_dir;
    membrane::TriangleMesh reference;
    DerivedParameters derived;
    std::unique_ptr<membrane::FiniteElementMembrane> fem; // for diagnostics (stretches), never for forces
    std::unique_ptr<NodeIntegrator> integrator;

    Impl(CaseConfig c, fs::path dir)
        : config(std::move(c))
        , run_dir(std::move(dir)) {
        const auto unit = make_unit_capsule(config);
        derived = derive_parameters(config, unit.node_count(), unit.triangle_count());
        reference = place_in_box(unit, derived);
        fem = std::make_unique<membrane::FiniteElementMembrane>(
            reference, membrane::make_law(config.capsule.law, {derived.modulus_E, config.capsule.C}));
        integrator = make_integrator(config.numerics.integrator);
    }

    std::vector<std::pair<std::string, double>> numbers() const {
        const auto& d = derived;
        return {{"radius", d.radius},
                {"nx", d.nx},
                {"ny", d.ny},
                {"nz", d.nz},
                {"tau", config.numerics.tau},
                {"nu", d.nu},
                {"shear_rate", d.shear_rate},
                {"modulus_E", d.modulus_E},
                {"Re", d.Re},
                {"G", d.G},
                {"C", config.capsule.C},
                {"aspect_ratio", config.capsule.aspect_ratio},
                {"wall_speed", d.wall_speed},
                {"max_mach", d.max_mach},
                {"steps", static_cast<double>(d.steps)},
                {"node_count", static_cast<double>(d.node_count)},
                {"triangle_count", static_cast<double>(d.triangle_count)},
                {"box", config.flow.box}};
    }

    std::vector<std::pair<std::string, std::string>> texts(const protocol::ParticipantIdentity& m,
                                                           const protocol::ParticipantIdentity& f) const {
        return {{"case", config.name},
                {"law", config.capsule.law},
                {"shape", config.capsule.shape},
                {"integrator", config.numerics.integrator},
                {"membrane_solver", m.solver + " " + m.version},
                {"fluid_solver", f.solver + " " + f.version},
                {"theta_unit", "radian"},
                {"units", "fine lattice: dx = dt = rho0 = 1"}};
    }

    protocol::CouplerLink bind(const std::string& role, const protocol::EndpointOptions& options,
                               const std::string& command) {
        const auto [bind_at, _] = endpoint_for(config.transport, run_dir, role);
        protocol::Endpoint endpoint = protocol::Endpoint::bind(bind_at, role, options);
        // The launcher starts the participants from these files: the address, the case's command (empty:
        // capsim's own), and the receive timeout in seconds (passed to capsim's own participants).
        fs::create_directories(run_dir / "launch");
        std::ostringstream launch;
        launch << connect_address(endpoint.address()) << '\n'
               << command << '\n'
               << config.transport.receive_timeout << '\n';
        write_text(run_dir / "launch" / role, launch.str());
        return protocol::CouplerLink(std::move(endpoint), role);
    }

    int run();
};

CouplerRun::CouplerRun(CaseConfig config, fs::path run_dir)
    : impl_(std::make_unique<Impl>(std::move(config), std::move(run_dir))) {}
CouplerRun::~CouplerRun() = default;

int CouplerRun::run() {
    return impl_->run();
}

int CouplerRun::Impl::run() {
    std::cout << "capsim-coupler: case " << config.name << " (" << config.path << ")\n"
              << describe(derived) << std::flush;
    write_text(run_dir / "derived.txt", describe(derived));
    if (config.transport.kind == "ipc") {
        fs::create_directories(run_dir / "ipc");
        fs::permissions(run_dir / "ipc", fs::perms::owner_all, fs::perm_options::replace);
    }
    protocol::EndpointOptions options;
    options.receive_timeout =
        std::chrono::milliseconds(std::llround(config.transport.receive_timeout * 1000));
    auto membrane = bind("membrane", options, config.membrane.command);
    auto fluid = bind("fluid", options, config.fluid.command);
    protocol::CouplerLink* links[] = {&membrane, &fluid};

    std::optional<RunOutputs> outputs;
    StepTimes times;
    std::optional<DiagnosticRow> last_row;
    std::int64_t n = 0;
    const std::size_t N = reference.node_count();
    std::string failure;
    try {
        membrane.await_hello(expected_conventions("membrane"));
        fluid.await_hello(expected_conventions("fluid"));
        membrane.setup(membrane_setup(config, derived, reference, 0));
        fluid.setup(fluid_setup(config, derived, reference, 0));
        std::cout << "membrane: " << membrane.identity().solver << " " << membrane.identity().version
                  << "; fluid: " << fluid.identity().solver << " " << fluid.identity().version << "\n";
        outputs.emplace(run_dir, numbers(), texts(membrane.identity(), fluid.identity()));

        std::vector<double> X = reference.nodes;
        std::vector<double> area_change(reference.triangle_count());
        CapsuleDiagnostics diagnostics(*fem);
        Progress progress(derived.steps, static_cast<double>(derived.nx) * derived.ny * derived.nz,
                          config.output.progress_interval);
        const bool fluid_output =
            derived.fluid_every > 0 &&
            std::find(fluid.identity().capabilities.begin(), fluid.identity().capabilities.end(), "output") !=
                fluid.identity().capabilities.end();
        for (n = 0; n < derived.steps; ++n) {
            if (stop_requested()) {
                throw protocol::StopRequested("stop signal at step " + std::to_string(n));
            }
            const auto t0 = Clock::now();
            const double time = static_cast<double>(n);
            const double kt = static_cast<double>(n) * derived.shear_rate;
            const bool last = n + 1 == derived.steps;
            const bool surface_due = derived.surface_every > 0 && (n % derived.surface_every == 0 || last);

            protocol::Message to_membrane(protocol::MessageType::step, n, time);
            to_membrane.add_f64("positions", X, 3);
            if (surface_due) {
                to_membrane.set("tensions", 1);
            }
            const protocol::Message from_membrane = membrane.step(to_membrane);
            const auto t1 = Clock::now();
            const auto F = from_membrane.f64("forces", N, 3);
            verify_finite(F, "the membrane force", n);

            protocol::Message to_fluid(protocol::MessageType::step, n, time);
            to_fluid.add_f64("positions", X, 3).add_f64("forces", F, 3);
            const protocol::Message from_fluid = fluid.step(to_fluid);
            const auto t2 = Clock::now();
            const auto U = from_fluid.f64("velocities", N, 3);
            verify_finite(U, "the fluid velocity", n);
            if (from_fluid.has("max_mach")) {
                const double mach = from_fluid.number("max_mach");
                CAPSIM_VERIFY(mach <= max_mach_allowed, "the fluid's Mach number reached "
                                                            << mach << " at step " << n << " (limit "
                                                            << max_mach_allowed
                                                            << "): the lattice Boltzmann solution is no "
                                                               "longer valid; lower flow.Re or capsule.G");
            }

            const double membrane_compute =
                from_membrane.has("compute_seconds") ? from_membrane.number("compute_seconds") : 0.0;
            const double fluid_compute =
                from_fluid.has("compute_seconds") ? from_fluid.number("compute_seconds") : 0.0;
            times.membrane += membrane_compute;
            times.fluid += fluid_compute;
            times.exchange +=
                seconds_between(t0, t1) - membrane_compute + seconds_between(t1, t2) - fluid_compute;

            if (n % config.output.diagnostics_every == 0 || last) {
                DiagnosticRow row = diagnostics.measure(n, kt, X);
                row.energy = from_membrane.has("energy") ? from_membrane.number("energy") : std::nan("");
                row.max_mach = from_fluid.has("max_mach") ? from_fluid.number("max_mach") : std::nan("");
                row.mass_drift =
                    from_fluid.has("mass_drift") ? from_fluid.number("mass_drift") : std::nan("");
                outputs->append(row);
                last_row = row;
            }
            if (n % config.output.flush_every == 0) {
                outputs->flush();
            }
            if (surface_due) {
                membrane::element_area_changes(reference.nodes, X, reference.triangles, area_change);
                const std::span<const double> tensions =
                    from_membrane.has_array("tensions")
                        ? from_membrane.f64("tensions", reference.triangle_count(), 2)
                        : std::span<const double>{};
                outputs->write_surface(n, kt, X, reference.triangles, U, F, tensions, area_change);
            }
            if (fluid_output && ((n + 1) % derived.fluid_every == 0 || last)) {
                const auto file = outputs->fluid_file(n + 1);
                protocol::Message request(protocol::MessageType::output, n + 1, time + 1.0);
                request.set("path", file.string());
                fluid.control(request);
                outputs->add_fluid_file(static_cast<double>(n + 1) * derived.shear_rate, file);
            }
            integrator->advance(X, U);
            verify_finite(X, "the position", n + 1);
            for (auto* link : links) {
                link->endpoint().keep_alive(n);
            }
            times.coupler += seconds_between(t2, Clock::now());
            ++times.steps;
            if (last_row) {
                progress.update(n + 1, last_row->kt, last_row->taylor_D, last_row->inclination);
            }
        }
    } catch (const protocol::StopRequested&) {
        failure = "";
    } catch (const std::exception& e) {
        failure = e.what();
    }
    const bool interrupted = stop_requested();
    if (outputs) {
        try {
            outputs->close();
        } catch (const std::exception& e) {
            std::cerr << "capsim-coupler: closing the diagnostics failed: " << e.what() << '\n';
        }
    }
    if (interrupted) {
        std::cerr << "capsim-coupler: interrupted by signal " << stop_signal() << " at step " << n
                  << "; outputs flushed\n";
        for (auto* link : links) {
            link->shutdown();
        }
        return 128 + stop_signal();
    }
    if (!failure.empty()) {
        std::cerr << "capsim-coupler: error at step " << n << ": " << failure << '\n';
        for (auto* link : links) {
            link->abort("the coupler stopped the run at step " + std::to_string(n) + ": " + failure);
        }
        return 2;
    }
    for (auto* link : links) {
        link->shutdown();
    }
    std::cout << times.report() << '\n';
    write_text(run_dir / "timing.txt", times.report() + "\n");
    if (last_row) {
        char text[256];
        std::snprintf(text, sizeof text,
                      "final: kt = %.4f, D = %.4f (ellipsoid), %.4f (profile); theta = %.2f deg",
                      last_row->kt, last_row->taylor_D, last_row->profile_D,
                      last_row->inclination * 180.0 / std::numbers::pi);
        std::cout << text << '\n';
        if (const auto theory = theory_line(config); !theory.empty()) {
            std::cout << theory << '\n';
        }
    }
    return 0;
}

} // namespace capsim::coupler
