#include <gtest/gtest.h>

#include <algorithm>

#include <thread>

#include "affordflow/engine/graph.h"
#include "affordflow/engine/scheduler.h"
#include "test_nodes.h"

namespace affordflow {
namespace {

using test::Recorder;

Graph load(const std::string& yaml) {
  LoadResult r = load_graph_text(yaml, "test.yaml");
  EXPECT_TRUE(r.ok()) << format_diagnostics(r.diagnostics);
  return r.graph ? *r.graph : Graph{};
}

RunSummary run(const std::string& yaml, int threads = 2, const std::atomic<int>* stop = nullptr) {
  Recorder::instance().clear();
  RunOptions o;
  o.threads = threads;
  o.stop_requests = stop;
  o.run_dir = ::testing::TempDir();
  return run_graph(load(yaml), o);
}

const NodeStats& stats(const RunSummary& s, const std::string& name) {
  for (const auto& n : s.nodes)
    if (n.name == name) return n;
  throw std::runtime_error("no node " + name);
}

class SchedulerThreads : public ::testing::TestWithParam<int> {};

TEST_P(SchedulerThreads, ChainKeepsOrderAndLosesNothing) {
  RunSummary s = run(R"(
nodes:
  src: {type: test_source, params: {count: 5000}}
  a: {type: test_work}
  b: {type: test_work}
  c: {type: test_work}
  sink: {type: test_sink}
edges:
  - {from: src.out, to: a.in}
  - {from: a.out, to: b.in}
  - {from: b.out, to: c.in}
  - {from: c.out, to: sink.in}
)",
                     GetParam());
  ASSERT_TRUE(s.ok) << s.error;
  auto got = Recorder::instance().get("sink");
  ASSERT_EQ(got.size(), 5000u);
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].value, static_cast<int64_t>(i));
    EXPECT_EQ(got[i].timestamp_ns, static_cast<int64_t>(i));
    EXPECT_EQ(got[i].sequence, i);
  }
  EXPECT_EQ(stats(s, "sink").packets_in(), 5000u);
  EXPECT_EQ(stats(s, "sink").drops(), 0u);
  EXPECT_EQ(stats(s, "src").packets_out, 5000u);
}

TEST_P(SchedulerThreads, FanOutAndSameTimestampJoin) {
  RunSummary s = run(R"(
nodes:
  src: {type: test_source, params: {count: 2000}}
  left: {type: test_work}
  right: {type: test_work}
  add: {type: test_add}
  sink: {type: test_sink}
edges:
  - {from: src.out, to: left.in}
  - {from: src.out, to: right.in}
  - {from: left.out, to: add.a}
  - {from: right.out, to: add.b}
  - {from: add.sum, to: sink.in}
)",
                     GetParam());
  ASSERT_TRUE(s.ok) << s.error;
  auto got = Recorder::instance().get("sink");
  ASSERT_EQ(got.size(), 2000u);
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].value, 2 * static_cast<int64_t>(i));
}

INSTANTIATE_TEST_SUITE_P(Threads, SchedulerThreads, ::testing::Values(1, 2, 4, 8));

TEST(Scheduler, BackPressureSlowsTheProducerAndDropsNothing) {
  RunSummary s = run(R"(
nodes:
  src: {type: test_source, params: {count: 200, count_production: true}}
  sink: {type: test_sink, params: {sleep_us: 300, count_consumption: true}}
edges:
  - {from: src.out, to: sink.in, queue: 4}
)");
  ASSERT_TRUE(s.ok) << s.error;
  EXPECT_EQ(Recorder::instance().get("sink").size(), 200u);
  EXPECT_EQ(stats(s, "sink").drops(), 0u);
  // The producer could never run ahead of the consumer by more than the queue (+1 in hand).
  EXPECT_LE(Recorder::instance().max_in_flight.load(), 4 + 2);

  // The same measure without back-pressure (a queue that holds everything): the producer runs
  // far ahead, so the bound above is what the small queue enforces.
  s = run(R"(
nodes:
  src: {type: test_source, params: {count: 200, count_production: true}}
  sink: {type: test_sink, params: {sleep_us: 300, count_consumption: true}}
edges:
  - {from: src.out, to: sink.in, queue: 1000}
)");
  ASSERT_TRUE(s.ok) << s.error;
  EXPECT_EQ(Recorder::instance().get("sink").size(), 200u);
  EXPECT_GT(Recorder::instance().max_in_flight.load(), 50);
}

