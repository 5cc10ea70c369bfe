// libFuzzer target for the graph loader: arbitrary bytes must give diagnostics, never a crash,
// a hang or an exception; and a graph that loads must load again from its resolved YAML.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "affordflow/engine/graph.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace affordflow;
  std::string text(reinterpret_cast<const char*>(data), size);
  LoadResult r = load_graph_text(text, "fuzz.yaml");
  if (r.ok() != r.diagnostics.empty()) std::abort();
  for (const auto& d : r.diagnostics) {
    if (d.code.empty() || d.message.empty()) std::abort();
    (void)format_diagnostic(d);
  }
  if (r.ok()) {
    std::string yaml = graph_to_yaml(*r.graph);
    (void)graph_to_dot(*r.graph);
    (void)graph_to_mermaid(*r.graph);
    LoadResult again = load_graph_text(yaml, "fuzz-resolved.yaml");
    if (!again.ok()) {
      std::fprintf(stderr, "resolved graph does not load again:\n%s\n%s", yaml.c_str(),
                   format_diagnostics(again.diagnostics).c_str());
      std::abort();
    }
  }
  return 0;
}
