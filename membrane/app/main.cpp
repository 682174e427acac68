// capsim-membrane: serves the membrane role of the capsim protocol (protocol/PROTOCOL.md).
//   capsim-membrane --endpoint ADDRESS [--receive-timeout SECONDS]
#include "capsim/membrane/participant.hpp"
#include "capsim/protocol/participant_main.hpp"

int main(int argc, char** argv) {
    capsim::membrane::MembraneParticipant membrane;
    return capsim::protocol::participant_main(argc, argv, "capsim-membrane", membrane);
}
