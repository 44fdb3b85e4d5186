#include "hub/transport/dds_error.hpp"

#include <fmt/format.h>

namespace swashplate::transport {

dds_return_t check(dds_return_t code, std::string_view what) {
  if (code >= 0) return code;
  const std::string message = fmt::format("DDS: {} failed: {} ({})", what, dds_strretcode(code), code);
  switch (code) {
    case DDS_RETCODE_TIMEOUT:
      throw DdsTimeout(code, message);
    case DDS_RETCODE_BAD_PARAMETER:
      throw DdsBadParameter(code, message);
    case DDS_RETCODE_OUT_OF_RESOURCES:
      throw DdsOutOfResources(code, message);
    case DDS_RETCODE_PRECONDITION_NOT_MET:
      throw DdsPreconditionNotMet(code, message);
    default:
      throw DdsError(code, message);
  }
}

}  // namespace swashplate::transport
