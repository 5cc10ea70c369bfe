// The loader's documents: one file's top-level keys in order, its graph parameters (with an
// include's arguments and --set on top), its includes (recursive, namespaced "AS/", with cycle
// and depth checks) and the ${name} substitution of parameter values.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <regex>

#include "loader_internal.h"

namespace affordflow::loader_detail {

namespace fs = std::filesystem;

namespace {

/// A --set value: a flow list ("[a, b]") stays a list, anything else is one scalar.
YAML::Node override_node(const std::string& value) {
  if (!value.empty() && value.front() == '[') {
    try {
      YAML::Node n = YAML::Load(value);
      if (n.IsSequence()) return n;
    } catch (const std::exception&) {
    }
  }
  return YAML::Node(value);
}

}  // namespace

Loader::Loader(const std::vector<Override>& overrides) {
  for (const auto& o : overrides) {
    YAML::Node value = override_node(o.value);
    auto dot = o.key.rfind('.');
    if (dot == std::string::npos)
      graph_overrides_[o.key] = value;
    else
      node_overrides_[o.key.substr(0, dot)][o.key.substr(dot + 1)] = value;
  }
}

// ---- documents -----------------------------------------------------------------------------

void Loader::load_document(const std::optional<std::string>& given_text, const std::string& file,
                           const std::string& prefix,
                           const std::map<std::string, RawValue>& include_args,
                           std::optional<SourceLocation> include_site) {
  std::string canonical;
  {
    std::error_code ec;
    canonical = fs::weakly_canonical(fs::absolute(file, ec), ec).string();
    if (ec) canonical = file;
  }
  std::optional<std::string> text = given_text;
  if (!text) {
    text = read_file(file, include_site.value_or(SourceLocation{file, 0, 0}));
    if (!text) return;
  }
  if (!check_text(*text, file)) return;
  std::optional<YAML::Node> parsed = parse_document(*text, file);
  if (!parsed) return;
  YAML::Node root = *parsed;

  const std::string dir = fs::path(file).parent_path().string();
  include_stack_.push_back(canonical);
  check_keys(
      file, root,
      {"name", "description", "params", "inputs", "outputs", "include", "nodes", "edges", "topics"},
      "the graph");

  const bool top = prefix.empty() && !include_site;
  if (top) {
    if (root["name"] && root["name"].IsScalar()) graph_.name = root["name"].Scalar();
    if (root["description"] && root["description"].IsScalar())
      graph_.description = root["description"].Scalar();
    if (graph_.name.empty()) graph_.name = fs::path(file).stem().string();
  }

  Scope scope = load_params(root["params"], file, top, include_args);
  scope["graph_dir"] = YAML::Node(dir.empty() ? "." : dir);

  if (root["topics"]) {
    error(at(file, root["topics"]), "unsupported",
          "'topics' (DDS endpoints) is reserved for the DDS transport, which this build does "
          "not implement yet");
  }
  if (const YAML::Node inc = root["include"]) load_includes(inc, file, dir, prefix, scope);
  if (const YAML::Node nodes = root["nodes"]) {
    load_nodes(nodes, file, dir, prefix, scope);
  } else if (!root["include"]) {
    error(at(file, root), "no-nodes", "the graph declares no 'nodes'");
  }
  if (const YAML::Node edges = root["edges"]) load_edges(edges, file, prefix);
  if (root["inputs"] || root["outputs"]) load_interface(root, file, prefix, top);
  include_stack_.pop_back();
}

// ---- graph parameters ----------------------------------------------------------------------

Loader::Scope Loader::load_params(const YAML::Node& params, const std::string& file, bool top,
                                  const std::map<std::string, RawValue>& include_args) {
  Scope scope = declare_params(params, file, top);
  // Arguments of an include, then --set for the top file.
  std::vector<std::string> names;
  for (const auto& [k, v] : scope) names.push_back(k);
  apply_include_args(scope, names, file, include_args);
  if (top) {
    apply_graph_overrides(scope, names);
    for (auto& p : graph_.params) {
      YAML::Emitter e;
      e << YAML::Flow << scope[p.name];
      p.value = e.c_str();
    }
  }
  return scope;
}

Loader::Scope Loader::declare_params(const YAML::Node& params, const std::string& file, bool top) {
  Scope scope;
  if (!params || params.IsNull()) return scope;
  if (!params.IsMap()) {
    error(at(file, params), "bad-structure", "'params' must be a map of name: default");
    return scope;
  }
  for (auto it = params.begin(); it != params.end(); ++it) {
    if (!it->first.IsScalar()) continue;
    const std::string name = it->first.Scalar();
    if (!valid_name_part(name)) {
      error(at(file, it->first), "bad-name",
            "graph parameter name '" + name + "' is not a plain identifier");
      continue;
    }
    if (scope.count(name)) {
      error(at(file, it->first), "duplicate-param",
            "graph parameter '" + name + "' is declared twice");
      continue;
    }
    YAML::Node value = it->second;
    std::string doc;
    if (value.IsMap()) {
      check_keys(file, value, {"default", "doc"}, "graph parameter '" + name + "'");
      if (value["doc"] && value["doc"].IsScalar()) doc = value["doc"].Scalar();
      value = value["default"];
      if (!value) {
        error(at(file, it->first), "bad-structure",
              "graph parameter '" + name + "' has no 'default'");
        continue;
      }
    }
    if (value.IsMap()) {
      error(at(file, value), "bad-structure",
            "graph parameter '" + name + "' must be a number, text or list");
      continue;
    }
    scope[name] = value;
    if (top) graph_.params.push_back(GraphParam{name, "", doc});
  }
  return scope;
}

void Loader::apply_include_args(Scope& scope, const std::vector<std::string>& names,
                                const std::string& file,
                                const std::map<std::string, RawValue>& include_args) {
  for (const auto& [name, raw] : include_args) {
    if (!scope.count(name)) {
      std::string near = nearest_name(name, names);
      error(raw.where, "unknown-param",
            "the included file '" + file + "' declares no graph parameter '" + name + "'",
            near.empty() ? "" : "did you mean '" + near + "'?");
      continue;
    }
    scope[name] = raw.node;
  }
}

void Loader::apply_graph_overrides(Scope& scope, const std::vector<std::string>& names) {
  for (const auto& [name, value] : graph_overrides_) {
    if (!scope.count(name)) {
      std::string near = nearest_name(name, names);
      error(SourceLocation{kCommandLine, 0, 0}, "unknown-param",
            "--set " + name + ": the graph declares no parameter '" + name + "'",
            near.empty() ? (names.empty() ? "" : "graph parameters: " + join(names, ", "))
                         : "did you mean '" + near + "'?");
      continue;
    }
    scope[name] = value;
  }
}

void Loader::check_unused_overrides() {
  for (const auto& [node, params] : node_overrides_) {
    for (const auto& [pname, v] : params) {
      if (used_node_overrides_.count(node + "." + pname)) continue;
      std::vector<std::string> names;
      for (const auto& n : graph_.nodes) names.push_back(n.name);
      std::string near = nearest_name(node, names);
      error(SourceLocation{kCommandLine, 0, 0}, "unknown-node",
            "--set " + node + "." + pname + ": the graph has no node '" + node + "'",
            near.empty() ? "" : "did you mean '" + near + "'?");
    }
  }
}

// ---- includes ------------------------------------------------------------------------------

void Loader::load_includes(const YAML::Node& inc, const std::string& file, const std::string& dir,
                           const std::string& prefix, const Scope& scope) {
  if (!inc.IsSequence()) {
    error(at(file, inc), "bad-structure",
          "'include' must be a list of {file: PATH, as: NAME, params: {...}}");
    return;
  }
  for (const auto& item : inc) {
    if (!item.IsMap()) {
      error(at(file, item), "bad-structure", "an include must be a map {file, as, params}");
      continue;
    }
    check_keys(file, item, {"file", "as", "params"}, "an include");
    const YAML::Node f = item["file"], as = item["as"];
    if (!f || !f.IsScalar() || f.Scalar().empty()) {
      error(at(file, item), "bad-structure", "an include needs 'file: PATH'");
      continue;
    }
    if (!as || !as.IsScalar() || !valid_name_part(as.Scalar())) {
      error(at(file, as ? as : item), "bad-name",
            "an include needs 'as: NAME' (a plain identifier; its nodes become NAME/node)");
      continue;
    }
    const std::optional<std::string> path = include_path(f, file, dir, scope);
    if (!path) continue;
    std::map<std::string, RawValue> args;
    if (const YAML::Node ps = item["params"]) {
      if (!ps.IsMap()) {
        error(at(file, ps), "bad-structure", "include 'params' must be a map");
        continue;
      }
      for (auto it = ps.begin(); it != ps.end(); ++it) {
        if (!it->first.IsScalar()) continue;
        auto v = substitute(it->second, scope, file);
        if (!v) continue;
        args[it->first.Scalar()] = RawValue{*v, at(file, it->second)};
      }
    }
    include_where_[prefix + as.Scalar()] = at(file, as);
    load_document(std::nullopt, *path, prefix + as.Scalar() + "/", args, at(file, f));
  }
}

std::optional<std::string> Loader::include_path(const YAML::Node& f, const std::string& file,
                                                const std::string& dir, const Scope& scope) {
  auto fsub = substitute(f, scope, file);
  if (!fsub) return std::nullopt;
  fs::path p = fsub->Scalar();
  if (p.is_relative() && !dir.empty()) p = fs::path(dir) / p;
  std::string path = p.lexically_normal().string();
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    error(at(file, f), "include-missing", "included file '" + path + "' does not exist");
    return std::nullopt;
  }
  std::string canonical = fs::weakly_canonical(path, ec).string();
  auto cycle_at = std::find(include_stack_.begin(), include_stack_.end(), canonical);
  if (cycle_at != include_stack_.end()) {
    std::vector<std::string> chain;
    for (auto it = cycle_at; it != include_stack_.end(); ++it)
      chain.push_back(fs::path(*it).filename().string());
    chain.push_back(fs::path(canonical).filename().string());
    error(at(file, f), "include-cycle", "include cycle: " + join(chain, " -> "));
    return std::nullopt;
  }
  if (include_stack_.size() >= kMaxIncludeDepth) {
    error(at(file, f), "include-depth",
          "includes nest deeper than " + std::to_string(kMaxIncludeDepth) + " files");
    return std::nullopt;
  }
  return path;
}

