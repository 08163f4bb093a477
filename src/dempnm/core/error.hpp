#pragma once
// The error types of dempnm. Bad input (file, config key, command-line value) throws InputError with a
// message naming where, what was found and what was expected; the CLI prints it and exits non-zero.
#include <stdexcept>
#include <string>

namespace dempnm {

/// Bad input: a file, a configuration key or a command-line value. The message names the place
/// (file:line or key), the value found and what was expected.
class InputError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// A computation that cannot go on (e.g. a non-finite force, a degenerate triangulation); the message
/// names the stage and the entity (particle id, step).
class NumericalError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

} // namespace dempnm
