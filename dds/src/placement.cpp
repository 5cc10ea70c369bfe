#include "affordflow/dds/placement.h"

#include <algorithm>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "affordflow/engine/registry.h"

namespace affordflow::dds {

namespace {

std::string sanitize(const std::string& s) {
  std::string out;
  for (char c : s) out += std::isalnum(static_cast<unsigned char>(c)) || c == '_' ? c : '_';
  return out.empty() ? "_" : out;
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

}  // namespace

std::string edge_topic(const Graph& graph, const std::string& run_id, const std::string& node,
                       const std::string& port) {
  return "rt/affordflow/_edge/" + sanitize(graph.name) + "/" + sanitize(run_id) + "/" + node + "/" +
         port;
}

Status graph_for_process(const Graph& graph, const std::string& process, const std::string& run_id,
                         Graph* part) {
  const auto procs = graph.processes();
  if (std::find(procs.begin(), procs.end(), process) == procs.end())
    return Status::Error("the graph has no process '" + process + "' (processes: " + join(procs) +
                         ")");
  const auto& registry = NodeRegistry::instance();
  const NodeTypeInfo* send = registry.find(kEdgeSendType);
  const NodeTypeInfo* receive = registry.find(kEdgeReceiveType);
  if (!send || !receive) return Status::Error("the process edge node types are not registered");

  std::map<std::string, std::string> where;  // node -> process
  for (const auto& n : graph.nodes) where[n.name] = n.process;

  Graph out;
  out.name = graph.name;
  out.description = graph.description;
  out.file = graph.file;
  out.params = graph.params;
  for (const auto& n : graph.nodes)
    if (n.process == process) out.nodes.push_back(n);

  // Outputs that cross: (node, port) -> consuming processes / local targets.
  using Output = std::pair<std::string, std::string>;
  std::map<Output, std::vector<std::string>> remote_readers;  // outputs of this process
  std::map<Output, std::vector<const GraphEdge*>> incoming;   // outputs of other processes
  std::vector<Output> send_order, receive_order;
  for (const auto& e : graph.edges) {
    const std::string& pa = where[e.from_node];
    const std::string& pb = where[e.to_node];
    const Output o{e.from_node, e.from_port};
    if (pa == process && pb == process) {
      out.edges.push_back(e);
    } else if (pa == process) {
      auto& readers = remote_readers[o];
      if (readers.empty()) send_order.push_back(o);
      if (std::find(readers.begin(), readers.end(), pb) == readers.end()) readers.push_back(pb);
    } else if (pb == process) {
      auto& in = incoming[o];
      if (in.empty()) receive_order.push_back(o);
      in.push_back(&e);
    }
  }
  auto type_of = [&](const Output& o) {
    for (const auto& e : graph.edges)
      if (e.from_node == o.first && e.from_port == o.second) return e;
    return GraphEdge{};
  };
  for (const auto& o : send_order) {
    const GraphEdge first = type_of(o);
    GraphNode n;
    n.name = "dds_send:" + o.first + "." + o.second;
    n.type = kEdgeSendType;
    n.process = process;
    n.graph_dir = ".";
    n.where = first.where;
    ParamValues v;
    v["topic"] = edge_topic(graph, run_id, o.first, o.second);
    v["type"] = first.type;
    v["readers"] = static_cast<int64_t>(remote_readers[o].size());
    v["to"] = join(remote_readers[o]);
    n.params = with_defaults(*send, std::move(v));
    GraphEdge e;
    e.from_node = o.first;
    e.from_port = o.second;
    e.to_node = n.name;
    e.to_port = "in";
    e.type = first.type;
    e.where = first.where;
    out.nodes.push_back(std::move(n));
    out.edges.push_back(std::move(e));
  }
  for (const auto& o : receive_order) {
    const auto& edges = incoming[o];
    GraphNode n;
    n.name = "dds_receive:" + o.first + "." + o.second;
    n.type = kEdgeReceiveType;
    n.process = process;
    n.graph_dir = ".";
    n.where = edges.front()->where;
    ParamValues v;
    v["topic"] = edge_topic(graph, run_id, o.first, o.second);
    v["type"] = edges.front()->type;
    v["from"] = where[o.first];
    n.params = with_defaults(*receive, std::move(v));
    for (const GraphEdge* src : edges) {
      GraphEdge e = *src;
      e.from_node = n.name;
      e.from_port = src->type;  // the receiver has one output per codec type, named by the type
      out.edges.push_back(std::move(e));
    }
    out.nodes.push_back(std::move(n));
  }
  *part = std::move(out);
  return Status::Ok();
}

}  // namespace affordflow::dds
