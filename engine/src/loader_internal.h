// What the graph loader's translation units share (internal): limits, name and number checks,
// source positions, the raw declarations read from the files, and the Loader whose passes are
// defined in loader_*.cpp (see loader.cpp for the order in which they run).
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "affordflow/engine/graph.h"
#include "affordflow/engine/registry.h"

namespace affordflow::loader_detail {

inline constexpr size_t kMaxGraphFileBytes = 16u << 20;
inline constexpr size_t kMaxIncludeDepth = 32;
inline constexpr const char* kCommandLine = "<command line>";

std::string join(const std::vector<std::string>& v, const std::string& sep);
/// An identifier: a letter or '_', then letters, digits and '_'.
bool valid_name_part(const std::string& s);
/// Identifiers separated by '/' (the names of included nodes: "AS/node").
bool valid_node_name(const std::string& s);
/// The whole text as a number (an optional leading '+'), or nothing.
std::optional<double> parse_double(const std::string& s);
std::optional<int64_t> parse_int(const std::string& s);
/// Where a YAML node starts in `file` (1-based; 0 when yaml-cpp does not know).
SourceLocation at(const std::string& file, const YAML::Node& n);

/// A parameter value before conversion: a YAML node plus where it came from.
struct RawValue {
  YAML::Node node;
  SourceLocation where;
};

struct Endpoint {
  std::string node, port;
  SourceLocation where;
};

/// A sub-graph's interface port as declared (endpoints already carry the file's prefix).
struct RawPort {
  GraphPort port;
  std::vector<Endpoint> targets;   // inputs
  std::optional<Endpoint> source;  // outputs
};

struct RawInterface {
  std::string file;
  std::vector<RawPort> inputs, outputs;
  const RawPort* input(const std::string& name) const {
    for (const auto& p : inputs)
      if (p.port.name == name) return &p;
    return nullptr;
  }
  const RawPort* output(const std::string& name) const {
    for (const auto& p : outputs)
      if (p.port.name == name) return &p;
    return nullptr;
  }
};

struct RawEdge {
  Endpoint from, to;
  std::optional<size_t> queue_capacity;
  std::optional<QueuePolicy> queue_policy;
  SourceLocation where;
  std::string prefix;  // of the file that declared the edge ("" = the top file)
  // Set when the edge reaches a sub-graph's interface: the declared port, for the type check.
  const RawPort* via_input = nullptr;
  std::string via_label;  // "AS.port" as the edge wrote it
};

// ---- the state of the graph-level checks (resolve_edges) -----------------------------------

struct PortRef {
  size_t node;
  int port;
};

/// An input of a node instance: (node index, input index).
using InputKey = std::pair<size_t, int>;

struct ResolvedOutput {
  std::string type;  // "" = unknown (fed by nothing)
  PortContract contract;
  bool resolved = false;
};

/// An edge between two declared ports of node instances.
struct Wire {
  PortRef from, to;
  const RawEdge* raw;
};

/// What the passes of resolve_edges() find, each pass reading what the earlier ones found. Holds
/// pointers into its own vectors: it is neither copied nor moved.
struct Resolution {
  std::map<std::string, size_t> index;  // node name -> its index in the graph's nodes
  std::vector<std::string> node_names;  // in declaration order, for hints
  std::vector<const NodeTypeInfo*> infos;
  std::vector<NodeDecl> decls;  // each instance's own declaration
  std::vector<Wire> wires;
  // Inputs fed by an interface input from outside (the top file's, or an unfed sub-graph's).
  std::map<InputKey, const RawPort*> external;
  std::set<InputKey> interface_targets;  // inputs an included file's fed interface input reaches
  std::map<InputKey, std::vector<const Wire*>> feeding;  // the wires into each input
  std::vector<std::vector<size_t>> adj;                  // node -> the nodes it feeds
  std::vector<bool> cyclic;
  std::vector<std::vector<ResolvedOutput>> outputs;  // per node, per output

  Resolution() = default;
  Resolution(const Resolution&) = delete;
  Resolution& operator=(const Resolution&) = delete;

  /// The first wire into an input, or null.
  const Wire* source_of(size_t node, int port) const {
    auto it = feeding.find({node, port});
    return it == feeding.end() ? nullptr : it->second.front();
  }
};

/// Loads one top file and everything it includes into a Graph, collecting diagnostics. One
/// Loader loads one graph.
class Loader {
 public:
  explicit Loader(const std::vector<Override>& overrides);  // loader_includes.cpp

