#pragma once

// Precondition and invariant checks, one style everywhere:
//   SGAD_THROW_UNLESS(cond, message)  bad input from a caller, a file or the network:
//                                     throws std::invalid_argument(message), so the caller
//                                     can report it and go on.
//   SGAD_THROW(message)               the same, unconditionally (an unknown name, a bad
//                                     enum value: the branch where input is known bad).
//   SGAD_DEMAND(cond)                 an invariant of our own code: a failure is a bug, so
//                                     it prints the condition and its place and aborts.
// `message` is any expression convertible to std::string. Both are thread-safe.

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace sgad::internal {

/// Throws std::invalid_argument with `message`; used by SGAD_THROW_UNLESS.
[[noreturn]] inline void ThrowInvalid(const std::string& message) {
  throw std::invalid_argument(message);
}

/// Prints a failed invariant and aborts; used by SGAD_DEMAND.
[[noreturn]] inline void DemandFailed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "sgad: invariant '%s' failed at %s:%d\n", condition, file, line);
  std::abort();
}

}  // namespace sgad::internal

/// Throws std::invalid_argument(message) unless `cond` holds (bad input).
#define SGAD_THROW_UNLESS(cond, message)                                      \
  do {                                                                        \
    if (!(cond)) ::sgad::internal::ThrowInvalid(std::string(message));        \
  } while (0)

/// Throws std::invalid_argument(message) (bad input), unconditionally.
#define SGAD_THROW(message) ::sgad::internal::ThrowInvalid(std::string(message))

/// Aborts with the condition and its place unless `cond` holds (a bug).
#define SGAD_DEMAND(cond)                                                     \
  do {                                                                        \
    if (!(cond)) ::sgad::internal::DemandFailed(#cond, __FILE__, __LINE__);   \
  } while (0)
