// The processes of a graph run: `affordflow run` starts one child per extra process (itself,
// re-executed with --process NAME), forwards their output line by line prefixed with
// "[NAME] ", collects their exit codes, and stops them all (SIGTERM, then SIGKILL after a
// bounded wait) when one fails, when its own part fails or on a stop request.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <vector>

namespace affordflow::cli {

struct ChildProcess {
  std::string name;
  std::vector<std::string> args;  ///< argv[1..]; argv[0] is this executable
  pid_t pid = -1;
  int out_fd = -1, err_fd = -1;
  std::string out_buf, err_buf;
  bool exited = false;
  int exit_code = -1;       ///< when it exited normally
  int signal = 0;           ///< when a signal ended it
  bool terminated = false;  ///< we sent it SIGTERM
  bool failed() const { return exited && (signal != 0 || exit_code != 0); }
  std::string status_text() const;
};

class Supervisor {
 public:
  /// Starts the children; false (and *error) when one cannot be started (the others are killed).
  bool start(std::vector<ChildProcess> children, std::string* error);
  /// Forwards output and reaps children until all have exited. Every 20 ms: a child that failed
  /// makes it raise *stop_requests to 1 (the caller's own part stops cleanly) and terminate the
  /// others; a new stop request (SIGINT) is forwarded as SIGTERM; stop_others() likewise.
  /// Children still alive `grace` after their SIGTERM are killed.
  void run(std::atomic<int>* stop_requests, std::chrono::milliseconds grace);
  /// The caller's own part failed: stop the children (thread-safe).
  void stop_others() { stop_others_.store(true); }
  const std::vector<ChildProcess>& children() const { return children_; }
  /// The first child that failed, in the order they failed; "" when none.
  const std::string& first_failure() const { return first_failure_; }
  /// A child that was not asked to stop failed.
  bool any_failed() const;

 private:
  void terminate_all(const char* why);
  void drain(ChildProcess& c, bool final);

  std::vector<ChildProcess> children_;
  std::atomic<bool> stop_others_{false};
  std::string first_failure_;
  std::chrono::steady_clock::time_point kill_at_{};
  bool terminating_ = false;
};

}  // namespace affordflow::cli