// ---- substitution of ${name} ---------------------------------------------------------------

std::optional<YAML::Node> Loader::substitute(const YAML::Node& value, const Scope& scope,
                                             const std::string& file) {
  if (value.IsSequence()) {
    YAML::Node out(YAML::NodeType::Sequence);
    for (const auto& element : value) {
      if (!element.IsScalar()) {
        out.push_back(element);
        continue;
      }
      auto s = substitute(element, scope, file);
      if (!s) return std::nullopt;
      out.push_back(*s);
    }
    return out;
  }
  if (!value.IsScalar()) return value;
  const std::string& text = value.Scalar();
  if (text.find("${") == std::string::npos) return value;
  static const std::regex whole(R"(^\$\{([A-Za-z_][A-Za-z0-9_]*)\}$)");
  std::smatch m;
  if (std::regex_match(text, m, whole)) {
    auto it = scope.find(m[1].str());
    if (it == scope.end()) {
      unknown_reference(m[1].str(), scope, at(file, value));
      return std::nullopt;
    }
    return it->second;
  }
  std::string out;
  size_t i = 0;
  while (i < text.size()) {
    if (text.compare(i, 3, "$${") == 0) {  // escaped
      out += "${";
      i += 3;
      continue;
    }
    if (text.compare(i, 2, "${") == 0) {
      size_t end = text.find('}', i + 2);
      if (end == std::string::npos) {
        error(at(file, value), "bad-reference", "unterminated '${' in '" + text + "'",
              "write ${name}, or $${ for a literal ${");
        return std::nullopt;
      }
      std::string name = text.substr(i + 2, end - i - 2);
      auto it = scope.find(name);
      if (it == scope.end()) {
        unknown_reference(name, scope, at(file, value));
        return std::nullopt;
      }
      if (!it->second.IsScalar()) {
        error(at(file, value), "bad-reference",
              "graph parameter '" + name + "' is a list and cannot be spliced into text",
              "use it alone: '${" + name + "}'");
        return std::nullopt;
      }
      out += it->second.Scalar();
      i = end + 1;
      continue;
    }
    out += text[i++];
  }
  return YAML::Node(out);
}

void Loader::unknown_reference(const std::string& name, const Scope& scope, SourceLocation where) {
  std::vector<std::string> names;
  for (const auto& [k, v] : scope) names.push_back(k);
  std::string near = nearest_name(name, names);
  error(where, "unknown-reference", "'${" + name + "}' names no graph parameter",
        near.empty() ? (names.empty() ? "this file declares no params"
                                      : "graph parameters: " + join(names, ", "))
                     : "did you mean '${" + near + "}'?");
}

}  // namespace affordflow::loader_detail