TEST(Scheduler, DropOldestCountsEveryDrop) {
  RunSummary s = run(R"(
nodes:
  src: {type: test_source, params: {count: 300}}
  sink: {type: test_sink, params: {sleep_us: 200}}
edges:
  - {from: src.out, to: sink.in, queue: 2, policy: drop_oldest}
)");
  ASSERT_TRUE(s.ok) << s.error;
  auto got = Recorder::instance().get("sink");
  const auto& st = stats(s, "sink");
  EXPECT_GT(st.inputs[0].dropped_full, 0u);
  EXPECT_EQ(got.size() + st.inputs[0].dropped_full, 300u);
  EXPECT_EQ(st.inputs[0].received, 300u);
  // What arrives is still in order, and the newest value is never dropped.
  for (size_t i = 1; i < got.size(); ++i) EXPECT_LT(got[i - 1].value, got[i].value);
  EXPECT_EQ(got.back().value, 299);
}

TEST(Scheduler, CollectGathersTheWholeStreamAtEndOfStream) {
  RunSummary s = run(R"(
nodes:
  src: {type: test_source, params: {count: 1000, start: 1}}
  collect: {type: test_collect}
  count: {type: test_sink}
  sum: {type: test_sink}
edges:
  - {from: src.out, to: collect.in}
  - {from: collect.count, to: count.in}
  - {from: collect.sum, to: sum.in}
)");
  ASSERT_TRUE(s.ok) << s.error;
  ASSERT_EQ(Recorder::instance().get("count").size(), 1u);
  EXPECT_EQ(Recorder::instance().get("count")[0].value, 1000);
  EXPECT_EQ(Recorder::instance().get("sum")[0].value, 1000 * 1001 / 2);
  EXPECT_EQ(stats(s, "collect").fired, 1u);
}

TEST(Scheduler, EndOfStreamReachesEveryNodeInOrder) {
  RunSummary s = run(R"(
nodes:
  src: {type: test_source, params: {count: 37}}
  a: {type: test_count_on_finish}
  b: {type: test_count_on_finish}
  sink: {type: test_sink}
edges:
  - {from: src.out, to: a.in}
  - {from: a.out, to: b.in}
  - {from: b.out, to: sink.in}
)");
  ASSERT_TRUE(s.ok) << s.error;
  // a forwards 37 values and then, in finish(), its count; b does the same: 37 + 1 + 1.
  auto got = Recorder::instance().get("sink");
  ASSERT_EQ(got.size(), 39u);
  EXPECT_EQ(got[37].value, 37);  // a's end-of-stream count, after all data
  EXPECT_EQ(got[38].value, 38);  // b saw 37 values + a's count
}

TEST(Scheduler, SameTimestampDropsUnmatchedPacketsAndCountsThem) {
  RunSummary s = run(R"(
nodes:
  all: {type: test_source, params: {count: 100}}
  even: {type: test_source, params: {count: 100, every: 2}}
  add: {type: test_add}
  sink: {type: test_sink}
edges:
  - {from: all.out, to: add.a}
  - {from: even.out, to: add.b}
  - {from: add.sum, to: sink.in}
)");
  ASSERT_TRUE(s.ok) << s.error;
  auto got = Recorder::instance().get("sink");
  ASSERT_EQ(got.size(), 50u);
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].value, 4 * static_cast<int64_t>(i));
  // 50 odd values on input a had no partner; the last odd (99) may arrive after b ended.
  const auto& a = stats(s, "add").inputs[0];
  EXPECT_EQ(a.dropped_unsynced + a.dropped_after_end, 50u);
}

