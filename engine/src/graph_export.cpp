#include <sstream>

#include "affordflow/engine/graph.h"
#include "affordflow/engine/registry.h"

namespace affordflow {

namespace {
std::string yaml_quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        out += c;
    }
  }
  return out + "\"";
}

std::string dot_quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

/// Output port type after same_as resolution, for labels.
std::string edge_type(const Graph& g, const GraphEdge& e) {
  const GraphNode* n = g.find_node(e.from_node);
  if (!n) return "";
  const NodeTypeInfo* info = NodeRegistry::instance().find(n->type);
  if (!info) return "";
  const NodeDecl decl = info->declare(n->params);
  int idx = decl.output_index(e.from_port);
  if (idx < 0) return "";
  const auto& out = decl.outputs()[idx];
  if (out.same_as.empty()) return out.type;
  for (const auto& up : g.edges)
    if (up.to_node == e.from_node && up.to_port == out.same_as) return edge_type(g, up);
  return "";
}
}  // namespace

std::string graph_to_yaml(const Graph& g) {
  std::ostringstream os;
  os << "# Resolved by affordflow: includes expanded, parameters substituted, defaults filled.\n";
  os << "name: " << yaml_quote(g.name) << "\n";
  if (!g.description.empty()) os << "description: " << yaml_quote(g.description) << "\n";
  if (!g.params.empty()) {
    os << "params:\n";
    for (const auto& p : g.params) {
      os << "  " << p.name << ":\n    default: " << p.value << "\n";
      if (!p.doc.empty()) os << "    doc: " << yaml_quote(p.doc) << "\n";
    }
  }
  auto write_ports = [&](const char* key, const std::vector<GraphPort>& ports, bool inputs) {
    if (ports.empty()) return;
    os << key << ":\n";
    for (const auto& p : ports) {
      os << "  " << p.name << ":\n    type: " << p.type << "\n";
      if (!p.contract.frame.empty()) os << "    frame: " << yaml_quote(p.contract.frame) << "\n";
      if (!p.contract.fields.empty()) {
        os << "    fields: [";
        for (size_t i = 0; i < p.contract.fields.size(); ++i)
          os << (i ? ", " : "") << yaml_quote(p.contract.fields[i]);
        os << "]\n";
      }
      if (p.optional) os << "    optional: true\n";
      if (!p.doc.empty()) os << "    doc: " << yaml_quote(p.doc) << "\n";
      if (inputs) {
        os << "    to: [";
        for (size_t i = 0; i < p.targets.size(); ++i) os << (i ? ", " : "") << p.targets[i];
        os << "]\n";
      } else {
        os << "    from: " << p.source << "\n";
      }
    }
  };
  write_ports("inputs", g.inputs, true);
  write_ports("outputs", g.outputs, false);
  os << (g.nodes.empty() ? "nodes: {}\n" : "nodes:\n");  // an empty map reads back as one
  for (const auto& n : g.nodes) {
    os << "  " << n.name << ":\n    type: " << n.type << "\n";
    if (n.on_error == ErrorPolicy::kSkip) os << "    on_error: skip\n";
    if (n.process != kMainProcess) os << "    process: " << n.process << "\n";
    if (!n.params.empty()) {
      os << "    params:\n";
      for (const auto& [k, v] : n.params)
        os << "      " << k << ": " << param_value_text(v) << "\n";
    }
  }
  if (!g.edges.empty()) {
    os << "edges:\n";
    for (const auto& e : g.edges) {
      os << "  - {from: " << e.from_node << "." << e.from_port << ", to: " << e.to_node << "."
         << e.to_port;
      if (e.queue_capacity) os << ", queue: " << *e.queue_capacity;
      if (e.queue_policy) os << ", policy: " << queue_policy_name(*e.queue_policy);
      os << "}\n";
    }
  }
  return os.str();
}

std::string graph_to_dot(const Graph& g) {
  std::ostringstream os;
  os << "digraph " << dot_quote(g.name)
     << " {\n  rankdir=LR;\n  node [shape=box, style=rounded];\n";
  for (const auto& n : g.nodes)
    os << "  " << dot_quote(n.name) << " [label=" << dot_quote(n.name + "\n" + n.type) << "];\n";
  for (const auto& e : g.edges) {
    std::string label = e.from_port + " -> " + e.to_port;
    std::string t = edge_type(g, e);
    if (!t.empty()) label += "\n" + t;
    os << "  " << dot_quote(e.from_node) << " -> " << dot_quote(e.to_node)
       << " [label=" << dot_quote(label) << "];\n";
  }
  os << "}\n";
  return os.str();
}

std::string graph_to_mermaid(const Graph& g) {
  std::ostringstream os;
  os << "flowchart LR\n";
  std::map<std::string, std::string> id;
  for (size_t i = 0; i < g.nodes.size(); ++i) {
    id[g.nodes[i].name] = "n" + std::to_string(i);
    os << "  n" << i << "[\"" << g.nodes[i].name << "<br/><i>" << g.nodes[i].type << "</i>\"]\n";
  }
  for (const auto& e : g.edges) {
    std::string t = edge_type(g, e);
    os << "  " << id[e.from_node] << " -->|\"" << e.from_port << " → " << e.to_port
       << (t.empty() ? "" : " : " + t) << "\"| " << id[e.to_node] << "\n";
  }
  return os.str();
}

}  // namespace affordflow
