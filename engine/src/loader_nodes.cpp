// The loader's nodes: names, types (with nearest-name hints), on_error and process, and their
// parameters from the file and from --set, converted to their kinds and then checked by
// resolve_params() (shared with the test harness).
#include <yaml-cpp/yaml.h>

#include "loader_internal.h"

namespace affordflow::loader_detail {

void Loader::load_nodes(const YAML::Node& nodes, const std::string& file, const std::string& dir,
                        const std::string& prefix, const Scope& scope) {
  if (!nodes.IsMap()) {
    error(at(file, nodes), "bad-structure", "'nodes' must be a map of name: {type, params}");
    return;
  }
  const auto& registry = NodeRegistry::instance();
  std::vector<std::string> type_names;
  for (const auto* info : registry.all()) type_names.push_back(info->name);

  for (auto it = nodes.begin(); it != nodes.end(); ++it) {
    const YAML::Node key = it->first;  // a copy: it-> yields a temporary proxy
    const YAML::Node body = it->second;
    if (!key.IsScalar()) {
      error(at(file, key), "bad-name", "node names must be plain names");
      continue;
    }
    const std::string local = key.Scalar();
    const std::string name = prefix + local;
    if (!valid_node_name(local)) {
      error(at(file, key), "bad-name",
            "node name '" + local + "' is not an identifier (letters, digits, _)");
      continue;
    }
    if (node_where_.count(name)) {
      const auto& first = node_where_[name];
      error(at(file, key), "duplicate-node", "node '" + name + "' is declared twice",
            "first declared at " + first.file + ":" + std::to_string(first.line));
      continue;
    }
    node_where_[name] = at(file, key);
    if (!body.IsMap()) {
      SourceLocation where = body.IsNull() ? at(file, key) : at(file, body);
      error(where, "bad-structure",
            "node '" + name + "' must be a map with 'type' (and optional 'params')");
      continue;
    }
    check_keys(file, body, {"type", "params", "on_error", "process", "doc"}, "node '" + name + "'");
    const YAML::Node type = body["type"];
    if (!type || !type.IsScalar() || type.Scalar().empty()) {
      error(at(file, key), "missing-type", "node '" + name + "' has no 'type'");
      continue;
    }
    const NodeTypeInfo* info = registry.find(type.Scalar());
    if (!info) {
      std::string near = nearest_name(type.Scalar(), type_names);
      error(at(file, type), "unknown-node-type",
            "node '" + name + "': unknown node type '" + type.Scalar() + "'",
            near.empty() ? "run 'affordflow nodes' for the list of node types"
                         : "did you mean '" + near + "'?");
      continue;
    }
    GraphNode node;
    node.name = name;
    node.type = info->name;
    node.graph_dir = dir.empty() ? "." : dir;
    node.where = at(file, key);
    load_node_options(body, file, scope, node);
    load_node_params(*info, node, body["params"], file, scope, at(file, key));
    graph_.nodes.push_back(std::move(node));
  }
}

void Loader::load_node_options(const YAML::Node& body, const std::string& file, const Scope& scope,
                               GraphNode& node) {
  const std::string& name = node.name;
  if (const YAML::Node oe = body["on_error"]) {
    if (oe.IsScalar() && oe.Scalar() == "stop") {
      node.on_error = ErrorPolicy::kStop;
    } else if (oe.IsScalar() && oe.Scalar() == "skip") {
      node.on_error = ErrorPolicy::kSkip;
    } else {
      error(at(file, oe), "bad-value", "node '" + name + "': on_error must be stop or skip");
    }
  }
  if (const YAML::Node proc = body["process"]) {
    if (auto v = substitute(proc, scope, file)) {
      if (!v->IsScalar() || !valid_name_part(v->Scalar())) {
        error(at(file, proc), "bad-value",
              "node '" + name + "': 'process' must name a process (an identifier such as " +
                  "perception), got " +
                  (v->IsScalar() ? "'" + v->Scalar() + "'" : std::string("a list or map")),
              std::string("nodes without 'process' run in process '") + kMainProcess + "'");
      } else {
        node.process = v->Scalar();
      }
    }
  }
}

void Loader::load_node_params(const NodeTypeInfo& info, GraphNode& node, const YAML::Node& params,
                              const std::string& file, const Scope& scope,
                              const SourceLocation& node_where) {
  std::vector<std::string> names;
  for (const auto& p : info.params) names.push_back(p.name);
  if (params && !params.IsNull() && !params.IsMap()) {
    error(at(file, params), "bad-structure", "node '" + node.name + "': 'params' must be a map");
    return;
  }
  std::map<std::string, RawValue> raw;
  const bool read_ok = read_node_params(info, node.name, names, params, file, scope, raw);
  const bool overrides_ok = apply_node_overrides(info, node.name, names, raw);
  ParamValues values;
  std::vector<std::string> failed;
  // An unknown or unreadable parameter: no cross-check.
  if (!read_ok || !overrides_ok) failed.push_back("");
  for (const auto& [pname, rv] : raw) {
    const ParamInfo* pi = info.find_param(pname);
    const std::string label = "node '" + node.name + "': parameter '" + pname + "'";
    auto converted = convert(*pi, rv.node, rv.where, label);
    if (!converted) {
      failed.push_back(pname);
      continue;
    }
    values[pname] = std::move(*converted);
  }
  // Ranges, required parameters, defaults and the cross-parameter check: shared with the
  // test harness so that both reject the same values with the same words.
  for (const ParamProblem& p : resolve_params(info, node.name, values, failed)) {
    SourceLocation where = node_where;
    if (p.param.empty()) {
      where = params ? at(file, params) : node_where;
    } else if (auto it = raw.find(p.param); it != raw.end() && p.code != "missing-param") {
      where = it->second.where;
    }
    error(where, p.code, p.message, p.hint);
  }
  node.params = std::move(values);
}

bool Loader::read_node_params(const NodeTypeInfo& info, const std::string& node,
                              const std::vector<std::string>& names, const YAML::Node& params,
                              const std::string& file, const Scope& scope,
                              std::map<std::string, RawValue>& raw) {
  bool ok = true;
  if (!params || params.IsNull()) return ok;
  for (auto it = params.begin(); it != params.end(); ++it) {
    if (!it->first.IsScalar()) {
      error(at(file, it->first), "bad-key", "parameter names must be plain names");
      ok = false;
      continue;
    }
    const std::string pname = it->first.Scalar();
    if (!info.find_param(pname)) {
      std::string near = nearest_name(pname, names);
      error(at(file, it->first), "unknown-param",
            "node '" + node + "' (" + info.name + ") has no parameter '" + pname + "'",
            near.empty() ? (names.empty() ? info.name + " takes no parameters"
                                          : "parameters: " + join(names, ", "))
                         : "did you mean '" + near + "'?");
      ok = false;
      continue;
    }
    if (raw.count(pname)) {
      error(at(file, it->first), "duplicate-param",
            "node '" + node + "': parameter '" + pname + "' given twice");
      ok = false;
      continue;
    }
    auto v = substitute(it->second, scope, file);
    if (!v) {
      ok = false;
      continue;
    }
    raw[pname] = RawValue{*v, at(file, it->second)};
  }
  return ok;
}

bool Loader::apply_node_overrides(const NodeTypeInfo& info, const std::string& node,
                                  const std::vector<std::string>& names,
                                  std::map<std::string, RawValue>& raw) {
  bool ok = true;
  auto ov = node_overrides_.find(node);
  if (ov == node_overrides_.end()) return ok;
  for (const auto& [pname, value] : ov->second) {
    used_node_overrides_.insert(node + "." + pname);
    if (!info.find_param(pname)) {
      std::string near = nearest_name(pname, names);
      error(SourceLocation{kCommandLine, 0, 0}, "unknown-param",
            "--set " + node + "." + pname + ": node '" + node + "' (" + info.name +
                ") has no parameter '" + pname + "'",
            near.empty() ? "" : "did you mean '" + near + "'?");
      ok = false;
      continue;
    }
    raw[pname] = RawValue{value, SourceLocation{kCommandLine, 0, 0}};
  }
  return ok;
}

// ---- conversion of parameter values ----------------------------------------------------------

std::optional<ParamValue> Loader::convert(const ParamInfo& info, const YAML::Node& node,
                                          const SourceLocation& where, const std::string& label) {
  auto fail = [&](const std::string& got) -> std::optional<ParamValue> {
    error(where, "param-type",
          label + " must be " + std::string(param_kind_name(info.kind)) + ", got " + got,
          info.doc.empty() ? "" : info.name + ": " + info.doc);
    return std::nullopt;
  };
  auto describe = [](const YAML::Node& n) -> std::string {
    if (n.IsNull()) return "no value";
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a map";
    std::string s = n.Scalar();
    if (s.size() > 40) s = s.substr(0, 40) + "...";
    return "'" + s + "'";
  };
  switch (info.kind) {
    case ParamKind::kBool: {
      if (!node.IsScalar()) return fail(describe(node));
      const std::string& s = node.Scalar();
      if (s == "true" || s == "True" || s == "TRUE") return ParamValue(true);
      if (s == "false" || s == "False" || s == "FALSE") return ParamValue(false);
      return fail(describe(node) + " (write true or false)");
    }
    case ParamKind::kInt: {
      if (!node.IsScalar()) return fail(describe(node));
      if (auto v = parse_int(node.Scalar())) return ParamValue(*v);
      return fail(describe(node));
    }
    case ParamKind::kDouble: {
      if (!node.IsScalar()) return fail(describe(node));
      if (auto v = parse_double(node.Scalar())) return ParamValue(*v);
      return fail(describe(node));
    }
    case ParamKind::kString: {
      if (!node.IsScalar()) return fail(describe(node));
      return ParamValue(node.Scalar());
    }
    case ParamKind::kDoubleList: {
      if (!node.IsSequence()) return fail(describe(node));
      std::vector<double> v;
      for (const auto& e : node) {
        std::optional<double> d;
        if (e.IsScalar()) d = parse_double(e.Scalar());
        if (!d) return fail("a list holding " + describe(e));
        v.push_back(*d);
      }
      return ParamValue(std::move(v));
    }
    case ParamKind::kStringList: {
      if (!node.IsSequence()) return fail(describe(node));
      std::vector<std::string> v;
      for (const auto& e : node) {
        if (!e.IsScalar()) return fail("a list holding " + describe(e));
        v.push_back(e.Scalar());
      }
      return ParamValue(std::move(v));
    }
  }
  return std::nullopt;
}

}  // namespace affordflow::loader_detail
