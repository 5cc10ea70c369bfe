#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "../hostile_files.h"
#include "affordflow/engine/graph.h"
#include "affordflow/engine/registry.h"

namespace affordflow {
namespace {

namespace fs = std::filesystem;

// Tests run with the project root as working directory (see tests/CMakeLists.txt), so paths in
// diagnostics read "tests/data/graphs/...".
const fs::path kGolden = "tests/data/graphs";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<fs::path> golden(const std::string& prefix) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(kGolden)) {
    auto name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0 && e.path().extension() == ".yaml") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(GoldenGraphs, EveryValidCaseLoads) {
  auto files = golden("valid-");
  ASSERT_GE(files.size(), 2u);
  for (const auto& f : files) {
    LoadResult r = load_graph_file(f.string());
    EXPECT_TRUE(r.ok()) << f << "\n" << format_diagnostics(r.diagnostics);
  }
}

// Each invalid-NAME.yaml has invalid-NAME.expected: the exact diagnostics text. Set
// AFFORDFLOW_UPDATE_GOLDEN=1 to rewrite the .expected files (then review the diff).
TEST(GoldenGraphs, EveryInvalidCaseGivesThePinnedDiagnostics) {
  auto files = golden("invalid-");
  ASSERT_GE(files.size(), 12u);
  const bool update = std::getenv("AFFORDFLOW_UPDATE_GOLDEN") != nullptr;
  for (const auto& f : files) {
    // Edges between processes are checked against the transport's codecs: without the DDS area
    // (the asan preset skips it) there is none and the text differs.
    if (f.filename().string().find("-process") != std::string::npos && !process_transport())
      continue;
    LoadResult r = load_graph_file(f.string());
    if (r.ok()) {  // as `affordflow validate` checks it: written paths too
      r.diagnostics = check_write_paths(*r.graph, "runs/" + r.graph->name);
      r.graph.reset();
    }
    EXPECT_FALSE(r.ok()) << f;
    EXPECT_FALSE(r.diagnostics.empty()) << f;
    std::string got = format_diagnostics(r.diagnostics);
    fs::path expected = f;
    expected.replace_extension(".expected");
    if (update) {
      std::ofstream(expected) << got;
      continue;
    }
    ASSERT_TRUE(fs::exists(expected)) << "missing " << expected << "; got:\n" << got;
    EXPECT_EQ(got, slurp(expected)) << f;
    for (const auto& d : r.diagnostics) {
      EXPECT_EQ(d.where.file.rfind("tests/data/graphs/", 0), 0u) << d.where.file;
      EXPECT_GT(d.where.line, 0) << format_diagnostic(d);
    }
  }
}

TEST(Loader, ParamsSubstitutionAndIncludesResolve) {
  LoadResult r =
      load_graph_file((kGolden / "valid-params-and-include.yaml").string(), {{"factor", "3.5"}});
  ASSERT_TRUE(r.ok()) << format_diagnostics(r.diagnostics);
  const Graph& g = *r.graph;
  EXPECT_EQ(g.name, "params_and_include");
  const GraphNode* src = g.find_node("load/src");
  ASSERT_NE(src, nullptr);
  EXPECT_EQ(std::get<std::string>(src->params.at("path")), "../clouds/not_there.pcd");
  EXPECT_EQ(src->graph_dir, "tests/data/graphs");
  EXPECT_DOUBLE_EQ(std::get<double>(g.find_node("scale")->params.at("factor")), 3.5);
  EXPECT_EQ(std::get<std::string>(g.find_node("table")->params.at("path")), "stats_x3.5.csv");
  auto max = std::get<std::vector<double>>(g.find_node("crop")->params.at("max"));
  EXPECT_EQ(max, (std::vector<double>{0.35, 0.0, 0.15}));
  // Defaults are filled in.
  EXPECT_EQ(std::get<std::string>(src->params.at("non_finite")), "drop");
  ASSERT_EQ(g.edges.size(), 4u);
  EXPECT_EQ(g.edges[3].queue_capacity, 4u);
}

TEST(Loader, ProcessKeyPlacesNodesAndSurvivesTheResolvedGraph) {
  const std::string text = R"(
params: {where: tables}
nodes:
  tick: {type: counter, params: {count: 3}}
  pass: {type: pass_through, process: middle}
  table: {type: csv_sink, params: {path: t.csv}, process: "${where}"}
edges:
  - {from: tick.record, to: pass.in}
  - {from: pass.out, to: table.record}
)";
  LoadResult r = load_graph_text(text, "tests/data/graphs/placed.yaml");
  if (!process_transport()) {  // a build without the DDS area: nothing can cross
    ASSERT_FALSE(r.ok());
    EXPECT_NE(format_diagnostics(r.diagnostics).find("no transport between processes"),
              std::string::npos);
    return;
  }
  ASSERT_TRUE(r.ok()) << format_diagnostics(r.diagnostics);
  const Graph& g = *r.graph;
  EXPECT_EQ(g.find_node("tick")->process, kMainProcess);
  EXPECT_EQ(g.find_node("pass")->process, "middle");
  EXPECT_EQ(g.find_node("table")->process, "tables");
  EXPECT_EQ(g.processes(), (std::vector<std::string>{"main", "middle", "tables"}));
  for (const auto& e : g.edges) EXPECT_EQ(e.type, "Record") << e.from_node;  // same_as resolved
  LoadResult again = load_graph_text(graph_to_yaml(g), "tests/data/graphs/placed.yaml");
  ASSERT_TRUE(again.ok()) << format_diagnostics(again.diagnostics);
  EXPECT_EQ(again.graph->find_node("table")->process, "tables");
}

