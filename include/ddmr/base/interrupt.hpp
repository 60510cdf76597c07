// Interrupts (SIGINT, SIGTERM) as a request that a run polls, so that it can stop cleanly.
//
// The handler only records the signal. The solvers do not read it: a run polls its
// RunOptions::stop predicate (sim/run.hpp), which is interrupt_requested by default, after each
// accepted step (or exact interval) and stops with IntegrationStatus::interrupted; the caller then
// removes its temporary files and exits with 128 + the signal number (docs/errors.md).
#pragma once

#include <memory>

namespace ddmr {

/// The number of the first SIGINT or SIGTERM received while an InterruptScope was alive, or 0.
int interrupt_signal() noexcept;

/// True once a SIGINT or SIGTERM was recorded: the default stop predicate of a run.
bool interrupt_requested() noexcept;

/// Records an interrupt as if signal `sig` had arrived (0 clears the record); for tests.
void request_interrupt(int sig) noexcept;

/// The name of a signal number for messages: "SIGINT", "SIGTERM" or, for any other, "a signal".
const char* signal_name(int sig) noexcept;

/// Installs the SIGINT and SIGTERM handlers for its lifetime and restores the previous ones after.
class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

 private:
  struct Saved;
  std::unique_ptr<Saved> saved_;
};

}  // namespace ddmr
