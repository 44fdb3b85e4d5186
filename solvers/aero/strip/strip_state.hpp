// The strip library's stateful pieces as state blobs (solvers/state/state_blob.hpp). Each reader
// expects the counts of the model it restores.
#pragma once

#include "solvers/aero/strip/inflow.hpp"
#include "solvers/aero/strip/section.hpp"
#include "solvers/aero/strip/strip_surface.hpp"
#include "solvers/state/state_blob.hpp"

#include <cstddef>

namespace swashplate::strip {

void writeState(state::StateBlobWriter& out, const SectionState& state);
SectionState readSectionState(state::StateBlobReader& in);
void writeState(state::StateBlobWriter& out, const StripSurfaceState& state);
StripSurfaceState readStripSurfaceState(state::StateBlobReader& in, std::size_t stations);
void writeState(state::StateBlobWriter& out, const PittPetersState& state);
PittPetersState readPittPetersState(state::StateBlobReader& in);

}  // namespace swashplate::strip
