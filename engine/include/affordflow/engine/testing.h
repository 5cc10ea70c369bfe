// Single-node harness: build one registered node, feed it packets, read what it emits.
// No graph file, no scheduler; used by node tests. Parameters and emitted packets go through the
// same checks as in a graph (resolve_params, emit_problem), so a node that passes here is not
// rejected at run time for them.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <typeindex>
#include <utility>
#include <vector>

#include "affordflow/engine/registry.h"

namespace affordflow {

class NodeHarness {
 public:
  /// Throws std::invalid_argument for an unknown type or parameters the loader would reject,
  /// with the loader's messages (one per line); `env.name` (default: the type) names the node.
  NodeHarness(const std::string& type, ParamValues params = {}, NodeEnvironment env = {});
  ~NodeHarness();

  Status open();
  /// One firing with the given input packets (missing inputs are empty) at timestamp `ts`.
  Status fire(const std::map<std::string, Packet>& inputs, int64_t ts = 0);
  /// Sources: fires until end_of_stream() or `max_firings`.
  Status run_source(size_t max_firings = 1'000'000);
  /// Collect nodes: sets the collected streams, then fires once.
  Status fire_collected(const std::map<std::string, std::vector<Packet>>& streams);
  Status finish();

  const std::vector<Packet>& outputs(const std::string& port) const;
  /// Every report_progress() call so far: (stage, fraction), in order.
  std::vector<std::pair<std::string, double>> progress() const;
  bool ended() const { return ended_; }
  const NodeTypeInfo& info() const { return *info_; }
  /// The declaration for this instance's parameters (ports may depend on them).
  const NodeDecl& decl() const { return decl_; }

 private:
  class Context;
  const NodeTypeInfo* info_;
  NodeDecl decl_;
  std::vector<std::optional<std::type_index>> output_types_;
  std::unique_ptr<Node> node_;
  NodeEnvironment env_;
  std::vector<Packet> current_;
  std::vector<std::vector<Packet>> collected_;
  std::vector<std::vector<Packet>> outputs_;
  int64_t ts_ = 0;
  bool ended_ = false;
  mutable std::mutex progress_mu_;
  std::vector<std::pair<std::string, double>> progress_;
};

}  // namespace affordflow
