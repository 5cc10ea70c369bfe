// Runs a validated graph on a thread pool.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "affordflow/engine/graph.h"

namespace affordflow {

struct InputStats {
  std::string port;
  uint64_t received = 0;
  uint64_t dropped_full = 0;       ///< drop-oldest queue overflow
  uint64_t dropped_unsynced = 0;   ///< same-timestamp alignment discarded a lone packet
  uint64_t dropped_after_end = 0;  ///< arrived after the node could no longer fire
};

struct NodeStats {
  std::string name;
  std::string type;
  uint64_t fired = 0;        ///< process() calls
  uint64_t packets_out = 0;  ///< packets emitted (all outputs)
  uint64_t errors = 0;       ///< failed process() calls (skipped under on_error: skip)
  double busy_s = 0;         ///< time inside open/process/finish
  std::string stage;         ///< the node's last report_progress() stage ("" = none)
  double fraction = 0;       ///< and its fraction done
  std::vector<InputStats> inputs;
  uint64_t packets_in() const;
  uint64_t drops() const;
};

struct RunSummary {
  bool ok = true;
  bool interrupted = false;  ///< stopped by a stop request (SIGINT/SIGTERM)
  std::string error;         ///< first error: node name, type, packet timestamp, message
  double wall_s = 0;
  int threads = 0;
  std::vector<NodeStats> nodes;

  std::string to_json(int indent = 2) const;
  std::string to_table() const;  ///< human-readable per-node table
};

struct RunOptions {
  int threads = 0;  ///< 0 = the number of cores
  std::string run_dir = ".";
  /// Directories outside run_dir that nodes may write to (NodeEnvironment::write_path).
  std::vector<std::string> allowed_write_dirs;
  /// Polled every 50 ms; when it becomes true the run stops cleanly (sources end, queues drain).
  /// When it reaches 2 (a second request), queued packets are dropped and the run ends at once.
  const std::atomic<int>* stop_requests = nullptr;
  /// Called about every `progress_period_s` from the supervising thread.
  std::function<void(const RunSummary&)> progress;
  double progress_period_s = 0.5;
};

/// Builds every node, runs the graph to completion (or stop/error) and returns the summary.
RunSummary run_graph(const Graph& graph, const RunOptions& options);

}  // namespace affordflow
