#pragma once
// Exceptions typed by cause (after PMP's exceptions.h). The command line maps
// InvalidInput, IoError and TopologyError to exit code 1 (bad input) and every
// other exception to exit code 2 (internal error).
#include <stdexcept>
#include <string>

namespace tryon {

/// Base of every exception the project throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A precondition on user input was violated (bad value, malformed file content).
class InvalidInput : public Error {
 public:
  using Error::Error;
};

/// A file could not be opened, read, written or renamed.
class IoError : public Error {
 public:
  using Error::Error;
};

/// A mesh lacks a topological property an algorithm requires (closed, manifold, ...).
class TopologyError : public Error {
 public:
  using Error::Error;
};

/// A numerical method failed (factorisation, non-convergence).
class SolverError : public Error {
 public:
  using Error::Error;
};

/// True for the exceptions that mean "the user's input is wrong" (exit code 1).
bool is_bad_input(const std::exception& e);

namespace internal {
[[noreturn]] void throw_internal(const char* file, int line, const std::string& what);
}  // namespace internal

}  // namespace tryon

/// Internal invariant that must hold whatever the input; failure carries file:line.
#define TRYON_ASSERT(cond, msg)                                            \
  do {                                                                     \
    if (!(cond)) ::tryon::internal::throw_internal(__FILE__, __LINE__, msg); \
  } while (0)
