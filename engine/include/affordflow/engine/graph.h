// The resolved graph model: includes expanded, parameters substituted and checked.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "affordflow/engine/diagnostics.h"
#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"

namespace affordflow {

struct GraphNode {
  std::string name;  ///< unique; included nodes are prefixed "include_name/"
  std::string type;
  ParamValues params;  ///< complete (defaults filled), checked against the type's schema
  ErrorPolicy on_error = ErrorPolicy::kStop;
  std::string graph_dir;         ///< directory of the file that declared this node
  std::string process = "main";  ///< the process it runs in (`process:`; default kMainProcess)
  SourceLocation where;
};

/// The process of nodes without a `process:` key (the one `affordflow run` itself runs).
inline constexpr const char* kMainProcess = "main";

struct GraphEdge {
  std::string from_node, from_port, to_node, to_port;
  std::optional<size_t> queue_capacity;  ///< overrides the input's declared capacity
  std::optional<QueuePolicy> queue_policy;
  std::string type;  ///< the port type the edge carries (after same_as resolution)
  SourceLocation where;
};

/// A port of a graph file's interface (`inputs:` / `outputs:`): how an including graph wires the
/// file, and what the file needs fed or gives when it is validated alone.
struct GraphPort {
  std::string name;
  std::string type;  ///< registered port type name
  PortContract contract;
  std::string doc;
  bool optional = false;             ///< inputs: may be left unfed by the including graph
  std::vector<std::string> targets;  ///< inputs: the NODE.PORT inputs it feeds
  std::string source;                ///< outputs: the NODE.PORT output it gives
  SourceLocation where;
};

struct GraphParam {
  std::string name;
  std::string value;  ///< text, after --set
  std::string doc;
};

struct Graph {
  std::string name;
  std::string description;
  std::string file;
  std::vector<GraphParam> params;
  std::vector<GraphPort> inputs;  ///< the top file's interface: fed from outside when included
  std::vector<GraphPort> outputs;
  std::vector<GraphNode> nodes;
  std::vector<GraphEdge> edges;

  const GraphNode* find_node(const std::string& name) const;
  /// The processes the nodes run in: kMainProcess first, then the others in declaration order.
  std::vector<std::string> processes() const;
};

/// What carries edges between processes: the transport (the DDS area registers itself at
/// static-initialisation time) and the port types it has a codec for. The loader rejects an edge
/// between processes whose type is not among them.
struct ProcessTransport {
  std::string name;                     ///< e.g. "DDS"
  std::vector<std::string> port_types;  ///< sorted
};
void register_process_transport(ProcessTransport transport);
/// nullptr when this build has none.
const ProcessTransport* process_transport();

/// --set overrides: "param=value" (graph parameter) or "node.param=value" (node parameter).
struct Override {
  std::string key;
  std::string value;
};
std::optional<Override> parse_override(const std::string& text);

struct LoadResult {
  std::optional<Graph> graph;  ///< set when there are no diagnostics
  std::vector<Diagnostic> diagnostics;
  bool ok() const { return diagnostics.empty() && graph.has_value(); }
};

/// Loads, resolves and validates a graph file. Never throws on bad input.
LoadResult load_graph_file(const std::string& path, const std::vector<Override>& overrides = {});
/// Same, from text; `file` names it in diagnostics and anchors relative includes.
LoadResult load_graph_text(const std::string& text, const std::string& file,
                           const std::vector<Override>& overrides = {});

/// Parameters that name written paths (Constraint::written_path) and lead outside `run_dir` and
/// every directory of `allowed`, as diagnostics at their nodes (code "write-outside-run").
/// Lexical: NodeEnvironment::write_path checks symlinks when the node opens.
std::vector<Diagnostic> check_write_paths(const Graph& graph, const std::string& run_dir,
                                          const std::vector<std::string>& allowed = {});

/// The run directory of a run that names none (`affordflow run` without --out, Python's
/// Graph.run without out=): runs/NAME-YYYYmmdd-HHMMSS in local time, with -2, -3 ... appended
/// when that exists.
std::string default_run_dir(const std::string& graph_name);

/// The resolved graph as YAML (loadable again).
std::string graph_to_yaml(const Graph& graph);
/// Picture sources.
std::string graph_to_dot(const Graph& graph);
std::string graph_to_mermaid(const Graph& graph);

}  // namespace affordflow
