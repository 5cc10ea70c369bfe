// The simulator as a DDS service (`affordflow sim serve`) and its client.
//
// Topics (reliable, transient-local, keep-last 1024; affordflow_msgs, schemas/affordflow_msgs.idl):
//   rt/affordflow/sim/request  ActionRequest     client -> the server named in the request
//   rt/affordflow/sim/result   ActionResult      server -> clients (each keeps its own ids)
//   rt/affordflow/sim/servers  SimServerStatus   every server's heartbeat, 4 per second
//
// Servers are stateless and the simulator is deterministic, so a request gives the same answer
// from any server: the client sends each request to a live server with room in its window,
// re-sends the requests of a server it has not heard from for server_timeout_s to another (same
// correlation id), keeps the first answer per id and drops the others (counted). Malformed
// samples, requests for other servers and answers to other clients are dropped and counted.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "affordflow/dds/participant.h"
#include "affordflow/engine/status.h"
#include "affordflow/sim/remote.h"

namespace affordflow::dds {

inline constexpr const char* kSimRequestTopic = "rt/affordflow/sim/request";
inline constexpr const char* kSimResultTopic = "rt/affordflow/sim/result";
inline constexpr const char* kSimStatusTopic = "rt/affordflow/sim/servers";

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

/// `affordflow sim serve`: `workers` servers, each its own process (named NAME/0 ...; with one
/// worker, this process and NAME), until SIGINT or SIGTERM (or `stop` becomes true). Returns the
/// exit code: 0 after a requested stop, 1 when a server could not start or a worker failed.
int serve_simulator(const SimServerOptions& options, int workers,
                    const std::atomic<bool>* stop = nullptr);

struct SimClientStats {
  uint64_t sent = 0;        ///< requests written (re-sends included)
  uint64_t resent = 0;      ///< requests re-sent after their server went silent or timed out
  uint64_t results = 0;     ///< first answers
  uint64_t duplicates = 0;  ///< later answers to an id already answered (dropped)
  uint64_t foreign = 0;     ///< answers to other clients (dropped)
  uint64_t malformed = 0;   ///< undecodable samples (dropped)
  size_t servers = 0;       ///< servers alive now
};

/// The client: a sim::RemoteExecutor over the servers of one domain.
class SimClient : public sim::RemoteExecutor {
 public:
  /// Requests in flight per server worker when options.window is 0.
  static constexpr int kDefaultWindow = 4;
  static std::unique_ptr<SimClient> create(const sim::RemoteOptions& options, Status* status);
  ~SimClient() override;
  SimClient(const SimClient&) = delete;
  SimClient& operator=(const SimClient&) = delete;

  uint64_t submit(const sim::RemoteAction& action) override;
  sim::ActionResult wait(uint64_t ticket) override;
  std::string summary() const override;
  SimClientStats stats() const;

 private:
  struct Impl;
  explicit SimClient(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace affordflow::dds
