// TEST PHYSICS servers: the split oscillator's two masses and the null-physics pair used by the
// coupling benchmark. They bind solvers/testphysics to the participant runtime.
#pragma once

#include "hub/runtime/server.hpp"

#include <memory>

namespace swashplate::adapters {

std::unique_ptr<runtime::Server> makeOscillatorStructure(const casefile::Case&, const casefile::Participant&);
std::unique_ptr<runtime::Server> makeOscillatorAero(const casefile::Case&, const casefile::Participant&);
std::unique_ptr<runtime::Server> makeNullStructure(const casefile::Case&, const casefile::Participant&);
std::unique_ptr<runtime::Server> makeNullAero(const casefile::Case&, const casefile::Participant&);

// Sensor channels of the oscillator masses, also used by the model catalog for case validation.
std::vector<protocol::Channel> oscillatorStructureChannels();
std::vector<protocol::Channel> oscillatorAeroChannels();

}  // namespace swashplate::adapters
