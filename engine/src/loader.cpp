// Graph loading: YAML -> resolved, validated Graph. Collects every diagnostic of a file instead
// of stopping at the first, and never throws on bad input. The passes are spread over
// loader_yaml.cpp (text, YAML, keys), loader_includes.cpp (documents, includes, graph parameters,
// ${name}, --set), loader_nodes.cpp, loader_interface.cpp (inputs:/outputs:), loader_edges.cpp
// and loader_contracts.cpp (the graph-level checks); loader_internal.h is what they share.
#include <algorithm>
#include <map>
#include <mutex>
#include <tuple>

#include "affordflow/engine/graph.h"
#include "loader_internal.h"

namespace affordflow {

namespace loader_detail {

namespace {

/// Reading order: per file (in the order files were first named), by position. One problem
/// found on two paths (e.g. a nested interface reached twice) is kept once.
void sort_diagnostics(std::vector<Diagnostic>& diags) {
  std::map<std::string, size_t> file_order;
  for (const auto& d : diags) file_order.emplace(d.where.file, file_order.size());
  std::stable_sort(diags.begin(), diags.end(), [&](const Diagnostic& a, const Diagnostic& b) {
    auto ka = std::make_tuple(file_order[a.where.file], a.where.line, a.where.column);
    auto kb = std::make_tuple(file_order[b.where.file], b.where.line, b.where.column);
    return ka < kb;
  });
  diags.erase(std::unique(diags.begin(), diags.end(),
                          [](const Diagnostic& a, const Diagnostic& b) {
                            return a.where.file == b.where.file && a.where.line == b.where.line &&
                                   a.where.column == b.where.column && a.code == b.code &&
                                   a.message == b.message;
                          }),
              diags.end());
}

}  // namespace

LoadResult Loader::load(const std::optional<std::string>& text, const std::string& file) {
  graph_.file = file;
  load_document(text, file, "", {}, std::nullopt);
  check_unused_overrides();
  resolve_edges();
  LoadResult result;
  sort_diagnostics(diags_);
  result.diagnostics = std::move(diags_);
  if (result.diagnostics.empty()) result.graph = std::move(graph_);
  return result;
}

}  // namespace loader_detail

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
    return loader_detail::Loader(overrides).load(std::nullopt, path);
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
    return loader_detail::Loader(overrides).load(text, file);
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
