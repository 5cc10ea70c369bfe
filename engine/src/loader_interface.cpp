// The loader's sub-graph interfaces: the inputs:/outputs: a file declares, and the wiring of the
// edges through them, so that an edge to "AS.port" becomes edges to the nodes inside AS.
#include <yaml-cpp/yaml.h>

#include "loader_internal.h"

namespace affordflow::loader_detail {

// ---- declarations (inputs: / outputs:) -------------------------------------------------------

void Loader::load_interface(const YAML::Node& root, const std::string& file,
                            const std::string& prefix, bool top) {
  RawInterface iface;
  iface.file = file;
  load_interface_ports(root["inputs"], file, prefix, true, iface.inputs);
  load_interface_ports(root["outputs"], file, prefix, false, iface.outputs);
  if (top) {
    for (const auto& p : iface.inputs) graph_.inputs.push_back(p.port);
    for (const auto& p : iface.outputs) graph_.outputs.push_back(p.port);
  }
  // The interface is named like the include: "AS" (nested: "A/B"); the top file's is "".
  std::string name = prefix.empty() ? "" : prefix.substr(0, prefix.size() - 1);
  interfaces_[name] = std::move(iface);
}

void Loader::load_interface_ports(const YAML::Node& ports, const std::string& file,
                                  const std::string& prefix, bool inputs,
                                  std::vector<RawPort>& out) {
  const char* what = inputs ? "inputs" : "outputs";
  if (!ports || ports.IsNull()) return;
  if (!ports.IsMap()) {
    error(at(file, ports), "bad-interface",
          std::string("'") + what + "' must be a map of name: {type, " + (inputs ? "to" : "from") +
              ", frame, doc}");
    return;
  }
  std::vector<std::string> type_names;
  for (const auto* t : PortTypeRegistry::instance().all()) type_names.push_back(t->name);
  for (auto it = ports.begin(); it != ports.end(); ++it) {
    const YAML::Node key = it->first;
    const YAML::Node body = it->second;
    if (!key.IsScalar() || !valid_name_part(key.Scalar())) {
      error(at(file, key), "bad-name",
            std::string("interface ") + (inputs ? "input" : "output") +
                " names must be plain identifiers");
      continue;
    }
    const std::string name = key.Scalar();
    const std::string label = std::string(inputs ? "input" : "output") + " '" + name + "'";
    bool duplicate = false;
    for (const auto& p : out) duplicate = duplicate || p.port.name == name;
    if (duplicate) {
      error(at(file, key), "bad-interface", label + " is declared twice");
      continue;
    }
    if (!body.IsMap()) {
      error(body.IsNull() ? at(file, key) : at(file, body), "bad-interface",
            label + " must be a map {type, " + (inputs ? "to" : "from") + ", frame, doc}");
      continue;
    }
    if (auto rp = load_interface_port(key, body, file, prefix, inputs, label, type_names))
      out.push_back(std::move(*rp));
  }
}

std::optional<RawPort> Loader::load_interface_port(const YAML::Node& key, const YAML::Node& body,
                                                   const std::string& file,
                                                   const std::string& prefix, bool inputs,
                                                   const std::string& label,
                                                   const std::vector<std::string>& type_names) {
  if (inputs)
    check_keys(file, body, {"type", "to", "frame", "fields", "doc", "optional"}, label);
  else
    check_keys(file, body, {"type", "from", "frame", "fields", "doc"}, label);
  RawPort rp;
  rp.port.name = key.Scalar();
  rp.port.where = at(file, key);
  const YAML::Node type = body["type"];
  if (!type || !type.IsScalar() || type.Scalar().empty()) {
    error(at(file, key), "bad-interface", label + " has no 'type'");
    return std::nullopt;
  }
  if (!PortTypeRegistry::instance().find(type.Scalar())) {
    std::string near = nearest_name(type.Scalar(), type_names);
    error(at(file, type), "unknown-type", label + ": unknown port type '" + type.Scalar() + "'",
          near.empty() ? "port types: " + join(type_names, ", ") : "did you mean '" + near + "'?");
    return std::nullopt;
  }
  rp.port.type = type.Scalar();
  if (const YAML::Node f = body["frame"]) {
    if (!f.IsScalar() || f.Scalar().empty()) {
      error(at(file, f), "bad-interface", label + ": 'frame' must name a frame");
      return std::nullopt;
    }
    rp.port.contract.frame = f.Scalar();
  }
  if (const YAML::Node f = body["fields"]) {
    if (!f.IsSequence()) {
      error(at(file, f), "bad-interface", label + ": 'fields' must be a list of names");
      return std::nullopt;
    }
    for (const auto& e : f)
      if (e.IsScalar()) rp.port.contract.fields.push_back(e.Scalar());
  }
  if (const YAML::Node d = body["doc"]; d && d.IsScalar()) rp.port.doc = d.Scalar();
  if (const YAML::Node o = body["optional"]) {
    if (o.IsScalar() && (o.Scalar() == "true" || o.Scalar() == "false")) {
      rp.port.optional = o.Scalar() == "true";
    } else {
      error(at(file, o), "bad-interface", label + ": 'optional' must be true or false");
      return std::nullopt;
    }
  }
  const bool ok = inputs ? load_port_targets(key, body, file, prefix, label, rp)
                         : load_port_source(key, body, file, prefix, label, rp);
  if (!ok) return std::nullopt;
  return rp;
}

/// An input's 'to': one NODE.PORT or a list of them; each bad one is reported.
bool Loader::load_port_targets(const YAML::Node& key, const YAML::Node& body,
                               const std::string& file, const std::string& prefix,
                               const std::string& label, RawPort& rp) {
  const YAML::Node to = body["to"];
  if (!to) {
    error(at(file, key), "bad-interface", label + " has no 'to' (the inputs it feeds)",
          "write to: NODE.PORT, a list of them, or [] for an input this file ignores");
    return false;
  }
  std::vector<YAML::Node> items;
  if (to.IsSequence()) {
    for (const auto& e : to) items.push_back(e);
  } else {
    items.push_back(to);
  }
  bool ok = true;
  for (const auto& e : items) {
    auto ep = parse_endpoint(e, file, prefix, "to");
    if (!ep) {
      if (!e.IsScalar()) error(at(file, e), "bad-endpoint", label + ": 'to' must be NODE.PORT");
      ok = false;
      continue;
    }
    rp.targets.push_back(*ep);
    rp.port.targets.push_back(e.Scalar());
  }
  return ok;
}

/// An output's 'from': one NODE.PORT.
bool Loader::load_port_source(const YAML::Node& key, const YAML::Node& body,
                              const std::string& file, const std::string& prefix,
                              const std::string& label, RawPort& rp) {
  const YAML::Node from = body["from"];
  if (!from) {
    error(at(file, key), "bad-interface", label + " has no 'from' (the output it gives)");
    return false;
  }
  auto ep = parse_endpoint(from, file, prefix, "from");
  if (!ep) {
    if (!from.IsScalar())
      error(at(file, from), "bad-endpoint", label + ": 'from' must be NODE.PORT");
    return false;
  }
  rp.source = *ep;
  rp.port.source = from.Scalar();
  return true;
}

// ---- wiring through the interfaces -----------------------------------------------------------

const RawInterface* Loader::interface_of(const Endpoint& ep) const {
  if (ep.node.empty() || node_where_.count(ep.node)) return nullptr;
  auto it = interfaces_.find(ep.node);
  return it == interfaces_.end() ? nullptr : &it->second;
}

void Loader::interface_port_error(const Endpoint& ep, const RawInterface& iface, bool want_output) {
  std::vector<std::string> names;
  for (const auto& p : want_output ? iface.outputs : iface.inputs) names.push_back(p.port.name);
  std::string near = nearest_name(ep.port, names);
  error(ep.where, "unknown-port",
        "sub-graph '" + ep.node + "' (" + iface.file + ") has no " +
            (want_output ? "output" : "input") + " '" + ep.port + "'",
        !near.empty() ? "did you mean '" + near + "'?"
        : names.empty()
            ? "it declares no " + std::string(want_output ? "outputs" : "inputs")
            : std::string(want_output ? "outputs" : "inputs") + ": " + join(names, ", "));
}

bool Loader::bypasses_interface(const Endpoint& ep, const std::string& edge_prefix) {
  for (const auto& [name, iface] : interfaces_) {
    if (name.empty()) continue;
    const std::string inside = name + "/";
    if (ep.node.compare(0, inside.size(), inside) != 0) continue;
    if (edge_prefix.compare(0, inside.size(), inside) == 0) continue;
    std::vector<std::string> in, out;
    for (const auto& p : iface.inputs) in.push_back(p.port.name);
    for (const auto& p : iface.outputs) out.push_back(p.port.name);
    error(ep.where, "interface-bypass",
          "edge reaches inside sub-graph '" + name + "' (" + ep.node + "." + ep.port +
              "), which declares an interface",
          "wire it through the interface: inputs " + (in.empty() ? "(none)" : join(in, ", ")) +
              "; outputs " + (out.empty() ? "(none)" : join(out, ", ")));
    return true;
  }
  return false;
}

std::vector<Endpoint> Loader::expand_to(const Endpoint& ep, int depth) {
  const RawInterface* iface =
      depth > static_cast<int>(kMaxIncludeDepth) ? nullptr : interface_of(ep);
  if (!iface) return {ep};
  const RawPort* p = iface->input(ep.port);
  if (!p) {
    interface_port_error(ep, *iface, false);
    return {};
  }
  std::vector<Endpoint> out;
  for (const auto& t : p->targets)
    for (auto& e : expand_to(t, depth + 1)) out.push_back(std::move(e));
  return out;
}

std::optional<Endpoint> Loader::expand_from(const Endpoint& ep, int depth) {
  const RawInterface* iface =
      depth > static_cast<int>(kMaxIncludeDepth) ? nullptr : interface_of(ep);
  if (!iface) return ep;
  const RawPort* p = iface->output(ep.port);
  if (!p) {
    interface_port_error(ep, *iface, true);
    return std::nullopt;
  }
  return expand_from(*p->source, depth + 1);
}

void Loader::expand_edges() {
  for (const auto& e : raw_edges_) {
    if (bypasses_interface(e.from, e.prefix) || bypasses_interface(e.to, e.prefix)) continue;
    const RawInterface* to_iface = interface_of(e.to);
    auto from = expand_from(e.from);
    std::vector<Endpoint> targets = expand_to(e.to);
    if (to_iface && to_iface->input(e.to.port)) fed_inputs_.insert({e.to.node, e.to.port});
    if (!from) continue;
    for (const auto& t : targets) {
      RawEdge x = e;
      x.from = *from;
      x.from.where = e.from.where;
      x.to = t;
      x.to.where = e.to.where;
      if (to_iface) {
        x.via_input = to_iface->input(e.to.port);
        x.via_label = e.to.node + "." + e.to.port;
      }
      edges_.push_back(std::move(x));
    }
  }
  check_unfed_interface_inputs();
}

/// Every required input of an included file's interface needs an edge from the including graph;
/// reported at the include's 'as:'.
void Loader::check_unfed_interface_inputs() {
  for (const auto& [name, iface] : interfaces_) {
    if (name.empty()) continue;
    for (const auto& p : iface.inputs) {
      if (p.port.optional || fed_inputs_.count({name, p.port.name})) continue;
      auto site = include_where_.find(name);
      error(site == include_where_.end() ? p.port.where : site->second, "missing-input",
            "sub-graph input '" + name + "." + p.port.name + "' (" + p.port.type + ") has no edge",
            "add an edge {from: SOME_NODE.PORT, to: " + name + "." + p.port.name + "}");
    }
  }
}

void Loader::state_top_interface() {
  auto top = interfaces_.find("");
  if (top == interfaces_.end()) return;
  for (size_t i = 0; i < graph_.inputs.size() && i < top->second.inputs.size(); ++i) {
    graph_.inputs[i].targets.clear();
    for (const auto& t0 : top->second.inputs[i].targets)
      for (const auto& t : expand_to(t0)) graph_.inputs[i].targets.push_back(t.node + "." + t.port);
  }
  for (size_t i = 0; i < graph_.outputs.size() && i < top->second.outputs.size(); ++i)
    if (auto src = expand_from(*top->second.outputs[i].source))
      graph_.outputs[i].source = src->node + "." + src->port;
}

}  // namespace affordflow::loader_detail
