// `affordflow validate` and `affordflow graph`.
#include <nlohmann/json.hpp>

#include <iostream>

#include "affordflow/engine/graph.h"
#include "affordflow/engine/registry.h"
#include "cli/commands.h"

namespace affordflow::cli {

bool parse_overrides(const std::vector<std::string>& sets, std::vector<Override>& out) {
  for (const auto& s : sets) {
    auto o = parse_override(s);
    if (!o) {
      std::cerr << "error: --set expects param=value or node.param=value, got '" << s << "'\n";
      return false;
    }
    out.push_back(*o);
  }
  return true;
}

bool check_registry_or_report() {
  auto problems = NodeRegistry::instance().check();
  for (const auto& p : problems) std::cerr << "internal error: node registry: " << p << "\n";
  return problems.empty();
}

bool writes_stay_inside(const Graph& graph, const std::string& file, const std::string& run_dir,
                        const std::vector<std::string>& allowed) {
  auto outside = check_write_paths(graph, run_dir, allowed);
  if (outside.empty()) return true;
  std::cerr << format_diagnostics(outside);
  std::cerr << file << ": " << outside.size() << " error(s); nothing was run\n";
  return false;
}

void add_validate_command(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("validate", "check graph files without running them");
  auto files = std::make_shared<std::vector<std::string>>();
  auto sets = std::make_shared<std::vector<std::string>>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("graphs", *files, "graph files (YAML)")->required();
  cmd->add_option("--set", *sets, "override: param=value or node.param=value");
  cmd->add_flag("--json", *json, "print machine-readable diagnostics");
  auto allowed = std::make_shared<std::vector<std::string>>();
  cmd->add_option("--allow-write", *allowed,
                  "a directory outside the run directory that nodes may write to (repeatable), "
                  "as for 'affordflow run'");
  cmd->callback([=]() {
    if (!check_registry_or_report()) {
      *exit_code = 3;
      return;
    }
    std::vector<Override> overrides;
    if (!parse_overrides(*sets, overrides)) {
      *exit_code = 2;
      return;
    }
    bool all_ok = true;
    nlohmann::json report = nlohmann::json::array();
    for (const auto& f : *files) {
      LoadResult r = load_graph_file(f, overrides);
      if (r.ok()) {
        // As `affordflow run` would check it in its default run directory (runs/NAME-DATE).
        auto outside = check_write_paths(*r.graph, "runs/" + r.graph->name, *allowed);
        if (!outside.empty()) {
          r.diagnostics = std::move(outside);
          r.graph.reset();
        }
      }
      all_ok = all_ok && r.ok();
      if (*json) {
        report.push_back({{"file", f},
                          {"ok", r.ok()},
                          {"diagnostics", nlohmann::json::parse(diagnostics_json(r.diagnostics))}});
      } else if (r.ok()) {
        std::cout << f << ": ok (" << r.graph->nodes.size() << " nodes, " << r.graph->edges.size()
                  << " edges)\n";
      } else {
        std::cout << format_diagnostics(r.diagnostics);
        std::cout << f << ": " << r.diagnostics.size() << " error(s)\n";
      }
    }
    if (*json) std::cout << report.dump(2) << "\n";
    *exit_code = all_ok ? 0 : 1;
  });
}

void add_graph_command(CLI::App& app, int* exit_code) {
  auto* cmd =
      app.add_subcommand("graph", "print a graph as a picture source (Graphviz or Mermaid)");
  auto file = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>("dot");
  auto sets = std::make_shared<std::vector<std::string>>();
  cmd->add_option("graph", *file, "graph file (YAML)")->required();
  cmd->add_option("--format", *format, "dot or mermaid")
      ->check(CLI::IsMember({"dot", "mermaid"}))
      ->capture_default_str();
  cmd->add_option("--set", *sets, "override: param=value or node.param=value");
  cmd->callback([=]() {
    std::vector<Override> overrides;
    if (!parse_overrides(*sets, overrides)) {
      *exit_code = 2;
      return;
    }
    LoadResult r = load_graph_file(*file, overrides);
    if (!r.ok()) {
      std::cerr << format_diagnostics(r.diagnostics);
      *exit_code = 1;
      return;
    }
    std::cout << (*format == "dot" ? graph_to_dot(*r.graph) : graph_to_mermaid(*r.graph));
    *exit_code = 0;
  });
}

}  // namespace affordflow::cli
