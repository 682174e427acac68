// capsim-fluid: serves the fluid role of the capsim protocol (protocol/PROTOCOL.md).
//   capsim-fluid --endpoint ADDRESS [--receive-timeout SECONDS]
#include "capsim/fluid/participant.hpp"
#include "capsim/protocol/participant_main.hpp"

int main(int argc, char** argv) {
    capsim::fluid::FluidParticipant fluid;
    return capsim::protocol::participant_main(argc, argv, "capsim-fluid", fluid);
}
