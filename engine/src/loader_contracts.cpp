// The loader's type and contract checks: what every output carries (type, frame, fields), found
// in topological order, against what each edge's input, each interface port and the transport
// between processes take.
#include <algorithm>
#include <variant>

#include "loader_internal.h"

namespace affordflow::loader_detail {

namespace {

/// Does what an output carries meet what an interface port declares (type, frame, fields)?
bool conforms(const ResolvedOutput& out, const GraphPort& port) {
  if (!out.type.empty() && out.type != port.type) return false;
  if (!port.contract.frame.empty() && out.contract.frame != port.contract.frame) return false;
  for (const auto& f : port.contract.fields)
    if (std::find(out.contract.fields.begin(), out.contract.fields.end(), f) ==
        out.contract.fields.end())
      return false;
  return true;
}

/// Kahn's order of the nodes; the nodes on a cycle are left out.
std::vector<size_t> topological_order(const std::vector<std::vector<size_t>>& adj) {
  const size_t n = adj.size();
  std::vector<int> indeg(n, 0);
  for (size_t u = 0; u < n; ++u)
    for (size_t v : adj[u]) indeg[v]++;
  std::vector<size_t> order, ready;
  for (size_t u = 0; u < n; ++u)
    if (indeg[u] == 0) ready.push_back(u);
  while (!ready.empty()) {
    size_t u = ready.back();
    ready.pop_back();
    order.push_back(u);
    for (size_t v : adj[u])
      if (--indeg[v] == 0) ready.push_back(v);
  }
  return order;
}

}  // namespace

void Loader::resolve_output_types(Resolution& r) {
  const size_t n = graph_.nodes.size();
  r.outputs = std::vector<std::vector<ResolvedOutput>>(n);
  for (size_t i = 0; i < n; ++i) r.outputs[i].resize(r.decls[i].outputs().size());
  for (size_t u : topological_order(r.adj))
    for (size_t k = 0; k < r.decls[u].outputs().size(); ++k)
      r.outputs[u][k] = resolve_output(r, u, k);
}

/// An output declared same_type_as(input) takes the type, frame and fields of what feeds that
/// input (plus its own frame and fields); frame_from_param takes the frame from a parameter.
ResolvedOutput Loader::resolve_output(const Resolution& r, size_t u, size_t k) const {
  const NodeDecl& d = r.decls[u];
  const auto& od = d.outputs()[k];
  ResolvedOutput out;
  if (!od.same_as.empty()) {
    const int src = d.input_index(od.same_as);
    const Wire* w = r.source_of(u, src);
    if (w && w->raw->via_input &&
        !conforms(r.outputs[w->from.node][w->from.port], w->raw->via_input->port)) {
      // Reported at the edge; inside, the sub-graph sees what its interface declares.
      out.type = w->raw->via_input->port.type;
      out.contract = w->raw->via_input->port.contract;
    } else if (w) {
      out = r.outputs[w->from.node][w->from.port];
    } else if (auto x = r.external.find({u, src}); x != r.external.end()) {
      out.type = x->second->port.type;
      out.contract = x->second->port.contract;
    }
    if (!od.contract.frame.empty()) out.contract.frame = od.contract.frame;
    for (const auto& f : od.contract.fields)
      if (std::find(out.contract.fields.begin(), out.contract.fields.end(), f) ==
          out.contract.fields.end())
        out.contract.fields.push_back(f);
  } else {
    out.type = od.type;
    out.contract = od.contract;
  }
  if (!od.contract.frame_param.empty()) {
    auto it = graph_.nodes[u].params.find(od.contract.frame_param);
    if (it != graph_.nodes[u].params.end() && std::holds_alternative<std::string>(it->second))
      out.contract.frame = std::get<std::string>(it->second);
  }
  out.resolved = true;
  return out;
}

bool Loader::check_feed(const ResolvedOutput& out, const std::string& in_type,
                        const PortContract& in_contract, const std::string& a, const std::string& b,
                        const std::string& b_kind, const SourceLocation& where,
                        const std::string& lead) {
  const std::string edge = lead + a + " -> " + b + ": ";
  if (in_type != kAnyType && !out.type.empty() && out.type != in_type) {
    error(where, "type-mismatch",
          edge + a + " carries " + out.type + " but " + b_kind + b + " takes " + in_type);
    return false;
  }
  bool ok = true;
  if (!in_contract.frame.empty()) {
    if (out.contract.frame.empty()) {
      error(where, "contract-mismatch",
            edge + b_kind + b + " requires frame '" + in_contract.frame + "' but " + a +
                " does not state its frame");
      ok = false;
    } else if (out.contract.frame != in_contract.frame) {
      error(where, "contract-mismatch",
            edge + b_kind + b + " requires frame '" + in_contract.frame + "' but " + a +
                " is in frame '" + out.contract.frame + "'",
            "transform the data into frame '" + in_contract.frame + "' first");
      ok = false;
    }
  }
  for (const auto& f : in_contract.fields) {
    if (std::find(out.contract.fields.begin(), out.contract.fields.end(), f) ==
        out.contract.fields.end()) {
      error(where, "contract-mismatch",
            edge + b_kind + b + " requires field '" + f + "' that " + a + " does not provide");
      ok = false;
    }
  }
  return ok;
}

/// Each edge against the input it feeds (and first the sub-graph input it was written to), then
/// the top file's interface inputs against the inputs they feed. Nodes on a cycle have no
/// resolved types and are left out.
void Loader::check_edge_contracts(const Resolution& r) {
  for (const auto& w : r.wires) {
    if (r.cyclic[w.from.node] || r.cyclic[w.to.node]) continue;
    const ResolvedOutput& out = r.outputs[w.from.node][w.from.port];
    const auto& in = r.decls[w.to.node].inputs()[w.to.port];
    const std::string a = w.raw->from.node + "." + w.raw->from.port;
    if (w.raw->via_input) {
      // First against what the sub-graph's interface declares, as the edge was written.
      const GraphPort& port = w.raw->via_input->port;
      if (!check_feed(out, port.type, port.contract, a, w.raw->via_label, "sub-graph input ",
                      w.raw->where))
        continue;
    }
    check_feed(out, in.type, in.contract, a, w.raw->to.node + "." + w.raw->to.port, "",
               w.raw->where);
  }
  for (const auto& [key, port] : r.external) {
    if (r.cyclic[key.first]) continue;
    const auto& in = r.decls[key.first].inputs()[key.second];
    ResolvedOutput out{port->port.type, port->port.contract, true};
    check_feed(out, in.type, in.contract, "'" + port->port.name + "'",
               graph_.nodes[key.first].name + "." + in.name, "", port->port.where,
               "interface input ");
  }
}

void Loader::check_interface_outputs(const Resolution& r) {
  for (const auto& [name, iface] : interfaces_) {
    for (const auto& p : iface.outputs) {
      const std::string label = name.empty()
                                    ? "output '" + p.port.name + "'"
                                    : "sub-graph output '" + name + "." + p.port.name + "'";
      auto src = expand_from(*p.source);
      if (!src) continue;
      auto it = r.index.find(src->node);
      if (it == r.index.end()) {
        if (!node_where_.count(src->node))
          error(src->where, "unknown-node",
                label + " comes from node '" + src->node + "', which is not declared");
        continue;
      }
      int k = r.decls[it->second].output_index(src->port);
      if (k < 0) {
        port_error(*src, *r.infos[it->second], r.decls[it->second], true);
        continue;
      }
      if (r.cyclic[it->second]) continue;
      const ResolvedOutput& carried = r.outputs[it->second][k];
      const std::string from = src->node + "." + src->port;
      if (!carried.type.empty() && carried.type != p.port.type) {
        error(p.port.where, "type-mismatch",
              label + " is declared " + p.port.type + " but " + from + " carries " + carried.type);
        continue;
      }
      const std::string& frame = p.port.contract.frame;
      if (!frame.empty() && carried.contract.frame != frame) {
        error(
            p.port.where, "contract-mismatch",
            label + " is declared in frame '" + frame + "' but " + from +
                (carried.contract.frame.empty() ? " does not state its frame"
                                                : " is in frame '" + carried.contract.frame + "'"));
      }
      for (const auto& f : p.port.contract.fields) {
        if (std::find(carried.contract.fields.begin(), carried.contract.fields.end(), f) ==
            carried.contract.fields.end())
          error(p.port.where, "contract-mismatch",
                label + " is declared with field '" + f + "' that " + from + " does not provide");
      }
    }
  }
}

void Loader::check_process_crossings(const Resolution& r) {
  const ProcessTransport* transport = process_transport();
  for (const auto& w : r.wires) {
    const GraphNode& from = graph_.nodes[w.from.node];
    const GraphNode& to = graph_.nodes[w.to.node];
    if (from.process == to.process || r.cyclic[w.from.node] || r.cyclic[w.to.node]) continue;
    const std::string& type = r.outputs[w.from.node][w.from.port].type;
    const std::string label = "edge " + w.raw->from.node + "." + w.raw->from.port + " -> " +
                              w.raw->to.node + "." + w.raw->to.port + " crosses processes ('" +
                              from.process + "' -> '" + to.process + "')";
    if (!transport) {
      error(w.raw->where, "no-codec", label + " but this build has no transport between processes",
            "place both nodes in one process");
      continue;
    }
    if (type.empty()) {
      error(w.raw->where, "no-codec",
            label + " but the type it carries is unknown (nothing feeds " + w.raw->from.node + ")");
      continue;
    }
    if (std::find(transport->port_types.begin(), transport->port_types.end(), type) ==
        transport->port_types.end()) {
      error(w.raw->where, "no-codec",
            label + " but its type " + type + " has no " + transport->name + " codec",
            "types that cross processes: " + join(transport->port_types, ", ") + "; or place " +
                w.raw->from.node + " and " + w.raw->to.node + " in one process");
    }
  }
}

}  // namespace affordflow::loader_detail
