// SIGINT and SIGTERM for the whole process: one counter that every long-running command and
// service polls. The first signal asks for a clean stop (sources end, queues drain), a second one
// for an immediate stop, as RunOptions::stop_requests reads it.
#pragma once

#include <atomic>

namespace affordflow {

/// Installs the handlers (once; later calls only return the counter) and returns the counter of
/// SIGINT/SIGTERM signals received since. Raising it asks for a stop as a signal would (the run
/// supervisor does when a child process fails).
std::atomic<int>* install_stop_signals();

/// Signals received since install_stop_signals() (0 before it).
int stop_signals();

}  // namespace affordflow