TEST(Scheduler, LatestFiresOnEveryPacketWithTheOtherInputsLatestValue) {
  RunSummary s = run(R"(
nodes:
  a: {type: test_source, params: {count: 5, step_ns: 10}}
  b: {type: test_source, params: {count: 1, start: 7}}
  l: {type: test_latest}
  sink: {type: test_sink}
edges:
  - {from: a.out, to: l.a}
  - {from: b.out, to: l.b}
  - {from: l.out, to: sink.in}
)");
  ASSERT_TRUE(s.ok) << s.error;
  auto got = Recorder::instance().get("sink");
  // b's one value (t=0) pairs with every value of a.
  ASSERT_EQ(got.size(), 5u);
  for (size_t i = 0; i < got.size(); ++i)
    EXPECT_EQ(got[i].value, 1000 * static_cast<int64_t>(i) + 7);
}

// kMerge: every packet of both inputs, one per firing, in timestamp order (ties: input a
// first), the same with any thread count.
TEST(Scheduler, MergeTakesEveryPacketInTimestampOrder) {
  const std::string graph = R"(
nodes:
  a: {type: test_source, params: {count: 300, step_ns: 10}}
  b: {type: test_source, params: {count: 100, step_ns: 25, start: 0}}
  m: {type: test_merge}
  sink: {type: test_sink}
edges:
  - {from: a.out, to: m.a}
  - {from: b.out, to: m.b}
  - {from: m.out, to: sink.in}
)";
  std::vector<int64_t> first;
  for (int threads : {1, 2, 4, 8}) {
    RunSummary s = run(graph, threads);
    ASSERT_TRUE(s.ok) << s.error;
    auto got = Recorder::instance().get("sink");
    ASSERT_EQ(got.size(), 400u) << threads;
    std::vector<int64_t> values;
    for (size_t i = 0; i < got.size(); ++i) {
      values.push_back(got[i].value);
      if (i > 0) {
        EXPECT_LE(got[i - 1].timestamp_ns, got[i].timestamp_ns) << i;
      }
    }
    // At t = 50: a's value 5 before b's value 2.
    const auto a5 = std::find(values.begin(), values.end(), 5);
    const auto b2 = std::find(values.begin(), values.end(), 1000002);
    EXPECT_LT(a5, b2);
    if (first.empty()) first = values;
    EXPECT_EQ(values, first) << threads << " threads";
  }
  // An unconnected optional input does not hold the merge back.
  RunSummary s = run(R"(
nodes:
  a: {type: test_source, params: {count: 50}}
  m: {type: test_merge}
  sink: {type: test_sink}
edges:
  - {from: a.out, to: m.a}
  - {from: m.out, to: sink.in}
)");
  ASSERT_TRUE(s.ok) << s.error;
  EXPECT_EQ(Recorder::instance().get("sink").size(), 50u);
}

TEST(Scheduler, ErrorStopsTheRunNamingNodeTypeAndTimestamp) {
  RunSummary s = run(R"(
nodes:
  src: {type: test_source, params: {count: 100000, step_ns: 1000}}
  bad: {type: test_work, params: {fail_at: 42}}
  sink: {type: test_sink}
edges:
  - {from: src.out, to: bad.in}
  - {from: bad.out, to: sink.in}
)");
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.error.find("node 'bad' (test_work)"), std::string::npos) << s.error;
  EXPECT_NE(s.error.find("timestamp 42000 ns"), std::string::npos) << s.error;
  EXPECT_NE(s.error.find("value 42 is bad"), std::string::npos) << s.error;
  EXPECT_LT(Recorder::instance().get("sink").size(), 100000u);
}

TEST(Scheduler, ExceptionInANodeIsAnErrorToo) {
  RunSummary s = run(R"(
nodes:
  src: {type: test_source, params: {count: 10}}
  sink: {type: test_sink, params: {fail_at: 3}}
edges:
  - {from: src.out, to: sink.in}
)");
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.error.find("node 'sink' (test_sink)"), std::string::npos) << s.error;
  EXPECT_NE(s.error.find("sink exploded"), std::string::npos) << s.error;
}