  LoadResult load(const std::optional<std::string>& text, const std::string& file);

 private:
  using Scope = std::map<std::string, YAML::Node>;

  // ---- loader_yaml.cpp: text, YAML and keys
  void error(const SourceLocation& where, std::string code, std::string message,
             std::string hint = "");
  /// Checks a map's keys against the allowed set; reports unknown ones with the nearest name.
  void check_keys(const std::string& file, const YAML::Node& map,
                  const std::vector<std::string>& allowed, const std::string& what);
  std::optional<std::string> read_file(const std::string& path, const SourceLocation& ref);
  /// Rejects bytes no YAML text holds (NUL, most control characters) with their position.
  bool check_text(const std::string& text, const std::string& file);
  /// The document's root map, or nothing (reported) for a syntax error, an empty file or a
  /// document that is not a map.
  std::optional<YAML::Node> parse_document(const std::string& text, const std::string& file);

  // ---- loader_includes.cpp: documents, includes, graph parameters, ${name}, --set
  void load_document(const std::optional<std::string>& given_text, const std::string& file,
                     const std::string& prefix, const std::map<std::string, RawValue>& include_args,
                     std::optional<SourceLocation> include_site);
  /// The document's graph parameters: its defaults, an include's arguments, then --set.
  Scope load_params(const YAML::Node& params, const std::string& file, bool top,
                    const std::map<std::string, RawValue>& include_args);
  Scope declare_params(const YAML::Node& params, const std::string& file, bool top);
  void apply_include_args(Scope& scope, const std::vector<std::string>& names,
                          const std::string& file,
                          const std::map<std::string, RawValue>& include_args);
  void apply_graph_overrides(Scope& scope, const std::vector<std::string>& names);
  void load_includes(const YAML::Node& inc, const std::string& file, const std::string& dir,
                     const std::string& prefix, const Scope& scope);
  /// The file an include names, or nothing (reported) when it is missing, closes a cycle or
  /// nests too deep.
  std::optional<std::string> include_path(const YAML::Node& f, const std::string& file,
                                          const std::string& dir, const Scope& scope);
  /// Replaces ${name} references in a scalar with graph parameters of the document's scope.
  /// A scalar that is exactly "${name}" takes the parameter's YAML value (which may be a list).
  std::optional<YAML::Node> substitute(const YAML::Node& value, const Scope& scope,
                                       const std::string& file);
  void unknown_reference(const std::string& name, const Scope& scope, SourceLocation where);
  void check_unused_overrides();

  // ---- loader_nodes.cpp: nodes and their parameters
  void load_nodes(const YAML::Node& nodes, const std::string& file, const std::string& dir,
                  const std::string& prefix, const Scope& scope);
  /// on_error and process.
  void load_node_options(const YAML::Node& body, const std::string& file, const Scope& scope,
                         GraphNode& node);
  void load_node_params(const NodeTypeInfo& info, GraphNode& node, const YAML::Node& params,
                        const std::string& file, const Scope& scope,
                        const SourceLocation& node_where);
  /// The parameters a node's 'params' map gives, substituted; false when one was refused.
  bool read_node_params(const NodeTypeInfo& info, const std::string& node,
                        const std::vector<std::string>& names, const YAML::Node& params,
                        const std::string& file, const Scope& scope,
                        std::map<std::string, RawValue>& raw);
  /// --set node.param=value over the file's values; false when one names no parameter.
  bool apply_node_overrides(const NodeTypeInfo& info, const std::string& node,
                            const std::vector<std::string>& names,
                            std::map<std::string, RawValue>& raw);
  std::optional<ParamValue> convert(const ParamInfo& info, const YAML::Node& node,
                                    const SourceLocation& where, const std::string& label);

