// Single-node harness: build one registered node, feed it packets, read what it emits.
// No graph file, no scheduler; used by node tests.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "affordflow/engine/registry.h"

namespace affordflow {

class NodeHarness {
 public:
  /// Throws std::invalid_argument for an unknown type or parameters the loader would reject.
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
  bool ended() const { return ended_; }
  const NodeTypeInfo& info() const { return *info_; }

 private:
  class Context;
  const NodeTypeInfo* info_;
  std::unique_ptr<Node> node_;
  NodeEnvironment env_;
  std::vector<Packet> current_;
  std::vector<std::vector<Packet>> collected_;
  std::vector<std::vector<Packet>> outputs_;
  int64_t ts_ = 0;
  bool ended_ = false;
};

}  // namespace affordflow
