#include "ddmr/base/interrupt.hpp"

#include <csignal>

#include <signal.h>

namespace ddmr {
namespace {

volatile std::sig_atomic_t g_signal = 0;

extern "C" void record_signal(int sig) {
  if (g_signal == 0) g_signal = sig;  // the first one names the cause
}

}  // namespace

int interrupt_signal() noexcept { return g_signal; }

bool interrupt_requested() noexcept { return g_signal != 0; }

void request_interrupt(int sig) noexcept { g_signal = sig; }

const char* signal_name(int sig) noexcept {
  switch (sig) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    default: return "a signal";
  }
}

struct InterruptScope::Saved {
  struct sigaction int_action {};
  struct sigaction term_action {};
};

InterruptScope::InterruptScope() : saved_(std::make_unique<Saved>()) {
  struct sigaction sa {};
  sa.sa_handler = record_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking read returns, and the run polls the flag
  sigaction(SIGINT, &sa, &saved_->int_action);
  sigaction(SIGTERM, &sa, &saved_->term_action);
}

InterruptScope::~InterruptScope() {
  sigaction(SIGINT, &saved_->int_action, nullptr);
  sigaction(SIGTERM, &saved_->term_action, nullptr);
}

}  // namespace ddmr
