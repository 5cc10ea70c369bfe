// Graph loading: YAML -> resolved, validated Graph. Collects every diagnostic of a file instead
// of stopping at the first, and never throws on bad input.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>

#include "affordflow/engine/graph.h"
#include "affordflow/engine/registry.h"

namespace affordflow {

namespace fs = std::filesystem;

namespace {

constexpr size_t kMaxGraphFileBytes = 16u << 20;
constexpr size_t kMaxIncludeDepth = 32;
const char* const kCommandLine = "<command line>";

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + v[i];
  return out;
}

bool valid_name_part(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

bool valid_node_name(const std::string& s) {
  size_t start = 0;
  while (true) {
    size_t slash = s.find('/', start);
    if (!valid_name_part(
            s.substr(start, slash == std::string::npos ? std::string::npos : slash - start)))
      return false;
    if (slash == std::string::npos) return true;
    start = slash + 1;
  }
}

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

class Loader {
 public:
  explicit Loader(const std::vector<Override>& overrides) {
    for (const auto& o : overrides) {
      YAML::Node value = override_node(o.value);
      auto dot = o.key.rfind('.');
      if (dot == std::string::npos)
        graph_overrides_[o.key] = value;
      else
        node_overrides_[o.key.substr(0, dot)][o.key.substr(dot + 1)] = value;
    }
  }

  LoadResult load(const std::optional<std::string>& text, const std::string& file) {
    graph_.file = file;
    load_document(text, file, "", {}, std::nullopt);
    check_unused_overrides();
    resolve_edges();
    LoadResult result;
    // Report in reading order: per file (in the order files were first named), by position.
    std::map<std::string, size_t> file_order;
    for (const auto& d : diags_) file_order.emplace(d.where.file, file_order.size());
    std::stable_sort(diags_.begin(), diags_.end(), [&](const Diagnostic& a, const Diagnostic& b) {
      auto ka = std::make_tuple(file_order[a.where.file], a.where.line, a.where.column);
      auto kb = std::make_tuple(file_order[b.where.file], b.where.line, b.where.column);
      return ka < kb;
    });
    // One problem found on two paths (e.g. a nested interface reached twice) is reported once.
    diags_.erase(std::unique(diags_.begin(), diags_.end(),
                             [](const Diagnostic& a, const Diagnostic& b) {
                               return a.where.file == b.where.file &&
                                      a.where.line == b.where.line &&
                                      a.where.column == b.where.column && a.code == b.code &&
                                      a.message == b.message;
                             }),
                 diags_.end());
    result.diagnostics = std::move(diags_);
    if (result.diagnostics.empty()) result.graph = std::move(graph_);
    return result;
  }

 private:
  using Scope = std::map<std::string, YAML::Node>;

  void error(const SourceLocation& where, std::string code, std::string message,
             std::string hint = "") {
    diags_.push_back(Diagnostic{where, std::move(code), std::move(message), std::move(hint)});
  }

  static SourceLocation at(const std::string& file, const YAML::Node& n) {
    SourceLocation l{file, 0, 0};
    if (n.IsDefined()) {
      YAML::Mark m = n.Mark();
      if (m.line >= 0) l.line = m.line + 1;
      if (m.column >= 0) l.column = m.column + 1;
    }
    return l;
  }

  static YAML::Node override_node(const std::string& value) {
    if (!value.empty() && value.front() == '[') {
      try {
        YAML::Node n = YAML::Load(value);
        if (n.IsSequence()) return n;
      } catch (const std::exception&) {
      }
    }
    return YAML::Node(value);
  }

  /// Checks a map's keys against the allowed set; reports unknown ones with the nearest name.
  void check_keys(const std::string& file, const YAML::Node& map,
                  const std::vector<std::string>& allowed, const std::string& what) {
    for (auto it = map.begin(); it != map.end(); ++it) {
      const YAML::Node key = it->first;  // a copy: it-> yields a temporary proxy
      if (!key.IsScalar()) {
        error(at(file, key), "bad-key", "keys of " + what + " must be plain names");
        continue;
      }
      const std::string k = key.Scalar();
      if (std::find(allowed.begin(), allowed.end(), k) != allowed.end()) continue;
      std::string near = nearest_name(k, allowed);
      error(at(file, key), "unknown-key", "unknown key '" + k + "' in " + what,
            near.empty() ? "allowed keys: " + join(allowed, ", ") : "did you mean '" + near + "'?");
    }
  }

  std::optional<std::string> read_file(const std::string& path, const SourceLocation& ref) {
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      error(ref, "file-missing", "graph file '" + path + "' does not exist");
      return std::nullopt;
    }
    if (fs::is_directory(path, ec)) {
      error(ref, "file-missing", "'" + path + "' is a directory, not a graph file");
      return std::nullopt;
    }
    auto size = fs::file_size(path, ec);
    if (!ec && size > kMaxGraphFileBytes) {
      error(SourceLocation{path, 0, 0}, "file-too-large",
            "graph file is " + std::to_string(size) + " bytes; the limit is " +
                std::to_string(kMaxGraphFileBytes));
      return std::nullopt;
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      error(ref, "file-unreadable", "cannot open graph file '" + path + "'");
      return std::nullopt;
    }
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  /// Rejects bytes no YAML text holds (NUL, most control characters) with their position.
  bool check_text(const std::string& text, const std::string& file) {
    if (text.size() > kMaxGraphFileBytes) {
      error(SourceLocation{file, 0, 0}, "file-too-large",
            "graph text is " + std::to_string(text.size()) + " bytes; the limit is " +
                std::to_string(kMaxGraphFileBytes));
      return false;
    }
    int line = 1, col = 1;
    for (unsigned char c : text) {
      if (c == '\n') {
        ++line;
        col = 1;
        continue;
      }
      if ((c < 0x20 && c != '\t' && c != '\r') || c == 0x7f) {
        error(SourceLocation{file, line, col}, "binary-data",
              "the file holds a control byte (0x" + std::string(1, "0123456789abcdef"[c >> 4]) +
                  std::string(1, "0123456789abcdef"[c & 15]) + "); is it a YAML graph file?");
        return false;
      }
      ++col;
    }
    return true;
  }

  // ---- substitution of ${name} -------------------------------------------------------------

  /// Replaces ${name} references in a scalar with graph parameters of the document's scope.
  /// A scalar that is exactly "${name}" takes the parameter's YAML value (which may be a list).
  std::optional<YAML::Node> substitute(const YAML::Node& value, const Scope& scope,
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

  void unknown_reference(const std::string& name, const Scope& scope, SourceLocation where) {
    std::vector<std::string> names;
    for (const auto& [k, v] : scope) names.push_back(k);
    std::string near = nearest_name(name, names);
    error(where, "unknown-reference", "'${" + name + "}' names no graph parameter",
          near.empty() ? (names.empty() ? "this file declares no params"
                                        : "graph parameters: " + join(names, ", "))
                       : "did you mean '${" + near + "}'?");
  }

  // ---- conversion of parameter values -----------------------------------------------------

  std::optional<double> parse_double(const std::string& s) {
    double v = 0;
    const char* b = s.data();
    const char* e = s.data() + s.size();
    if (b != e && *b == '+') ++b;
    auto r = std::from_chars(b, e, v);
    if (r.ec != std::errc() || r.ptr != e || b == e) return std::nullopt;
    return v;
  }

  std::optional<int64_t> parse_int(const std::string& s) {
    int64_t v = 0;
    const char* b = s.data();
    const char* e = s.data() + s.size();
    if (b != e && *b == '+') ++b;
    auto r = std::from_chars(b, e, v);
    if (r.ec != std::errc() || r.ptr != e || b == e) return std::nullopt;
    return v;
  }

  std::optional<ParamValue> convert(const ParamInfo& info, const YAML::Node& node,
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

  // ---- documents ---------------------------------------------------------------------------

  void load_document(const std::optional<std::string>& given_text, const std::string& file,
                     const std::string& prefix, const std::map<std::string, RawValue>& include_args,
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

    YAML::Node root;
    try {
      root = YAML::Load(*text);
    } catch (const YAML::Exception& e) {
      SourceLocation where{file, e.mark.line >= 0 ? e.mark.line + 1 : 0,
                           e.mark.column >= 0 ? e.mark.column + 1 : 0};
      error(where, "yaml-syntax", "YAML syntax error: " + e.msg);
      return;
    } catch (const std::exception& e) {
      error(SourceLocation{file, 0, 0}, "yaml-syntax", std::string("YAML error: ") + e.what());
      return;
    }
    if (!root.IsDefined() || root.IsNull()) {
      error(SourceLocation{file, 1, 1}, "empty-graph", "the graph file is empty",
            "a graph needs at least 'nodes:'");
      return;
    }
    if (!root.IsMap()) {
      error(at(file, root), "bad-structure",
            "a graph file must be a YAML map (name, params, "
            "include, nodes, edges)");
      return;
    }
    const std::string dir = fs::path(file).parent_path().string();
    include_stack_.push_back(canonical);
    check_keys(file, root,
               {"name", "description", "params", "inputs", "outputs", "include", "nodes", "edges",
                "topics"},
               "the graph");

    const bool top = prefix.empty() && !include_site;
    if (top) {
      if (root["name"] && root["name"].IsScalar()) graph_.name = root["name"].Scalar();
      if (root["description"] && root["description"].IsScalar())
        graph_.description = root["description"].Scalar();
      if (graph_.name.empty()) graph_.name = fs::path(file).stem().string();
    }

    Scope scope = load_params(root["params"], file, top, include_args, include_site);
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

  // ---- interfaces (inputs: / outputs:) -----------------------------------------------------

  void load_interface(const YAML::Node& root, const std::string& file, const std::string& prefix,
                      bool top) {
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

  void load_interface_ports(const YAML::Node& ports, const std::string& file,
                            const std::string& prefix, bool inputs, std::vector<RawPort>& out) {
    const char* what = inputs ? "inputs" : "outputs";
    if (!ports || ports.IsNull()) return;
    if (!ports.IsMap()) {
      error(at(file, ports), "bad-interface",
            std::string("'") + what + "' must be a map of name: {type, " +
                (inputs ? "to" : "from") + ", frame, doc}");
      return;
    }
    const auto& types = PortTypeRegistry::instance();
    std::vector<std::string> type_names;
    for (const auto* t : types.all()) type_names.push_back(t->name);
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
      if (inputs)
        check_keys(file, body, {"type", "to", "frame", "fields", "doc", "optional"}, label);
      else
        check_keys(file, body, {"type", "from", "frame", "fields", "doc"}, label);
      RawPort rp;
      rp.port.name = name;
      rp.port.where = at(file, key);
      const YAML::Node type = body["type"];
      if (!type || !type.IsScalar() || type.Scalar().empty()) {
        error(at(file, key), "bad-interface", label + " has no 'type'");
        continue;
      }
      if (!types.find(type.Scalar())) {
        std::string near = nearest_name(type.Scalar(), type_names);
        error(at(file, type), "unknown-type", label + ": unknown port type '" + type.Scalar() + "'",
              near.empty() ? "port types: " + join(type_names, ", ")
                           : "did you mean '" + near + "'?");
        continue;
      }
      rp.port.type = type.Scalar();
      if (const YAML::Node f = body["frame"]) {
        if (!f.IsScalar() || f.Scalar().empty()) {
          error(at(file, f), "bad-interface", label + ": 'frame' must name a frame");
          continue;
        }
        rp.port.contract.frame = f.Scalar();
      }
      if (const YAML::Node f = body["fields"]) {
        if (!f.IsSequence()) {
          error(at(file, f), "bad-interface", label + ": 'fields' must be a list of names");
          continue;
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
          continue;
        }
      }
      bool ok = true;
      if (inputs) {
        const YAML::Node to = body["to"];
        if (!to) {
          error(at(file, key), "bad-interface", label + " has no 'to' (the inputs it feeds)",
                "write to: NODE.PORT, a list of them, or [] for an input this file ignores");
          continue;
        }
        std::vector<YAML::Node> items;
        if (to.IsSequence()) {
          for (const auto& e : to) items.push_back(e);
        } else {
          items.push_back(to);
        }
        for (const auto& e : items) {
          auto ep = parse_endpoint(e, file, prefix, "to");
          if (!ep) {
            if (!e.IsScalar())
              error(at(file, e), "bad-endpoint", label + ": 'to' must be NODE.PORT");
            ok = false;
            continue;
          }
          rp.targets.push_back(*ep);
          rp.port.targets.push_back(e.Scalar());
        }
      } else {
        const YAML::Node from = body["from"];
        if (!from) {
          error(at(file, key), "bad-interface", label + " has no 'from' (the output it gives)");
          continue;
        }
        auto ep = parse_endpoint(from, file, prefix, "from");
        if (!ep) {
          if (!from.IsScalar())
            error(at(file, from), "bad-endpoint", label + ": 'from' must be NODE.PORT");
          continue;
        }
        rp.source = *ep;
        rp.port.source = from.Scalar();
      }
      if (ok) out.push_back(std::move(rp));
    }
  }

  Scope load_params(const YAML::Node& params, const std::string& file, bool top,
                    const std::map<std::string, RawValue>& include_args,
                    const std::optional<SourceLocation>& include_site) {
    Scope scope;
    if (params && !params.IsNull()) {
      if (!params.IsMap()) {
        error(at(file, params), "bad-structure", "'params' must be a map of name: default");
      } else {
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
      }
    }
    // Arguments of an include, then --set for the top file.
    std::vector<std::string> names;
    for (const auto& [k, v] : scope) names.push_back(k);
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
    if (top) {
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
      for (auto& p : graph_.params) {
        YAML::Emitter e;
        e << YAML::Flow << scope[p.name];
        p.value = e.c_str();
      }
    }
    (void)include_site;
    return scope;
  }

  void load_includes(const YAML::Node& inc, const std::string& file, const std::string& dir,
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
      auto fsub = substitute(f, scope, file);
      if (!fsub) continue;
      fs::path p = fsub->Scalar();
      if (p.is_relative() && !dir.empty()) p = fs::path(dir) / p;
      std::string path = p.lexically_normal().string();
      std::error_code ec;
      if (!fs::exists(path, ec)) {
        error(at(file, f), "include-missing", "included file '" + path + "' does not exist");
        continue;
      }
      std::string canonical = fs::weakly_canonical(path, ec).string();
      auto cycle_at = std::find(include_stack_.begin(), include_stack_.end(), canonical);
      if (cycle_at != include_stack_.end()) {
        std::vector<std::string> chain;
        for (auto it = cycle_at; it != include_stack_.end(); ++it)
          chain.push_back(fs::path(*it).filename().string());
        chain.push_back(fs::path(canonical).filename().string());
        error(at(file, f), "include-cycle", "include cycle: " + join(chain, " -> "));
        continue;
      }
      if (include_stack_.size() >= kMaxIncludeDepth) {
        error(at(file, f), "include-depth",
              "includes nest deeper than " + std::to_string(kMaxIncludeDepth) + " files");
        continue;
      }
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
      load_document(std::nullopt, path, prefix + as.Scalar() + "/", args, at(file, f));
    }
  }

  void load_nodes(const YAML::Node& nodes, const std::string& file, const std::string& dir,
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
      check_keys(file, body, {"type", "params", "on_error", "process", "doc"},
                 "node '" + name + "'");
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
      load_node_params(*info, node, body["params"], file, scope, at(file, key));
      graph_.nodes.push_back(std::move(node));
    }
  }

  void load_node_params(const NodeTypeInfo& info, GraphNode& node, const YAML::Node& params,
                        const std::string& file, const Scope& scope,
                        const SourceLocation& node_where) {
    std::map<std::string, RawValue> raw;
    std::vector<std::string> names;
    for (const auto& p : info.params) names.push_back(p.name);
    bool ok = true;
    if (params && !params.IsNull()) {
      if (!params.IsMap()) {
        error(at(file, params), "bad-structure",
              "node '" + node.name + "': 'params' must be a map");
        return;
      }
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
                "node '" + node.name + "' (" + info.name + ") has no parameter '" + pname + "'",
                near.empty() ? (names.empty() ? info.name + " takes no parameters"
                                              : "parameters: " + join(names, ", "))
                             : "did you mean '" + near + "'?");
          ok = false;
          continue;
        }
        if (raw.count(pname)) {
          error(at(file, it->first), "duplicate-param",
                "node '" + node.name + "': parameter '" + pname + "' given twice");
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
    }
    // --set node.param=value
    if (auto ov = node_overrides_.find(node.name); ov != node_overrides_.end()) {
      for (const auto& [pname, value] : ov->second) {
        used_node_overrides_.insert(node.name + "." + pname);
        if (!info.find_param(pname)) {
          std::string near = nearest_name(pname, names);
          error(SourceLocation{kCommandLine, 0, 0}, "unknown-param",
                "--set " + node.name + "." + pname + ": node '" + node.name + "' (" + info.name +
                    ") has no parameter '" + pname + "'",
                near.empty() ? "" : "did you mean '" + near + "'?");
          ok = false;
          continue;
        }
        raw[pname] = RawValue{value, SourceLocation{kCommandLine, 0, 0}};
      }
    }
    ParamValues values;
    std::vector<std::string> failed;
    if (!ok) failed.push_back("");  // an unknown or unreadable parameter: no cross-check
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

  std::optional<Endpoint> parse_endpoint(const YAML::Node& n, const std::string& file,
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

  void load_edges(const YAML::Node& edges, const std::string& file, const std::string& prefix) {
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

  void check_unused_overrides() {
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

  // ---- graph-level checks ------------------------------------------------------------------

  struct PortRef {
    size_t node;
    int port;
  };

  struct ResolvedOutput {
    std::string type;  // "" = unknown (fed by nothing)
    PortContract contract;
    bool resolved = false;
  };

  /// The interface an endpoint names ("AS.port" with AS an include that declares one), or null.
  const RawInterface* interface_of(const Endpoint& ep) const {
    if (ep.node.empty() || node_where_.count(ep.node)) return nullptr;
    auto it = interfaces_.find(ep.node);
    return it == interfaces_.end() ? nullptr : &it->second;
  }

  void interface_port_error(const Endpoint& ep, const RawInterface& iface, bool want_output) {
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

  /// An edge that names a node inside an included file that declares an interface must go
  /// through that interface; reports it and returns true when it does not.
  bool bypasses_interface(const Endpoint& ep, const std::string& edge_prefix) {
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

  /// The inner inputs an edge's 'to' reaches (through nested interfaces).
  std::vector<Endpoint> expand_to(const Endpoint& ep, int depth = 0) {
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

  /// The inner output an edge's 'from' names (through nested interfaces).
  std::optional<Endpoint> expand_from(const Endpoint& ep, int depth = 0) {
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

  /// Wires the edges through the sub-graphs' interfaces into edges_ (node to node).
  void expand_edges() {
    auto& fed = fed_inputs_;
    for (const auto& e : raw_edges_) {
      if (bypasses_interface(e.from, e.prefix) || bypasses_interface(e.to, e.prefix)) continue;
      const RawInterface* to_iface = interface_of(e.to);
      auto from = expand_from(e.from);
      std::vector<Endpoint> targets = expand_to(e.to);
      if (to_iface && to_iface->input(e.to.port)) fed.insert({e.to.node, e.to.port});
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
    for (const auto& [name, iface] : interfaces_) {
      if (name.empty()) continue;
      for (const auto& p : iface.inputs) {
        if (p.port.optional || fed.count({name, p.port.name})) continue;
        auto site = include_where_.find(name);
        error(
            site == include_where_.end() ? p.port.where : site->second, "missing-input",
            "sub-graph input '" + name + "." + p.port.name + "' (" + p.port.type + ") has no edge",
            "add an edge {from: SOME_NODE.PORT, to: " + name + "." + p.port.name + "}");
      }
    }
  }

  /// Does what an output carries meet what an interface port declares (type, frame, fields)?
  static bool conforms(const ResolvedOutput& out, const GraphPort& port) {
    if (!out.type.empty() && out.type != port.type) return false;
    if (!port.contract.frame.empty() && out.contract.frame != port.contract.frame) return false;
    for (const auto& f : port.contract.fields)
      if (std::find(out.contract.fields.begin(), out.contract.fields.end(), f) ==
          out.contract.fields.end())
        return false;
    return true;
  }

  void resolve_edges() {
    expand_edges();
    const auto& registry = NodeRegistry::instance();
    std::map<std::string, size_t> index;
    std::vector<std::string> node_names;
    for (size_t i = 0; i < graph_.nodes.size(); ++i) {
      index[graph_.nodes[i].name] = i;
      node_names.push_back(graph_.nodes[i].name);
    }
    std::vector<const NodeTypeInfo*> infos;
    for (const auto& n : graph_.nodes) infos.push_back(registry.find(n.type));
    // Each instance's own declaration: its ports may depend on its parameters.
    std::vector<NodeDecl> decls;
    for (size_t i = 0; i < graph_.nodes.size(); ++i) {
      decls.push_back(infos[i]->declare(graph_.nodes[i].params));
      for (const std::string& problem : check_decl(*infos[i], decls.back()))
        error(graph_.nodes[i].where, "bad-ports", "node '" + graph_.nodes[i].name + "': " + problem,
              "the node's parameters name its ports; each name must be unique");
    }

    auto find_node = [&](const Endpoint& ep) -> std::optional<size_t> {
      auto it = index.find(ep.node);
      if (it != index.end()) return it->second;
      if (node_where_.count(ep.node)) return std::nullopt;  // declared, already reported
      std::string near = nearest_name(ep.node, node_names);
      error(ep.where, "unknown-node", "edge names node '" + ep.node + "', which is not declared",
            near.empty() ? "nodes: " + join(node_names, ", ") : "did you mean '" + near + "'?");
      return std::nullopt;
    };

    struct Wire {
      PortRef from, to;
      const RawEdge* raw;
    };
    std::vector<Wire> wires;
    for (const auto& e : edges_) {
      auto a = find_node(e.from);
      auto b = find_node(e.to);
      if (!a || !b) continue;
      const NodeDecl& da = decls[*a];
      const NodeDecl& db = decls[*b];
      int out = da.output_index(e.from.port);
      int in = db.input_index(e.to.port);
      bool bad = false;
      if (out < 0) {
        port_error(e.from, *infos[*a], da, true);
        bad = true;
      }
      if (in < 0) {
        port_error(e.to, *infos[*b], db, false);
        bad = true;
      }
      if (!bad) wires.push_back(Wire{{*a, out}, {*b, in}, &e});
    }

    // Interface inputs: the top file's feed their targets from outside with the declared type
    // (the file validates alone); an included file's are fed by the including graph's edges. An
    // unfed one is reported at the interface, and inside the sub-graph it stands for its
    // declared type, so that one missing edge does not show as errors in the sub-graph.
    std::map<std::pair<size_t, int>, const RawPort*> external;
    std::set<std::pair<size_t, int>> interface_targets;
    for (const auto& [name, iface] : interfaces_) {
      for (const auto& p : iface.inputs) {
        for (const auto& t0 : p.targets) {
          for (const auto& t : expand_to(t0)) {
            auto it = index.find(t.node);
            if (it == index.end()) {
              if (!node_where_.count(t.node))
                error(t.where, "unknown-node",
                      "interface input '" + p.port.name + "' feeds node '" + t.node +
                          "', which is not declared");
              continue;
            }
            int in = decls[it->second].input_index(t.port);
            if (in < 0) {
              port_error(t, *infos[it->second], decls[it->second], false);
              continue;
            }
            if (name.empty() || !fed_inputs_.count({name, p.port.name}))
              external[{it->second, in}] = &p;
            else
              interface_targets.insert({it->second, in});
          }
        }
      }
    }

    // Fan-in and unconnected inputs.
    std::map<std::pair<size_t, int>, std::vector<const Wire*>> feeding;
    for (const auto& w : wires) feeding[{w.to.node, w.to.port}].push_back(&w);
    for (const auto& [key, ws] : feeding) {
      const auto& in = decls[key.first].inputs()[key.second];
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
    for (size_t i = 0; i < graph_.nodes.size(); ++i) {
      const auto& ins = decls[i].inputs();
      for (size_t k = 0; k < ins.size(); ++k) {
        const std::pair<size_t, int> key{i, static_cast<int>(k)};
        if (ins[k].optional || feeding.count(key) || external.count(key) ||
            interface_targets.count(key))
          continue;
        error(graph_.nodes[i].where, "missing-input",
              "input '" + graph_.nodes[i].name + "." + ins[k].name + "' (" + ins[k].type +
                  ") has no edge",
              "add an edge {from: SOME_NODE.PORT, to: " + graph_.nodes[i].name + "." + ins[k].name +
                  "}");
      }
    }

    // Cycles (Tarjan's strongly connected components).
    const size_t n = graph_.nodes.size();
    std::vector<std::vector<size_t>> adj(n);
    for (const auto& w : wires) adj[w.from.node].push_back(w.to.node);
    for (auto& a : adj) {
      std::sort(a.begin(), a.end());
      a.erase(std::unique(a.begin(), a.end()), a.end());
    }
    std::vector<bool> cyclic(n, false);
    report_cycles(adj, cyclic);

    // Types and contracts, in topological order.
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
    std::vector<std::vector<ResolvedOutput>> outputs(n);
    for (size_t i = 0; i < n; ++i) outputs[i].resize(decls[i].outputs().size());
    auto input_source = [&](size_t node, int port) -> const Wire* {
      auto it = feeding.find({node, port});
      return it == feeding.end() ? nullptr : it->second.front();
    };
    for (size_t u : order) {
      const NodeDecl& d = decls[u];
      for (size_t k = 0; k < d.outputs().size(); ++k) {
        const auto& od = d.outputs()[k];
        ResolvedOutput r;
        if (!od.same_as.empty()) {
          const int src = d.input_index(od.same_as);
          const Wire* w = input_source(u, src);
          if (w && w->raw->via_input &&
              !conforms(outputs[w->from.node][w->from.port], w->raw->via_input->port)) {
            // Reported at the edge; inside, the sub-graph sees what its interface declares.
            r.type = w->raw->via_input->port.type;
            r.contract = w->raw->via_input->port.contract;
          } else if (w) {
            r = outputs[w->from.node][w->from.port];
          } else if (auto x = external.find({u, src}); x != external.end()) {
            r.type = x->second->port.type;
            r.contract = x->second->port.contract;
          }
          if (!od.contract.frame.empty()) r.contract.frame = od.contract.frame;
          for (const auto& f : od.contract.fields)
            if (std::find(r.contract.fields.begin(), r.contract.fields.end(), f) ==
                r.contract.fields.end())
              r.contract.fields.push_back(f);
        } else {
          r.type = od.type;
          r.contract = od.contract;
        }
        if (!od.contract.frame_param.empty()) {
          auto it = graph_.nodes[u].params.find(od.contract.frame_param);
          if (it != graph_.nodes[u].params.end() && std::holds_alternative<std::string>(it->second))
            r.contract.frame = std::get<std::string>(it->second);
        }
        r.resolved = true;
        outputs[u][k] = r;
      }
    }
    // Does what `a` carries (type, frame, fields) satisfy what `b` takes? Reports and returns
    // false when it does not.
    auto check_feed = [&](const ResolvedOutput& out, const std::string& in_type,
                          const PortContract& in_contract, const std::string& a,
                          const std::string& b, const std::string& b_kind,
                          const SourceLocation& where, const std::string& lead = "edge ") {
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
    };
    for (const auto& w : wires) {
      if (cyclic[w.from.node] || cyclic[w.to.node]) continue;
      const ResolvedOutput& out = outputs[w.from.node][w.from.port];
      const auto& in = decls[w.to.node].inputs()[w.to.port];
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
    // The top file's interface inputs against the inputs they feed.
    for (const auto& [key, port] : external) {
      if (cyclic[key.first]) continue;
      const auto& in = decls[key.first].inputs()[key.second];
      ResolvedOutput out{port->port.type, port->port.contract, true};
      check_feed(out, in.type, in.contract, "'" + port->port.name + "'",
                 graph_.nodes[key.first].name + "." + in.name, "", port->port.where,
                 "interface input ");
    }
    // Interface outputs against what their sources carry.
    for (const auto& [name, iface] : interfaces_) {
      for (const auto& p : iface.outputs) {
        const std::string label = name.empty()
                                      ? "output '" + p.port.name + "'"
                                      : "sub-graph output '" + name + "." + p.port.name + "'";
        auto src = expand_from(*p.source);
        if (!src) continue;
        auto it = index.find(src->node);
        if (it == index.end()) {
          if (!node_where_.count(src->node))
            error(src->where, "unknown-node",
                  label + " comes from node '" + src->node + "', which is not declared");
          continue;
        }
        int k = decls[it->second].output_index(src->port);
        if (k < 0) {
          port_error(*src, *infos[it->second], decls[it->second], true);
          continue;
        }
        if (cyclic[it->second]) continue;
        const ResolvedOutput& r = outputs[it->second][k];
        const std::string from = src->node + "." + src->port;
        if (!r.type.empty() && r.type != p.port.type) {
          error(p.port.where, "type-mismatch",
                label + " is declared " + p.port.type + " but " + from + " carries " + r.type);
          continue;
        }
        const std::string& frame = p.port.contract.frame;
        if (!frame.empty() && r.contract.frame != frame) {
          error(p.port.where, "contract-mismatch",
                label + " is declared in frame '" + frame + "' but " + from +
                    (r.contract.frame.empty() ? " does not state its frame"
                                              : " is in frame '" + r.contract.frame + "'"));
        }
        for (const auto& f : p.port.contract.fields) {
          if (std::find(r.contract.fields.begin(), r.contract.fields.end(), f) ==
              r.contract.fields.end())
            error(p.port.where, "contract-mismatch",
                  label + " is declared with field '" + f + "' that " + from + " does not provide");
        }
      }
    }

    // The top file's interface as the resolved graph states it: node to node.
    if (auto top = interfaces_.find(""); top != interfaces_.end()) {
      for (size_t i = 0; i < graph_.inputs.size() && i < top->second.inputs.size(); ++i) {
        graph_.inputs[i].targets.clear();
        for (const auto& t0 : top->second.inputs[i].targets)
          for (const auto& t : expand_to(t0))
            graph_.inputs[i].targets.push_back(t.node + "." + t.port);
      }
      for (size_t i = 0; i < graph_.outputs.size() && i < top->second.outputs.size(); ++i)
        if (auto src = expand_from(*top->second.outputs[i].source))
          graph_.outputs[i].source = src->node + "." + src->port;
    }

    // Edges between processes: their type needs a codec of the transport.
    const ProcessTransport* transport = process_transport();
    for (const auto& w : wires) {
      const GraphNode& from = graph_.nodes[w.from.node];
      const GraphNode& to = graph_.nodes[w.to.node];
      if (from.process == to.process || cyclic[w.from.node] || cyclic[w.to.node]) continue;
      const std::string& type = outputs[w.from.node][w.from.port].type;
      const std::string label = "edge " + w.raw->from.node + "." + w.raw->from.port + " -> " +
                                w.raw->to.node + "." + w.raw->to.port + " crosses processes ('" +
                                from.process + "' -> '" + to.process + "')";
      if (!transport) {
        error(w.raw->where, "no-codec",
              label + " but this build has no transport between processes",
              "place both nodes in one process");
        continue;
      }
      if (type.empty()) {
        error(
            w.raw->where, "no-codec",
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

    for (const auto& w : wires) {
      GraphEdge ge;
      ge.from_node = w.raw->from.node;
      ge.from_port = w.raw->from.port;
      ge.to_node = w.raw->to.node;
      ge.to_port = w.raw->to.port;
      ge.queue_capacity = w.raw->queue_capacity;
      ge.queue_policy = w.raw->queue_policy;
      ge.type = outputs[w.from.node][w.from.port].type;
      ge.where = w.raw->where;
      graph_.edges.push_back(std::move(ge));
    }
  }

  void port_error(const Endpoint& ep, const NodeTypeInfo& info, const NodeDecl& d,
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
          "node '" + ep.node + "' (" + info.name + ") has no " +
              (want_output ? "output" : "input") + " '" + ep.port + "'",
          hint);
  }

  void report_cycles(const std::vector<std::vector<size_t>>& adj, std::vector<bool>& cyclic) {
    const size_t n = adj.size();
    std::vector<int> idx(n, -1), low(n, 0);
    std::vector<bool> on(n, false);
    std::vector<size_t> stack;
    int counter = 0;
    std::vector<std::vector<size_t>> sccs;
    // Iterative Tarjan (graphs may be large; no deep recursion).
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
    for (const auto& comp : sccs) {
      std::set<size_t> members(comp.begin(), comp.end());
      for (size_t v : comp) cyclic[v] = true;
      // Walk one cycle inside the component from its first-declared node.
      size_t start = *members.begin();
      std::vector<size_t> path{start};
      std::map<size_t, size_t> pos{{start, 0}};
      size_t cur = start;
      std::vector<std::string> names;
      while (true) {
        size_t nxt = SIZE_MAX;
        for (size_t w : adj[cur])
          if (members.count(w)) {
            nxt = w;
            if (w == start) break;
          }
        if (nxt == SIZE_MAX) break;
        if (pos.count(nxt)) {
          for (size_t k = pos[nxt]; k < path.size(); ++k)
            names.push_back(graph_.nodes[path[k]].name);
          names.push_back(graph_.nodes[nxt].name);
          break;
        }
        pos[nxt] = path.size();
        path.push_back(nxt);
        cur = nxt;
      }
      error(graph_.nodes[start].where, "cycle", "the graph has a cycle: " + join(names, " -> "),
            "data must flow one way; remove one of these edges");
    }
  }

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

}  // namespace

std::optional<Override> parse_override(const std::string& text) {
  auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) return std::nullopt;
  Override o{text.substr(0, eq), text.substr(eq + 1)};
  auto dot = o.key.rfind('.');
  if (dot == o.key.size() - 1) return std::nullopt;
  return o;
}

LoadResult load_graph_file(const std::string& path, const std::vector<Override>& overrides) {
  try {
    return Loader(overrides).load(std::nullopt, path);
  } catch (const std::exception& e) {
    LoadResult r;
    r.diagnostics.push_back(
        Diagnostic{SourceLocation{path, 0, 0}, "internal", std::string("loader: ") + e.what(), ""});
    return r;
  }
}

LoadResult load_graph_text(const std::string& text, const std::string& file,
                           const std::vector<Override>& overrides) {
  try {
    return Loader(overrides).load(text, file);
  } catch (const std::exception& e) {
    LoadResult r;
    r.diagnostics.push_back(
        Diagnostic{SourceLocation{file, 0, 0}, "internal", std::string("loader: ") + e.what(), ""});
    return r;
  }
}

const GraphNode* Graph::find_node(const std::string& node_name) const {
  for (const auto& n : nodes)
    if (n.name == node_name) return &n;
  return nullptr;
}

std::vector<std::string> Graph::processes() const {
  std::vector<std::string> out{kMainProcess};
  for (const auto& n : nodes)
    if (std::find(out.begin(), out.end(), n.process) == out.end()) out.push_back(n.process);
  return out;
}

namespace {
std::mutex& transport_mutex() {
  static std::mutex m;
  return m;
}
std::optional<ProcessTransport>& transport_slot() {
  static std::optional<ProcessTransport> t;
  return t;
}
}  // namespace

void register_process_transport(ProcessTransport transport) {
  std::sort(transport.port_types.begin(), transport.port_types.end());
  std::lock_guard lock(transport_mutex());
  transport_slot() = std::move(transport);
}

const ProcessTransport* process_transport() {
  std::lock_guard lock(transport_mutex());
  return transport_slot() ? &*transport_slot() : nullptr;
}

}  // namespace affordflow
