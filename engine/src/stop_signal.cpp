#include "affordflow/engine/stop_signal.h"

#include <csignal>
#include <mutex>

namespace affordflow {

namespace {

std::atomic<int> g_signals{0};  // lock-free: the handler only increments it

extern "C" void count_stop_signal(int) {
  g_signals.fetch_add(1);
}

}  // namespace

std::atomic<int>* install_stop_signals() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction sa {};
    sa.sa_handler = count_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
  });
  return &g_signals;
}

int stop_signals() {
  return g_signals.load();
}

}  // namespace affordflow
