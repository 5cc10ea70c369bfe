// Per-hop overhead of the scheduler: N packets through a chain of H pass_through nodes.
// A hop is one edge: the packet is queued for a node, the node fires and emits it on.
// Run: build/bin/bench_scheduler --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <vector>

#include "affordflow/engine/graph.h"
#include "affordflow/engine/registry.h"
#include "affordflow/engine/scheduler.h"

namespace affordflow {
namespace {

struct Blob {
  std::vector<uint8_t> bytes;
};
}  // namespace
AFFORDFLOW_PORT_TYPE_NAME(Blob, "BenchBlob");
namespace {
AFFORDFLOW_REGISTER_PORT_TYPE(Blob, "BenchBlob", "bytes (benchmarks only)");

struct BlobSourceParams {
  int64_t count = 1000;
  int64_t bytes = 1;
  template <class V>
  void visit(V& v) {
    v("count", count, "packets", at_least(1));
    v("bytes", bytes, "payload size", at_least(1));
  }
};

/// Emits the same shared payload `count` times: what is measured is moving it, not making it.
class BlobSource : public Node {
 public:
  static constexpr const char* kType = "bench_blob_source";
  using Params = BlobSourceParams;
  struct Ports {
    OutputPort<Blob> out;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.doc("emits one shared payload count times").category("bench");
    return {d.output<Blob>("out", "payload")};
  }
  BlobSource(const Params& p, Ports ports)
      : p_(p),
        ports_(ports),
        blob_(std::make_shared<const Blob>(Blob{std::vector<uint8_t>(p.bytes, 7)})) {}
  Status process(ProcessContext& ctx) override {
    if (i_ == p_.count) {
      ctx.end_of_stream();
      return Status::Ok();
    }
    ctx.emit(ports_.out, blob_, i_++);
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
  std::shared_ptr<const Blob> blob_;
  int64_t i_ = 0;
};
AFFORDFLOW_REGISTER_NODE(BlobSource);

class BlobSink : public Node {
 public:
  static constexpr const char* kType = "bench_blob_sink";
  using Params = NoParams;
  struct Ports {
    InputPort<AnyValue> in;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.doc("touches one byte of every payload").category("bench");
    return {d.input<AnyValue>("in", "payload")};
  }
  BlobSink(const Params&, Ports ports) : ports_(ports) {}
  Status process(ProcessContext& ctx) override {
    sum_ += ctx.packet(ports_.in).get<Blob>().bytes[0];
    return Status::Ok();
  }

 private:
  Ports ports_;
  uint64_t sum_ = 0;
};
AFFORDFLOW_REGISTER_NODE(BlobSink);

Graph chain(int hops, int64_t count, int64_t bytes) {
  std::string yaml =
      "nodes:\n  src: {type: bench_blob_source, params: {count: " + std::to_string(count) +
      ", bytes: " + std::to_string(bytes) + "}}\n";
  for (int i = 0; i < hops - 1; ++i) yaml += "  p" + std::to_string(i) + ": {type: pass_through}\n";
  yaml += "  sink: {type: bench_blob_sink}\nedges:\n";
  std::string prev = "src.out";
  for (int i = 0; i < hops - 1; ++i) {
    yaml += "  - {from: " + prev + ", to: p" + std::to_string(i) + ".in}\n";
    prev = "p" + std::to_string(i) + ".out";
  }
  yaml += "  - {from: " + prev + ", to: sink.in}\n";
  LoadResult r = load_graph_text(yaml, "bench.yaml");
  if (!r.ok()) throw std::runtime_error(format_diagnostics(r.diagnostics));
  return *r.graph;
}

// Args: hops (edges in the chain), payload bytes.
void BM_ChainPerHop(benchmark::State& state) {
  const int hops = static_cast<int>(state.range(0));
  const int64_t bytes = state.range(1);
  const int64_t count = 20000;
  Graph g = chain(hops, count, bytes);
  RunOptions o;
  o.threads = 2;
  for (auto _ : state) {
    RunSummary s = run_graph(g, o);
    if (!s.ok) state.SkipWithError(s.error.c_str());
  }
  const double hop_count = static_cast<double>(count) * hops;
  state.counters["per_hop"] = benchmark::Counter(
      hop_count, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["hops_per_s"] =
      benchmark::Counter(hop_count, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ChainPerHop)
    ->ArgNames({"hops", "bytes"})
    ->Args({1, 1})
    ->Args({8, 1})
    ->Args({32, 1})
    ->Args({8, 1 << 20})
    ->Args({32, 1 << 20})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(0.5);

}  // namespace
}  // namespace affordflow

BENCHMARK_MAIN();
