// The simulator service's server (topics.h has the protocol).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "affordflow/engine/status.h"

namespace affordflow::sim_service {

struct SimServerOptions {
  int domain = -1;      ///< -1: AFFORDFLOW_DDS_DOMAIN, else 0
  std::string profile;  ///< "": AFFORDFLOW_DDS_PROFILE, else local
  std::string name;     ///< "": hostname:pid
  double heartbeat_s = 0.25;
};

struct SimServerStats {
  uint64_t served = 0;     ///< requests answered (errors included)
  uint64_t errors = 0;     ///< requests answered with an error (unknown tool, bad action ...)
  uint64_t malformed = 0;  ///< samples that could not be decoded
  uint64_t others = 0;     ///< requests addressed to other servers
};

/// One server: a thread that executes the requests addressed to it, one at a time (the
/// simulator serialises its steps within a process: more throughput comes from more processes).
class SimServer {
 public:
  static std::unique_ptr<SimServer> start(const SimServerOptions& options, Status* status);
  ~SimServer();  ///< announces `stopping`, then stops
  SimServer(const SimServer&) = delete;
  SimServer& operator=(const SimServer&) = delete;
  const std::string& name() const;
  SimServerStats stats() const;

 private:
  struct Impl;
  explicit SimServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// `affordflow sim serve`: one server in this process (named options.name, default hostname:pid)
/// until SIGINT or SIGTERM (or `stop` becomes true), with a line on stderr when it starts and
/// stops. Returns the exit code: 0 after a requested stop, 1 when the server could not start.
/// (`--workers N` runs N such processes under the CLI's process supervisor.)
int serve_simulator(const SimServerOptions& options, const std::atomic<bool>* stop = nullptr);

}  // namespace affordflow::sim_service
