#pragma once
// A clean stop on request (Ctrl-C): whoever handles the signal (the CLI's handler, the Python
// module's) calls request_stop(); the long loops call throw_if_stopped() between chunks of steps,
// after anything they must save (the triaxial test writes its checkpoint first), so that the
// stopped run resumes when the same command is run again.
#include <stdexcept>
#include <string>

namespace dempnm {

/// A run stopped on request; the message names the stage and how to resume.
class Interrupted : public std::runtime_error {
  public:
    Interrupted(const std::string& what, int signal) : std::runtime_error(what), signal_(signal) {}
    /// The signal that asked for the stop (SIGINT, SIGTERM), or what request_stop() was given.
    int signal() const { return signal_; }

  private:
    int signal_;
};

/// Ask the running command to stop at its next check; async-signal-safe (lock-free atomic).
void request_stop(int signal) noexcept;
/// The signal of the pending request, 0 when none.
int stop_requested() noexcept;
/// Forget a request (before a new run in the same process).
void clear_stop() noexcept;
/// Throw Interrupted naming `stage` when a stop was requested.
void throw_if_stopped(const std::string& stage);

} // namespace dempnm