TEST(Loader, NodeOverrideFromTheCommandLine) {
  LoadResult r = load_graph_file((kGolden / "valid-minimal.yaml").string(),
                                 {{"count.count", "7"}, {"count.period_s", "0.5"}});
  ASSERT_TRUE(r.ok()) << format_diagnostics(r.diagnostics);
  EXPECT_EQ(std::get<int64_t>(r.graph->find_node("count")->params.at("count")), 7);
}

TEST(Loader, BadOverridesAreReported) {
  LoadResult r = load_graph_file(
      (kGolden / "valid-minimal.yaml").string(),
      {{"count.cont", "7"}, {"cuont.count", "1"}, {"nothing", "1"}, {"count.count", "-3"}});
  ASSERT_FALSE(r.ok());
  std::string text = format_diagnostics(r.diagnostics);
  EXPECT_NE(text.find("<command line>: error: --set count.cont: node 'count' (counter) has no "
                      "parameter 'cont' [unknown-param]\n  hint: did you mean 'count'?"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("--set cuont.count: the graph has no node 'cuont'"), std::string::npos)
      << text;
  EXPECT_NE(text.find("--set nothing: the graph declares no parameter 'nothing'"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("parameter 'count' is -3, outside the allowed range >= 0"), std::string::npos)
      << text;
}

TEST(Loader, ResolvedYamlLoadsAgainToTheSameGraph) {
  LoadResult r = load_graph_file((kGolden / "valid-params-and-include.yaml").string());
  ASSERT_TRUE(r.ok()) << format_diagnostics(r.diagnostics);
  std::string yaml = graph_to_yaml(*r.graph);
  LoadResult again = load_graph_text(yaml, "tests/data/graphs/resolved.yaml");
  ASSERT_TRUE(again.ok()) << format_diagnostics(again.diagnostics) << yaml;
  EXPECT_EQ(graph_to_yaml(*again.graph), yaml);
}

TEST(Loader, ContractFieldsAndFramesAreChecked) {
  LoadResult bad = load_graph_text(R"(
nodes:
  src: {type: cloud_file_source, params: {path: x}}
  use: {type: test_needs_normals}
edges:
  - {from: src.cloud, to: use.cloud}
)",
                                   "contract.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(format_diagnostics(bad.diagnostics),
            "contract.yaml:6:5: error: edge src.cloud -> use.cloud: use.cloud requires field "
            "'normals' that src.cloud does not provide [contract-mismatch]\n");
  LoadResult good = load_graph_text(R"(
nodes:
  src: {type: cloud_file_source, params: {path: x}}
  normals: {type: test_add_normals}
  pass: {type: pass_through}
  use: {type: test_needs_normals}
edges:
  - {from: src.cloud, to: normals.cloud}
  - {from: normals.out, to: pass.in}
  - {from: pass.out, to: use.cloud}
)",
                                    "contract.yaml");
  EXPECT_TRUE(good.ok()) << format_diagnostics(good.diagnostics);
}

TEST(Loader, NeverThrowsOnHostileInput) {
  std::vector<std::string> inputs = {
      "",
      std::string("\0\1\2\3", 4),
      "[[[[[[[[[[",
      "nodes: [1, 2, 3]",
      "nodes: {a: 1}",
      "edges: 5\nnodes: {}",
      "? [a, b]\n: c",
      "nodes:\n  a: {type: [x]}",
      "&a [*a]",
      "nodes: {a: {type: counter, params: {count: [1, [2, [3]]]}}}",
  };
  std::string deep(100000, '[');
  inputs.push_back(deep);
  std::string deep_map;
  for (int i = 0; i < 5000; ++i) deep_map += std::string(static_cast<size_t>(i % 40), ' ') + "a:\n";
  inputs.push_back(deep_map);
  for (const auto& in : inputs) {
    LoadResult r = load_graph_text(in, "hostile.yaml");
    EXPECT_FALSE(r.ok());
    EXPECT_FALSE(r.diagnostics.empty());
  }
}

