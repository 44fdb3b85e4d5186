// One place that turns Cyclone DDS return codes into typed exceptions with context.
#pragma once

#include <dds/dds.h>

#include <stdexcept>
#include <string>
#include <string_view>

namespace swashplate::transport {

// Any failure of a DDS call. `code()` is the DDS_RETCODE_* value, `what()` names the call and context.
class DdsError : public std::runtime_error {
 public:
  DdsError(dds_return_t code, const std::string& message) : std::runtime_error(message), code_(code) {}
  dds_return_t code() const noexcept { return code_; }

 private:
  dds_return_t code_;
};

class DdsTimeout : public DdsError {
  using DdsError::DdsError;
};
class DdsBadParameter : public DdsError {
  using DdsError::DdsError;
};
class DdsOutOfResources : public DdsError {
  using DdsError::DdsError;
};
class DdsPreconditionNotMet : public DdsError {
  using DdsError::DdsError;
};

// Throws the exception matching `code` when it is negative; returns it otherwise (entity handles
// and counts are positive return values). `what` names the operation, e.g. "create reader 'X'".
dds_return_t check(dds_return_t code, std::string_view what);

}  // namespace swashplate::transport
