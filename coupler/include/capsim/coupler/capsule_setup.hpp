#pragma once
// From a validated case to what the coupler hands out in the handshake: the reference mesh placed in the
// box, and the setup messages of the membrane and the fluid (protocol/PROTOCOL.md §6-§7).

#include "capsim/coupler/case_config.hpp"
#include "capsim/coupler/derived_parameters.hpp"
#include "capsim/membrane/mesh.hpp"
#include "capsim/protocol/message.hpp"
#include "capsim/protocol/session.hpp"

namespace capsim::coupler {

/// The unstressed capsule of `config` in units of a, centred at the origin (sphere, oblate spheroid of
/// eq. 3, or the mesh file), validated as a closed outward-oriented surface.
membrane::TriangleMesh make_unit_capsule(const CaseConfig& config);

/// The unit capsule of a case and its derived numbers. A problem found here (a mesh file that cannot be
/// read, a refinement box that does not fit, a run no machine can finish) is refused naming the case file.
struct CaseGeometry {
    membrane::TriangleMesh unit;
    DerivedParameters derived;
};
CaseGeometry prepare_case(const CaseConfig& config);

/// Refuses a case whose fluid would need more memory than `available` (bytes; nothing: unknown, no check),
/// naming both and what to change, before anything is allocated; warns in `derived` above half of it. For
/// capsim's own fluid, which the launcher starts on this host over any transport; a fluid of another program
/// ([fluid] command) is not judged.
void check_memory(const CaseConfig& config, DerivedParameters& derived, std::optional<double> available);

/// `unit` scaled by a and moved to the centre of the box of `derived`, in fine lattice units.
membrane::TriangleMesh place_in_box(const membrane::TriangleMesh& unit, const DerivedParameters& derived);

/// The conventions the coupler expects of each role: the fluid must offer the case's kernel.
protocol::Conventions expected_conventions(const CaseConfig& config, const std::string& role);

protocol::Message membrane_setup(const CaseConfig& config, const DerivedParameters& derived,
                                 const membrane::TriangleMesh& reference, std::int64_t start_step);
protocol::Message fluid_setup(const CaseConfig& config, const DerivedParameters& derived,
                              const membrane::TriangleMesh& reference, std::int64_t start_step);

} // namespace capsim::coupler
