// The node API: typed port handles, ports named by parameters, and one parameter resolver and
// one emit check shared by the graph runtime (loader + scheduler) and the test harness.
#include <gtest/gtest.h>

#include <string>

#include "affordflow/engine/graph.h"
#include "affordflow/engine/registry.h"
#include "affordflow/engine/scheduler.h"
#include "affordflow/engine/testing.h"
#include "test_nodes.h"

namespace affordflow {
namespace {

using test::TestInt;

/// What the harness says of bad parameters (its exception text).
std::string harness_error(const ParamValues& params) {
  NodeEnvironment env;
  env.name = "n";
  try {
    NodeHarness h("test_ports", params, env);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

/// What the loader says of the same parameters, written in a graph (messages, one per line).
std::string loader_error(const std::string& params_yaml) {
  LoadResult r =
      load_graph_text("nodes:\n  n: {type: test_ports, params: " + params_yaml + "}\n", "t.yaml");
  std::string out;
  for (const auto& d : r.diagnostics) {
    if (d.code == "missing-input") continue;  // the graph has no edges; not a parameter problem
    out += (out.empty() ? "" : "\n") + d.message;
  }
  return out;
}

TEST(NodeApi, HarnessAndLoaderRejectTheSameParametersWithTheSameWords) {
  struct Case {
    ParamValues values;
    std::string yaml;
  };
  const Case cases[] = {
      {{{"label", std::string("x")}, {"lo", 11.0}}, "{label: x, lo: 11.0}"},  // range
      {{{"label", std::string("x")}, {"lo", 2.0}, {"hi", 1.0}}, "{label: x, lo: 2.0, hi: 1.0}"},
      {{{"lo", 0.5}}, "{lo: 0.5}"},  // required
      {{{"label", std::string("x")}, {"names", std::vector<std::string>{}}},
       "{label: x, names: []}"},  // list size
      {{{"label", std::string("x")}, {"colour", std::string("red")}},
       "{label: x, colour: red}"},  // unknown
  };
  for (const auto& c : cases) {
    const std::string from_harness = harness_error(c.values);
    const std::string from_loader = loader_error(c.yaml);
    EXPECT_FALSE(from_harness.empty()) << c.yaml;
    EXPECT_EQ(from_harness, from_loader) << c.yaml;
  }
  // And both accept good values.
  EXPECT_EQ(harness_error({{"label", std::string("x")}}), "");
  EXPECT_EQ(loader_error("{label: x}"), "");
}

TEST(NodeApi, HarnessAndSchedulerRejectTheSameEmit) {
  NodeHarness h("test_bad_emit");
  Status s = h.run_source(1);
  ASSERT_FALSE(s.ok());
  const std::string expected =
      "emitted a packet of the wrong C++ type on output 'out' (declared TestInt)";
  EXPECT_NE(s.message().find(expected), std::string::npos) << s.message();

  LoadResult r = load_graph_text(R"(
nodes:
  bad: {type: test_bad_emit}
  sink: {type: test_sink}
edges:
  - {from: bad.out, to: sink.in}
)",
                                 "t.yaml");
  ASSERT_TRUE(r.ok()) << format_diagnostics(r.diagnostics);
  RunOptions o;
  o.threads = 2;
  o.run_dir = ::testing::TempDir();
  RunSummary run = run_graph(*r.graph, o);
  ASSERT_FALSE(run.ok);
  EXPECT_NE(run.error.find(expected), std::string::npos) << run.error;
}

TEST(NodeApi, PortsFollowTheParameters) {
  const auto* info = NodeRegistry::instance().find("test_ports");
  ASSERT_NE(info, nullptr);
  ParamValues values{{"label", std::string("x")},
                     {"names", std::vector<std::string>{"left", "middle", "right"}}};
  ASSERT_TRUE(resolve_params(*info, "n", values).empty());
  NodeDecl d = info->declare(values);
  ASSERT_EQ(d.inputs().size(), 3u);
  EXPECT_EQ(d.inputs()[1].name, "middle");
  EXPECT_EQ(d.inputs()[1].type, "TestInt");  // from PortType<TestInt>, not a string in the node

  // A graph wires the named ports; a port that the parameters do not name is an error.
  const std::string head = R"(
nodes:
  a: {type: test_source, params: {count: 3}}
  b: {type: test_source, params: {count: 3}}
  sum: {type: test_ports, params: {label: x, names: [left, right]}}
  sink: {type: test_sink}
edges:
  - {from: a.out, to: sum.left}
  - {from: sum.sum, to: sink.in}
)";
  LoadResult ok = load_graph_text(head + "  - {from: b.out, to: sum.right}\n", "t.yaml");
  ASSERT_TRUE(ok.ok()) << format_diagnostics(ok.diagnostics);
  test::Recorder::instance().clear();
  RunOptions o;
  o.threads = 2;
  o.run_dir = ::testing::TempDir();
  RunSummary run = run_graph(*ok.graph, o);
  ASSERT_TRUE(run.ok) << run.error;
  auto got = test::Recorder::instance().get("sink");
  ASSERT_EQ(got.size(), 3u);
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].value, 2 * static_cast<int64_t>(i));

  LoadResult bad = load_graph_text(head + "  - {from: b.out, to: sum.middle}\n", "t.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(format_diagnostics(bad.diagnostics).find("has no input 'middle'"), std::string::npos)
      << format_diagnostics(bad.diagnostics);

  // Two ports of one name: the instance's declaration is rejected, naming the node.
  LoadResult twice = load_graph_text(
      "nodes:\n  sum: {type: test_ports, params: {label: x, names: [a, a]}}\n", "t.yaml");
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(
      format_diagnostics(twice.diagnostics).find("node 'sum': test_ports: port 'a' declared twice"),
      std::string::npos)
      << format_diagnostics(twice.diagnostics);
}

TEST(NodeApi, EveryRegisteredDeclarationIsSound) {
  for (const auto& problem : NodeRegistry::instance().check()) ADD_FAILURE() << problem;
}

}  // namespace
}  // namespace affordflow