  // ---- loader_interface.cpp: inputs:/outputs: and the wiring through them
  void load_interface(const YAML::Node& root, const std::string& file, const std::string& prefix,
                      bool top);
  void load_interface_ports(const YAML::Node& ports, const std::string& file,
                            const std::string& prefix, bool inputs, std::vector<RawPort>& out);
  /// One declared port, or nothing (reported).
  std::optional<RawPort> load_interface_port(const YAML::Node& key, const YAML::Node& body,
                                             const std::string& file, const std::string& prefix,
                                             bool inputs, const std::string& label,
                                             const std::vector<std::string>& type_names);
  bool load_port_targets(const YAML::Node& key, const YAML::Node& body, const std::string& file,
                         const std::string& prefix, const std::string& label, RawPort& rp);
  bool load_port_source(const YAML::Node& key, const YAML::Node& body, const std::string& file,
                        const std::string& prefix, const std::string& label, RawPort& rp);
  /// The interface an endpoint names ("AS.port" with AS an include that declares one), or null.
  const RawInterface* interface_of(const Endpoint& ep) const;
  void interface_port_error(const Endpoint& ep, const RawInterface& iface, bool want_output);
  /// An edge that names a node inside an included file that declares an interface must go
  /// through that interface; reports it and returns true when it does not.
  bool bypasses_interface(const Endpoint& ep, const std::string& edge_prefix);
  /// The inner inputs an edge's 'to' reaches (through nested interfaces).
  std::vector<Endpoint> expand_to(const Endpoint& ep, int depth = 0);
  /// The inner output an edge's 'from' names (through nested interfaces).
  std::optional<Endpoint> expand_from(const Endpoint& ep, int depth = 0);
  /// Wires the edges through the sub-graphs' interfaces into edges_ (node to node).
  void expand_edges();
  void check_unfed_interface_inputs();
  /// The top file's interface as the resolved graph states it: node to node.
  void state_top_interface();

  // ---- loader_edges.cpp: edges, endpoints, fan-in, unconnected inputs, cycles
  std::optional<Endpoint> parse_endpoint(const YAML::Node& n, const std::string& file,
                                         const std::string& prefix, const char* role);
  void load_edges(const YAML::Node& edges, const std::string& file, const std::string& prefix);
  /// The graph-level checks over all files, then the graph's edges.
  void resolve_edges();
  void declare_instances(Resolution& r);
  std::optional<size_t> find_edge_node(const Resolution& r, const Endpoint& ep);
  void wire_edges(Resolution& r);
  void attach_interface_inputs(Resolution& r);
  void check_fan_in(Resolution& r);
  void check_unconnected_inputs(const Resolution& r);
  void find_cycles(Resolution& r);
  void report_cycles(const std::vector<std::vector<size_t>>& adj, std::vector<bool>& cyclic);
  void port_error(const Endpoint& ep, const NodeTypeInfo& info, const NodeDecl& d,
                  bool want_output);
  void add_graph_edges(const Resolution& r);

  // ---- loader_contracts.cpp: types and contracts, processes
  /// Types and contracts of every output, in topological order.
  void resolve_output_types(Resolution& r);
  ResolvedOutput resolve_output(const Resolution& r, size_t u, size_t k) const;
  /// Does what `a` carries (type, frame, fields) satisfy what `b` takes? Reports and returns
  /// false when it does not.
  bool check_feed(const ResolvedOutput& out, const std::string& in_type,
                  const PortContract& in_contract, const std::string& a, const std::string& b,
                  const std::string& b_kind, const SourceLocation& where,
                  const std::string& lead = "edge ");
  void check_edge_contracts(const Resolution& r);
  /// Interface outputs against what their sources carry.
  void check_interface_outputs(const Resolution& r);
  /// Edges between processes: their type needs a codec of the transport.
  void check_process_crossings(const Resolution& r);

  std::map<std::string, YAML::Node> graph_overrides_;
  std::map<std::string, std::map<std::string, YAML::Node>> node_overrides_;
  std::set<std::string> used_node_overrides_;
  std::vector<Diagnostic> diags_;
  std::vector<std::string> include_stack_;
  std::map<std::string, SourceLocation> node_where_;
  std::vector<RawEdge> raw_edges_;
  std::map<std::string, RawInterface> interfaces_;       // by include name ("" = the top file)
  std::map<std::string, SourceLocation> include_where_;  // by include name: its 'as:'
  std::vector<RawEdge> edges_;                           // raw_edges_ wired through the interfaces
  std::set<std::pair<std::string, std::string>> fed_inputs_;  // (include, input) with an edge
  Graph graph_;
};

}  // namespace affordflow::loader_detail
