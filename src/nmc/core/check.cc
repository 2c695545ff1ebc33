#include "nmc/core/check.h"

namespace nmc {

void ThrowInputError(const std::string& source, const std::string& field,
                     const std::string& what) {
  std::string msg = source;
  if (!field.empty()) msg += ": field '" + field + "'";
  msg += ": " + what;
  throw InputError(msg);
}

namespace internal {
void CheckFailed(const char* condition, const char* file, int line,
                 const std::string& message) {
  std::ostringstream os;
  os << "internal check failed: " << condition << " at " << file << ":"
     << line;
  if (!message.empty()) os << " (" << message << ")";
  throw InternalError(os.str());
}
}  // namespace internal

}  // namespace nmc
