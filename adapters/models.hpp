// The models this build knows, per role: the one place that maps (role, model) to a server.
// It also answers case validation's questions about a model (hub/case knows no physics).
#pragma once

#include "hub/case/case_validation.hpp"
#include "hub/runtime/server.hpp"

namespace swashplate::adapters {

// Builds the server of a participant; throws std::invalid_argument naming an unknown model.
std::unique_ptr<runtime::Server> makeServer(const casefile::Case&, const casefile::Participant&);

// For cases::validateCase: the sensor channels of a participant's model, or nullopt when the
// model is unknown for its role or its configuration block is not the model's.
std::optional<cases::ModelInfo> modelInfo(const casefile::Participant&);

}  // namespace swashplate::adapters
