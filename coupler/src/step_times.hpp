#pragma once
// The coupler's per-step time split (coupler_run.cpp), kept apart from the time loop that fills it.

#include "capsim/core/state_archive.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>

namespace capsim::coupler::detail {

/// Per-step time split (docs/architecture.md, one coupling step): what the participants report as their own
/// compute time, the rest of each round trip (messages, waiting), and the coupler's own work (its outputs and
/// the recording included).
struct StepTimes {
    double membrane = 0, fluid = 0, exchange = 0, coupler = 0;
    double fluid_ib = 0, fluid_lattice = 0, fluid_interface = 0; // parts of fluid, where the fluid says
    bool fluid_parts = false;
    // What the fluid did ahead of its requests, while the coupler and the membrane worked (its
    // ahead_seconds): not in fluid, nor in the total. Not kept in checkpoints: after a restart it covers the
    // steps since.
    double fluid_ahead = 0;
    std::int64_t steps = 0;

    /// Seconds of all steps together.
    double total() const { return membrane + fluid + exchange + coupler; }

    /// The split so far, for checkpoints: a restarted run's timing.txt covers the whole run.
    void serialize(StateArchive& archive) {
        for (auto [name, value] : {std::pair{"membrane", &membrane},
                                   {"fluid", &fluid},
                                   {"exchange", &exchange},
                                   {"coupler", &coupler},
                                   {"fluid_ib", &fluid_ib},
                                   {"fluid_lattice", &fluid_lattice},
                                   {"fluid_interface", &fluid_interface}}) {
            archive.number(std::string("times/") + name, *value);
        }
        archive.flag("times/fluid_parts", fluid_parts);
        archive.integer("times/steps", steps);
    }

    std::string report() const {
        const double total = this->total();
        char text[768];
        const auto ms = [&](double s) {
            return 1e3 * s / static_cast<double>(std::max<std::int64_t>(steps, 1));
        };
        const auto pct = [&](double s) { return total > 0 ? 100.0 * s / total : 0.0; };
        std::snprintf(text, sizeof text,
                      "time per step: %.3f ms = membrane %.3f ms (%.1f%%) + fluid %.3f ms (%.1f%%) + "
                      "exchange wait %.3f ms (%.1f%%) + coupler %.3f ms (%.1f%%), over %lld steps",
                      ms(total), ms(membrane), pct(membrane), ms(fluid), pct(fluid), ms(exchange),
                      pct(exchange), ms(coupler), pct(coupler), static_cast<long long>(steps));
        std::string out = text;
        if (fluid_parts) {
            std::snprintf(
                text, sizeof text,
                "; fluid = immersed boundary %.3f ms (%.1f%%) + lattice %.3f ms (%.1f%%) + interface "
                "%.3f ms (%.1f%%) + other %.3f ms",
                ms(fluid_ib), pct(fluid_ib), ms(fluid_lattice), pct(fluid_lattice), ms(fluid_interface),
                pct(fluid_interface), ms(fluid - fluid_ib - fluid_lattice - fluid_interface));
            out += text;
        }
        if (fluid_ahead > 0) {
            std::snprintf(
                text, sizeof text,
                "; the fluid did %.3f ms of each step ahead of its request, while the coupler and the "
                "membrane worked (not in the total)",
                ms(fluid_ahead));
            out += text;
        }
        return out;
    }
};

} // namespace capsim::coupler::detail
