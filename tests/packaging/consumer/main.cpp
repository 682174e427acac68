// Uses the installed capsim::membrane: a sphere mesh, its checks, and a law by name.
#include "capsim/membrane/law.hpp"
#include "capsim/membrane/mesh.hpp"

#include <cstdio>
#include <string>

int main() {
    namespace membrane = capsim::membrane;
    const auto mesh = membrane::make_sphere(membrane::BasePolyhedron::icosahedron, 2, 1.0);
    membrane::verify_closed_surface(mesh);
    const auto law = membrane::make_law("neo-hookean", membrane::LawParameters{.E = 3.0});
    std::printf("sphere: %zu nodes, %zu triangles, %s shear modulus %g\n", mesh.node_count(),
                mesh.triangle_count(), std::string(law->name()).c_str(), law->shear_modulus());
    return 0;
}
