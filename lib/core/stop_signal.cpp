// Catching SIGINT and SIGTERM as a request to stop, without restarting the system call they interrupt.
#include "core/stop_signal.hpp"

#include <atomic>
#include <csignal>

namespace wh {

namespace {
std::atomic<int> g_stop_signal{0};
extern "C" void record_stop_signal(int sig) { g_stop_signal.store(sig); }
}  // namespace

void catch_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = record_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: an open(2) blocked on a FIFO returns EINTR and sees the request
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

int stop_signal() { return g_stop_signal.load(); }

}  // namespace wh
