// Files a case refers to (airfoil tables), read into the case itself. Remote servers receive the
// case only through DDS (RunConfig), never from a file system, so everything they need must travel
// inside it: `swashplate run` and `check` call this after loading and before validating.
#pragma once

#include "hub/case/case_loader.hpp"

namespace swashplate::cases {

// Reads every Case.airfoils[i].path, relative to the folder of loaded.file (absolute paths are
// taken as they are), into its `content`. Also checks that each airfoil has a unique, non-empty
// name and a path, and that `content` was not written by hand. Throws CaseInvalid with every
// problem, each at the line of the field (file, line, path and the OS error for unreadable files).
void inlineReferencedFiles(LoadedCase& loaded);

}  // namespace swashplate::cases
