// The loader's edges: reading them, then the graph-level checks over all files (endpoints,
// fan-in, unconnected required inputs, cycles; the types and contracts are in
// loader_contracts.cpp) and the resolved graph's edges.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <set>

#include "loader_internal.h"

namespace affordflow::loader_detail {

namespace {

/// The strongly connected components that hold a cycle (more than one node, or one node that
/// feeds itself). Iterative Tarjan: graphs may be large, so no deep recursion.
std::vector<std::vector<size_t>> cyclic_components(const std::vector<std::vector<size_t>>& adj) {
  const size_t n = adj.size();
  std::vector<int> idx(n, -1), low(n, 0);
  std::vector<bool> on(n, false);
  std::vector<size_t> stack;
  int counter = 0;
  std::vector<std::vector<size_t>> sccs;
  for (size_t root = 0; root < n; ++root) {
    if (idx[root] >= 0) continue;
    std::vector<std::pair<size_t, size_t>> work{{root, 0}};
    while (!work.empty()) {
      auto& [v, next] = work.back();
      if (next == 0 && idx[v] < 0) {
        idx[v] = low[v] = counter++;
        stack.push_back(v);
        on[v] = true;
      }
      if (next < adj[v].size()) {
        size_t w = adj[v][next++];
        if (idx[w] < 0) {
          work.push_back({w, 0});
        } else if (on[w]) {
          low[v] = std::min(low[v], idx[w]);
        }
        continue;
      }
      if (low[v] == idx[v]) {
        std::vector<size_t> comp;
        size_t w;
        do {
          w = stack.back();
          stack.pop_back();
          on[w] = false;
          comp.push_back(w);
        } while (w != v);
        bool self = std::find(adj[v].begin(), adj[v].end(), v) != adj[v].end();
        if (comp.size() > 1 || self) sccs.push_back(comp);
      }
      size_t done = v;
      work.pop_back();
      if (!work.empty()) low[work.back().first] = std::min(low[work.back().first], low[done]);
    }
  }
  return sccs;
}

/// One cycle inside a component, walked from `start` (preferring the edge back to it): its
/// nodes in order with the first of them repeated at the end.
std::vector<size_t> walk_cycle(const std::vector<std::vector<size_t>>& adj,
                               const std::set<size_t>& members, size_t start) {
  std::vector<size_t> path{start};
  std::map<size_t, size_t> pos{{start, 0}};
  size_t cur = start;
  while (true) {
    size_t nxt = SIZE_MAX;
    for (size_t w : adj[cur])
      if (members.count(w)) {
        nxt = w;
        if (w == start) break;
      }
    if (nxt == SIZE_MAX) return {};
    if (pos.count(nxt)) {
      std::vector<size_t> cycle(path.begin() + static_cast<std::ptrdiff_t>(pos[nxt]), path.end());
      cycle.push_back(nxt);
      return cycle;
    }
    pos[nxt] = path.size();
    path.push_back(nxt);
    cur = nxt;
  }
}

}  // namespace

// ---- reading -------------------------------------------------------------------------------

std::optional<Endpoint> Loader::parse_endpoint(const YAML::Node& n, const std::string& file,
                                               const std::string& prefix, const char* role) {
  if (!n || !n.IsScalar() || n.Scalar().empty()) return std::nullopt;
  const std::string& s = n.Scalar();
  auto dot = s.rfind('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == s.size()) {
    error(at(file, n), "bad-endpoint",
          std::string("edge '") + role + "' must be NODE.PORT, got '" + s + "'");
    return std::nullopt;
  }
  return Endpoint{prefix + s.substr(0, dot), s.substr(dot + 1), at(file, n)};
}

void Loader::load_edges(const YAML::Node& edges, const std::string& file,
                        const std::string& prefix) {
  if (!edges.IsSequence()) {
    error(at(file, edges), "bad-structure", "'edges' must be a list of {from: a.out, to: b.in}");
    return;
  }
  for (const auto& e : edges) {
    if (!e.IsMap()) {
      error(at(file, e), "bad-structure", "an edge must be a map {from: a.out, to: b.in}");
      continue;
    }
    check_keys(file, e, {"from", "to", "queue", "policy"}, "an edge");
    if (!e["from"] || !e["to"]) {
      error(at(file, e), "bad-structure", "an edge needs both 'from' and 'to'");
      continue;
    }
    auto from = parse_endpoint(e["from"], file, prefix, "from");
    auto to = parse_endpoint(e["to"], file, prefix, "to");
    if (!from || !to) {
      if (!from && e["from"] && !e["from"].IsScalar())
        error(at(file, e["from"]), "bad-endpoint", "edge 'from' must be NODE.PORT");
      if (!to && e["to"] && !e["to"].IsScalar())
        error(at(file, e["to"]), "bad-endpoint", "edge 'to' must be NODE.PORT");
      continue;
    }
    RawEdge edge{*from, *to, std::nullopt, std::nullopt, at(file, e), prefix, nullptr, ""};
    if (const YAML::Node q = e["queue"]) {
      auto v = q.IsScalar() ? parse_int(q.Scalar()) : std::nullopt;
      if (!v || *v < 1 || *v > 1'000'000) {
        error(at(file, q), "bad-value", "edge 'queue' must be a whole number in [1, 1000000]");
        continue;
      }
      edge.queue_capacity = static_cast<size_t>(*v);
    }
    if (const YAML::Node p = e["policy"]) {
      if (p.IsScalar() && p.Scalar() == "block") {
        edge.queue_policy = QueuePolicy::kBlock;
      } else if (p.IsScalar() && p.Scalar() == "drop_oldest") {
        edge.queue_policy = QueuePolicy::kDropOldest;
      } else {
        error(at(file, p), "bad-value", "edge 'policy' must be block or drop_oldest");
        continue;
      }
    }
    raw_edges_.push_back(std::move(edge));
  }
}

// ---- graph-level checks --------------------------------------------------------------------

void Loader::resolve_edges() {
  expand_edges();
  Resolution r;
  declare_instances(r);
  wire_edges(r);
  attach_interface_inputs(r);
  check_fan_in(r);
  check_unconnected_inputs(r);
  find_cycles(r);
  resolve_output_types(r);
  check_edge_contracts(r);
  check_interface_outputs(r);
  state_top_interface();
  check_process_crossings(r);
  add_graph_edges(r);
}

/// Each instance's own declaration: its ports may depend on its parameters.
void Loader::declare_instances(Resolution& r) {
  const auto& registry = NodeRegistry::instance();
  for (size_t i = 0; i < graph_.nodes.size(); ++i) {
    r.index[graph_.nodes[i].name] = i;
    r.node_names.push_back(graph_.nodes[i].name);
  }
  for (const auto& n : graph_.nodes) r.infos.push_back(registry.find(n.type));
  for (size_t i = 0; i < graph_.nodes.size(); ++i) {
    r.decls.push_back(r.infos[i]->declare(graph_.nodes[i].params));
    for (const std::string& problem : check_decl(*r.infos[i], r.decls.back()))
      error(graph_.nodes[i].where, "bad-ports", "node '" + graph_.nodes[i].name + "': " + problem,
            "the node's parameters name its ports; each name must be unique");
  }
}

/// The node an edge's endpoint names; reports a node that is not declared at all.
std::optional<size_t> Loader::find_edge_node(const Resolution& r, const Endpoint& ep) {
  auto it = r.index.find(ep.node);
  if (it != r.index.end()) return it->second;
  if (node_where_.count(ep.node)) return std::nullopt;  // declared, already reported
  std::string near = nearest_name(ep.node, r.node_names);
  error(ep.where, "unknown-node", "edge names node '" + ep.node + "', which is not declared",
        near.empty() ? "nodes: " + join(r.node_names, ", ") : "did you mean '" + near + "'?");
  return std::nullopt;
}

/// The edges whose both ends are declared ports, and the wires into each input.
void Loader::wire_edges(Resolution& r) {
  for (const auto& e : edges_) {
    auto a = find_edge_node(r, e.from);
    auto b = find_edge_node(r, e.to);
    if (!a || !b) continue;
    const NodeDecl& da = r.decls[*a];
    const NodeDecl& db = r.decls[*b];
    int out = da.output_index(e.from.port);
    int in = db.input_index(e.to.port);
    bool bad = false;
    if (out < 0) {
      port_error(e.from, *r.infos[*a], da, true);
      bad = true;
    }
    if (in < 0) {
      port_error(e.to, *r.infos[*b], db, false);
      bad = true;
    }
    if (!bad) r.wires.push_back(Wire{{*a, out}, {*b, in}, &e});
  }
  for (const auto& w : r.wires) r.feeding[{w.to.node, w.to.port}].push_back(&w);
}

/// Interface inputs: the top file's feed their targets from outside with the declared type (the
/// file validates alone); an included file's are fed by the including graph's edges. An unfed
/// one is reported at the interface, and inside the sub-graph it stands for its declared type,
/// so that one missing edge does not show as errors in the sub-graph.
void Loader::attach_interface_inputs(Resolution& r) {
  for (const auto& [name, iface] : interfaces_) {
    for (const auto& p : iface.inputs) {
      for (const auto& t0 : p.targets) {
        for (const auto& t : expand_to(t0)) {
          auto it = r.index.find(t.node);
          if (it == r.index.end()) {
            if (!node_where_.count(t.node))
              error(t.where, "unknown-node",
                    "interface input '" + p.port.name + "' feeds node '" + t.node +
                        "', which is not declared");
            continue;
          }
          int in = r.decls[it->second].input_index(t.port);
          if (in < 0) {
            port_error(t, *r.infos[it->second], r.decls[it->second], false);
            continue;
          }
          if (name.empty() || !fed_inputs_.count({name, p.port.name}))
            r.external[{it->second, in}] = &p;
          else
            r.interface_targets.insert({it->second, in});
        }
      }
    }
  }
}

/// An input without fan-in takes one edge.
void Loader::check_fan_in(Resolution& r) {
  for (const auto& [key, ws] : r.feeding) {
    const auto& in = r.decls[key.first].inputs()[key.second];
    if (ws.size() > 1 && !in.fan_in) {
      for (size_t k = 1; k < ws.size(); ++k) {
        const auto& first = ws[0]->raw->from;
        error(ws[k]->raw->where, "input-fed-twice",
              "input '" + graph_.nodes[key.first].name + "." + in.name + "' is fed by '" +
                  ws[k]->raw->from.node + "." + ws[k]->raw->from.port + "' and already by '" +
                  first.node + "." + first.port + "' (line " + std::to_string(first.where.line) +
                  ")",
              "this input takes one edge; add a merge node or remove one edge");
      }
    }
  }
}

/// Every required input needs an edge or an interface input that feeds it.
void Loader::check_unconnected_inputs(const Resolution& r) {
  for (size_t i = 0; i < graph_.nodes.size(); ++i) {
    const auto& ins = r.decls[i].inputs();
    for (size_t k = 0; k < ins.size(); ++k) {
      const InputKey key{i, static_cast<int>(k)};
      if (ins[k].optional || r.feeding.count(key) || r.external.count(key) ||
          r.interface_targets.count(key))
        continue;
      error(graph_.nodes[i].where, "missing-input",
            "input '" + graph_.nodes[i].name + "." + ins[k].name + "' (" + ins[k].type +
                ") has no edge",
            "add an edge {from: SOME_NODE.PORT, to: " + graph_.nodes[i].name + "." + ins[k].name +
                "}");
    }
  }
}

/// The node graph (without repeated edges) and the nodes on a cycle, each cycle reported.
void Loader::find_cycles(Resolution& r) {
  const size_t n = graph_.nodes.size();
  r.adj = std::vector<std::vector<size_t>>(n);
  for (const auto& w : r.wires) r.adj[w.from.node].push_back(w.to.node);
  for (auto& a : r.adj) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  r.cyclic.assign(n, false);
  report_cycles(r.adj, r.cyclic);
}

/// One cycle per strongly connected component is printed, from its first-declared node.
void Loader::report_cycles(const std::vector<std::vector<size_t>>& adj, std::vector<bool>& cyclic) {
  for (const auto& comp : cyclic_components(adj)) {
    std::set<size_t> members(comp.begin(), comp.end());
    for (size_t v : comp) cyclic[v] = true;
    const size_t start = *members.begin();
    std::vector<std::string> names;
    for (size_t v : walk_cycle(adj, members, start)) names.push_back(graph_.nodes[v].name);
    error(graph_.nodes[start].where, "cycle", "the graph has a cycle: " + join(names, " -> "),
          "data must flow one way; remove one of these edges");
  }
}

void Loader::port_error(const Endpoint& ep, const NodeTypeInfo& info, const NodeDecl& d,
                        bool want_output) {
  std::vector<std::string> names;
  if (want_output)
    for (const auto& o : d.outputs()) names.push_back(o.name);
  else
    for (const auto& i : d.inputs()) names.push_back(i.name);
  bool wrong_direction = want_output ? d.input_index(ep.port) >= 0 : d.output_index(ep.port) >= 0;
  std::string hint;
  if (wrong_direction) {
    hint = "'" + ep.port + "' is an " + (want_output ? "input" : "output") +
           "; edges go from an output to an input";
  } else if (std::string near = nearest_name(ep.port, names); !near.empty()) {
    hint = "did you mean '" + near + "'?";
  } else {
    hint = names.empty()
               ? info.name + " has no " + (want_output ? "outputs" : "inputs")
               : std::string(want_output ? "outputs" : "inputs") + ": " + join(names, ", ");
  }
  error(ep.where, "unknown-port",
        "node '" + ep.node + "' (" + info.name + ") has no " + (want_output ? "output" : "input") +
            " '" + ep.port + "'",
        hint);
}

void Loader::add_graph_edges(const Resolution& r) {
  for (const auto& w : r.wires) {
    GraphEdge ge;
    ge.from_node = w.raw->from.node;
    ge.from_port = w.raw->from.port;
    ge.to_node = w.raw->to.node;
    ge.to_port = w.raw->to.port;
    ge.queue_capacity = w.raw->queue_capacity;
    ge.queue_policy = w.raw->queue_policy;
    ge.type = r.outputs[w.from.node][w.from.port].type;
    ge.where = w.raw->where;
    graph_.edges.push_back(std::move(ge));
  }
}

}  // namespace affordflow::loader_detail
