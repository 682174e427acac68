// capsim-membrane-spring: the membrane role played by a spring network with bending (docs/membrane.md;
// membrane/spring_network.hpp). Chosen in a case with [membrane] solver = "spring-network".
//   capsim-membrane-spring --endpoint ADDRESS [--receive-timeout SECONDS] [--curve-keys FILE]
#include "capsim/membrane/spring_participant.hpp"
#include "capsim/protocol/participant_main.hpp"

int main(int argc, char** argv) {
    capsim::membrane::SpringMembraneParticipant membrane;
    return capsim::protocol::participant_main(argc, argv, "capsim-membrane-spring", membrane);
}
