#pragma once
// CONTROL: argument checking shared by the implementation files (internal, not part of the API).

#include <cmath>
#include <stdexcept>
#include <string>

namespace swashplate::control::detail {

// Throws std::invalid_argument("control: <what>") unless ok: configuration errors must fail loudly at
// construction, not show up as NaN torque in the middle of a coupled run.
inline void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("control: " + what);
}

inline bool finite(double v) { return std::isfinite(v); }

// Accepts +-inf (an open limit) but not NaN.
inline bool notNan(double v) { return !std::isnan(v); }

}  // namespace swashplate::control::detail
