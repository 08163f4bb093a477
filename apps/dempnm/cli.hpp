#pragma once
// The command line as a library (dempnm_cli): the executable's main() and the Python module run the
// same commands through it, so that both take the same options, write the same run folders and
// fail with the same messages.
#include <string>
#include <vector>

namespace dempnm::app {

/// Run one command from its arguments, without the program name ({"prepare", "--out", "d", ...}).
/// Errors are thrown: InputError for bad input (the command line's own errors too, with the
/// message the CLI prints), NumericalError, Interrupted (a requested stop), std::exception. --help
/// and --version print and return.
void run_command(const std::vector<std::string>& args);

/// The executable's main: parse argv, run the command, print an error as
/// "dempnm: error: ..." (bad input, exit 2), "dempnm: stopped: ..." (exit 128 + the signal) or
/// "dempnm: failed: ..." (exit 1).
int cli_main(int argc, char** argv);

} // namespace dempnm::app
