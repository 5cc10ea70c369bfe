// Process placement: the part of a graph that runs in one process, with every edge between
// processes replaced by a DDS topic (a process_edge_send node on the producing side, a
// process_edge_receive node on each consuming side).
//
//   topic     rt/affordflow/_edge/<graph>/<run id>/<from node>/<port>   (reliable, keep-all with
//             a bounded history: back-pressure, nothing lost; the writer waits for every
//             consuming process's reader before its first sample)
//   end       the same name + "/_end": one affordflow_msgs/Record {sent: N} (reliable,
//             transient-local) written after the last sample; the receiver ends its stream once
//             it has N samples, so downstream nodes finish and the run ends.
#pragma once

#include <string>

#include "affordflow/engine/graph.h"
#include "affordflow/engine/status.h"

namespace affordflow::dds {

/// Node types the placement inserts.
inline constexpr const char* kEdgeSendType = "process_edge_send";
inline constexpr const char* kEdgeReceiveType = "process_edge_receive";

/// The DDS topic of the edges leaving output `node.port` in a run.
std::string edge_topic(const Graph& graph, const std::string& run_id, const std::string& node,
                       const std::string& port);

/// The part of `graph` (validated) that runs in `process`. An error when the graph has no such
/// process.
Status graph_for_process(const Graph& graph, const std::string& process, const std::string& run_id,
                         Graph* part);

}  // namespace affordflow::dds