TEST(Loader, LargeFileIsHandled) {
  // ~10 MB of valid YAML: a long list of comments and one tiny graph.
  std::string big = "nodes:\n  count: {type: counter}\n  table: {type: csv_sink}\n";
  big += "edges:\n  - {from: count.record, to: table.record}\n";
  std::string filler = "# " + std::string(98, 'x') + "\n";
  while (big.size() < 10u << 20) big += filler;
  LoadResult r = load_graph_text(big, "big.yaml");
  EXPECT_TRUE(r.ok()) << format_diagnostics(r.diagnostics);
  std::string too_big(17u << 20, ' ');
  LoadResult r2 = load_graph_text(too_big, "huge.yaml");
  ASSERT_FALSE(r2.ok());
  EXPECT_EQ(r2.diagnostics[0].code, "file-too-large");
}

TEST(Loader, BinaryDataIsNamedWithItsPosition) {
  LoadResult r = load_graph_text(std::string("nodes:\n  a\0b: {}\n", 17), "bin.yaml");
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(format_diagnostic(r.diagnostics[0]),
            "bin.yaml:2:4: error: the file holds a control byte (0x00); is it a YAML graph file? "
            "[binary-data]");
}

TEST(Registry, LookupsAndNearestNames) {
  const auto& reg = NodeRegistry::instance();
  EXPECT_NE(reg.find("counter"), nullptr);
  EXPECT_NE(reg.find("cloud_file_source"), nullptr);
  EXPECT_EQ(reg.find("no_such_node"), nullptr);
  EXPECT_TRUE(reg.check().empty()) << reg.check().front();
  EXPECT_EQ(nearest_name("countr", {"counter", "csv_sink"}), "counter");
  EXPECT_EQ(nearest_name("zzzzzz", {"counter", "csv_sink"}), "");
  EXPECT_NE(PortTypeRegistry::instance().find("PointCloud"), nullptr);
  const NodeTypeInfo* c = reg.find("counter");
  ASSERT_NE(c->find_param("count"), nullptr);
  EXPECT_EQ(c->find_param("count")->kind, ParamKind::kInt);
  EXPECT_EQ(c->decl.output_index("record"), 0);
}

TEST(Params, CheckAndText) {
  ParamInfo p{"x", ParamKind::kDouble, "", range(0, 1), 0.5};
  EXPECT_EQ(check_param_value(p, 0.5), "");
  EXPECT_EQ(check_param_value(p, 2.0), "is 2, outside the allowed range [0, 1]");
  ParamInfo e{"m", ParamKind::kString, "", one_of({"a", "b"}), std::string("a")};
  EXPECT_EQ(check_param_value(e, std::string("c")), "is 'c', not one of: a, b");
  EXPECT_EQ(param_value_text(std::vector<double>{1, 2.5}), "[1.0, 2.5]");
  EXPECT_EQ(param_value_text(std::string("a\"b")), "\"a\\\"b\"");
}

}  // namespace
}  // namespace affordflow

// Hostile graph files (tests/data/hostile/graph: alias bombs, deep nesting, an include of
// /dev/zero or of itself, NUL bytes, invalid UTF-8): diagnostics naming the file, within a second
// and 100 MB.
TEST(HostileFiles, GraphFilesAreClearErrors) {
  affordflow::testing::check_hostile_inputs("graph", [](const std::string& path) {
    const affordflow::LoadResult r = affordflow::load_graph_file(path);
    return r.ok() ? std::string() : affordflow::format_diagnostics(r.diagnostics);
  });
}

// Found by fuzz_graph_loader: a graph without nodes was written back as "nodes:" (null), which
// does not load again.
TEST(Loader, AGraphWithoutNodesLoadsAgainFromItsResolvedYaml) {
  const affordflow::LoadResult r = affordflow::load_graph_text("name: x\nnodes: {}\n", "g.yaml");
  ASSERT_TRUE(r.ok()) << affordflow::format_diagnostics(r.diagnostics);
  const std::string yaml = affordflow::graph_to_yaml(*r.graph);
  const affordflow::LoadResult again = affordflow::load_graph_text(yaml, "resolved.yaml");
  EXPECT_TRUE(again.ok()) << yaml << affordflow::format_diagnostics(again.diagnostics);
}