TEST(Scheduler, SkipPolicyCountsErrorsAndGoesOn) {
  RunSummary s = run(R"(
nodes:
  src: {type: test_source, params: {count: 10}}
  bad: {type: test_work, params: {fail_at: 4}, on_error: skip}
  sink: {type: test_sink}
edges:
  - {from: src.out, to: bad.in}
  - {from: bad.out, to: sink.in}
)");
  ASSERT_TRUE(s.ok) << s.error;
  EXPECT_EQ(stats(s, "bad").errors, 1u);
  EXPECT_EQ(Recorder::instance().get("sink").size(), 9u);
}

TEST(Scheduler, StopRequestEndsAnEndlessGraphCleanly) {
  std::atomic<int> stop{0};
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    stop = 1;
  });
  RunSummary s = run(R"(
nodes:
  src: {type: test_source, params: {count: 0}}
  a: {type: test_work, params: {sleep_us: 100}}
  sink: {type: test_sink}
edges:
  - {from: src.out, to: a.in}
  - {from: a.out, to: sink.in}
)",
                     2, &stop);
  stopper.join();
  ASSERT_TRUE(s.ok) << s.error;
  EXPECT_TRUE(s.interrupted);
  // Everything the source emitted was drained through the chain: a clean stop loses nothing.
  EXPECT_GT(stats(s, "src").packets_out, 0u);
  EXPECT_EQ(Recorder::instance().get("sink").size(), stats(s, "src").packets_out);
  EXPECT_EQ(stats(s, "sink").drops() + stats(s, "a").drops(), 0u);
}

// A node's report_progress() reaches the run's progress callback (what `affordflow run` prints)
// and is cleared once the node has finished.
TEST(Scheduler, NodeProgressReachesTheProgressCallback) {
  Recorder::instance().clear();
  Recorder::instance().progress_seen = false;
  RunOptions o;
  o.threads = 2;
  o.run_dir = ::testing::TempDir();
  o.progress_period_s = 0.005;
  std::string seen_stage;
  double seen_fraction = -1;
  o.progress = [&](const RunSummary& s) {
    const NodeStats& p = stats(s, "p");
    if (!Recorder::instance().progress_seen && p.stage == "step" && p.fraction == 0.5) {
      seen_stage = p.stage;
      seen_fraction = p.fraction;
      Recorder::instance().progress_seen = true;
    }
  };
  RunSummary s = run_graph(load(R"(
nodes:
  src: {type: test_source, params: {count: 8}}
  p: {type: test_progress}
edges:
  - {from: src.out, to: p.in}
)"),
                           o);
  ASSERT_TRUE(s.ok) << s.error;
  EXPECT_EQ(seen_stage, "step");
  EXPECT_EQ(seen_fraction, 0.5);
  EXPECT_EQ(stats(s, "p").stage, "");  // finished: nothing left to report
}

TEST(Scheduler, StallIsReportedInsteadOfHanging) {
  // add.b only ever gets value 0; add.a fills up, which blocks src, which starves the filter:
  // no node can run. Without timestamp bounds this is a stall, and it must be reported.
  RunSummary s = run(R"(
nodes:
  src: {type: test_source, params: {count: 1000}}
  filter: {type: test_work, params: {keep_below: 1}}
  add: {type: test_add}
  sink: {type: test_sink}
edges:
  - {from: src.out, to: add.a}
  - {from: src.out, to: filter.in}
  - {from: filter.out, to: add.b}
  - {from: add.sum, to: sink.in}
)");
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.error.find("stalled"), std::string::npos) << s.error;
  EXPECT_NE(s.error.find("node 'add' (test_add)"), std::string::npos) << s.error;
}

TEST(Scheduler, OpenFailureNamesTheNode) {
  Recorder::instance().clear();
  LoadResult r = load_graph_text(R"(
nodes:
  src: {type: cloud_file_source, params: {path: /nonexistent/dir/x.pcd}}
  sink: {type: pass_through}
edges:
  - {from: src.cloud, to: sink.in}
)",
                                 "t.yaml");
  ASSERT_TRUE(r.ok()) << format_diagnostics(r.diagnostics);
  RunOptions o;
  o.run_dir = ::testing::TempDir();
  RunSummary s = run_graph(*r.graph, o);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.error.find("node 'src' (cloud_file_source) failed to open"), std::string::npos)
      << s.error;
}

}  // namespace
}  // namespace affordflow
