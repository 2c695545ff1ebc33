// The project's error policy, in one place.
//
// * External input (files, configs, CLI flags) is validated where it enters.
//   A failure throws nmc::InputError whose message names the file, the field
//   and what was expected. The CLI catches it at the top, prints
//   "error: <message>" and exits non-zero.
// * Broken invariants inside the library are programming errors: NMC_CHECK
//   throws nmc::InternalError naming the condition, the file and the line.
//   They are exceptions rather than aborts so that the CLI can still report
//   them cleanly and tests can assert on them.
#ifndef NMC_CORE_CHECK_H_
#define NMC_CORE_CHECK_H_

#include <sstream>
#include <stdexcept>
#include <string>

namespace nmc {

// Bad external input: a file, a field or a flag that does not hold what it
// should. The message is meant for a person and is complete on its own.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A broken invariant inside the library.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

// Throws InputError("<source>: field '<field>': <what>").
[[noreturn]] void ThrowInputError(const std::string& source,
                                  const std::string& field,
                                  const std::string& what);

namespace internal {
[[noreturn]] void CheckFailed(const char* condition, const char* file, int line,
                              const std::string& message);
}  // namespace internal

}  // namespace nmc

// Checks an internal invariant; on failure throws nmc::InternalError that
// names the condition. Extra context can be streamed: NMC_CHECK(x > 0) << x;
// is not supported (keep it simple): use NMC_CHECK_MSG(cond, message).
#define NMC_CHECK(cond)                                                \
  do {                                                                 \
    if (!(cond)) ::nmc::internal::CheckFailed(#cond, __FILE__, __LINE__, \
                                              std::string());          \
  } while (0)

#define NMC_CHECK_MSG(cond, msg)                                       \
  do {                                                                 \
    if (!(cond)) {                                                     \
      std::ostringstream nmc_check_os_;                                \
      nmc_check_os_ << msg;                                            \
      ::nmc::internal::CheckFailed(#cond, __FILE__, __LINE__,          \
                                   nmc_check_os_.str());               \
    }                                                                  \
  } while (0)

#endif  // NMC_CORE_CHECK_H_
