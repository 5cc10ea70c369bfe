// The simulator service's client (topics.h has the protocol).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "affordflow/engine/status.h"
#include "affordflow/sim/remote.h"

namespace affordflow::sim_service {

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
  sim::TableActionResult wait_table(uint64_t ticket) override;
  std::string summary() const override;
  SimClientStats stats() const;

 private:
  struct Impl;
  explicit SimClient(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace affordflow::sim_service
