#include "test_nodes.h"

#include <chrono>

#include "affordflow/engine/registry.h"

namespace affordflow::test {

Recorder& Recorder::instance() {
  static Recorder r;
  return r;
}
void Recorder::clear() {
  std::lock_guard lock(mu_);
  data_.clear();
  produced = consumed = max_in_flight = 0;
}
void Recorder::add(const std::string& sink, Received r) {
  std::lock_guard lock(mu_);
  data_[sink].push_back(r);
}
std::vector<Received> Recorder::get(const std::string& sink) {
  std::lock_guard lock(mu_);
  return data_[sink];
}

AFFORDFLOW_REGISTER_PORT_TYPE(TestInt, "TestInt", "an integer (engine tests only)");

namespace {

void note_in_flight() {
  auto& r = Recorder::instance();
  int64_t f = r.produced.load() - r.consumed.load();
  int64_t m = r.max_in_flight.load();
  while (f > m && !r.max_in_flight.compare_exchange_weak(m, f)) {
  }
}

struct SourceParams {
  int64_t count = 10;
  int64_t start = 0;
  int64_t step_ns = 1;
  int64_t every = 1;  ///< emit only values divisible by this (to make streams misaligned)
  bool count_production = false;
  template <class V>
  void visit(V& v) {
    v("count", count, "number of values (0 = endless until stopped)", at_least(0));
    v("start", start, "first value");
    v("step_ns", step_ns, "timestamp step", at_least(0));
    v("every", every, "emit only multiples of this", at_least(1));
    v("count_production", count_production, "update the recorder's produced counter");
  }
};

class TestSource : public Node {
 public:
  static constexpr const char* kType = "test_source";
  using Params = SourceParams;
  struct Ports {
    OutputPort<TestInt> out;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.doc("emits TestInt values start, start+1, ...").category("test");
    return {d.output<TestInt>("out", "values")};
  }
  TestSource(const Params& p, Ports ports) : p_(p), ports_(ports) {}
  Status process(ProcessContext& ctx) override {
    if (ctx.stop_requested() || (p_.count > 0 && i_ >= p_.count)) {
      ctx.end_of_stream();
      return Status::Ok();
    }
    int64_t v = p_.start + i_;
    int64_t ts = i_ * p_.step_ns;
    ++i_;
    if (v % p_.every != 0) return Status::Ok();
    if (p_.count_production) {
      Recorder::instance().produced++;
      note_in_flight();
    }
    ctx.emit(ports_.out, std::make_shared<const TestInt>(TestInt{v}), ts);
    if (p_.count == 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
  int64_t i_ = 0;
};
AFFORDFLOW_REGISTER_NODE(TestSource);

struct WorkParams {
  int64_t sleep_us = 0;
  int64_t fail_at = -1;
  int64_t keep_below = INT64_MAX;
  bool count_consumption = false;
  template <class V>
  void visit(V& v) {
    v("sleep_us", sleep_us, "time spent per packet", at_least(0));
    v("fail_at", fail_at, "fail on this value (-1: never)");
    v("keep_below", keep_below, "forward only values below this");
    v("count_consumption", count_consumption, "update the recorder's consumed counter");
  }
};

class TestWork : public Node {
 public:
  static constexpr const char* kType = "test_work";
  using Params = WorkParams;
  struct Ports {
    InputPort<TestInt> in;
    OutputPort<TestInt> out;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.doc("forwards values, optionally slowly or failing").category("test");
    return {d.input<TestInt>("in", "values").queue(4), d.output<TestInt>("out", "the same values")};
  }
  TestWork(const Params& p, Ports ports) : p_(p), ports_(ports) {}
  Status process(ProcessContext& ctx) override {
    const auto& v = ctx.get(ports_.in);
    if (p_.sleep_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(p_.sleep_us));
    if (p_.count_consumption) Recorder::instance().consumed++;
    if (v.value == p_.fail_at) return Status::Error("value " + std::to_string(v.value) + " is bad");
    if (v.value < p_.keep_below) ctx.emit(ports_.out, ctx.packet(ports_.in));
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
};
AFFORDFLOW_REGISTER_NODE(TestWork);

/// Forwards values; at end-of-stream emits how many it saw.
class TestCountOnFinish : public Node {
 public:
  static constexpr const char* kType = "test_count_on_finish";
  using Params = NoParams;
  struct Ports {
    InputPort<TestInt> in;
    OutputPort<TestInt> out;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.doc("forwards values, then their count at end-of-stream").category("test");
    return {d.input<TestInt>("in", "values"), d.output<TestInt>("out", "values, then the count")};
  }
  TestCountOnFinish(const Params&, Ports ports) : ports_(ports) {}
  Status process(ProcessContext& ctx) override {
    ++n_;
    ctx.emit(ports_.out, ctx.packet(ports_.in));
    return Status::Ok();
  }
  Status finish(ProcessContext& ctx) override {
    ctx.emit(ports_.out, std::make_shared<const TestInt>(TestInt{n_}), INT64_MAX);
    return Status::Ok();
  }

 private:
  Ports ports_;
  int64_t n_ = 0;
};
AFFORDFLOW_REGISTER_NODE(TestCountOnFinish);

/// Reports progress value / 10 per packet; at value 5 waits (at most 10 s) until the test saw it.
class TestProgress : public Node {
 public:
  static constexpr const char* kType = "test_progress";
  using Params = NoParams;
  struct Ports {
    InputPort<TestInt> in;
  };
  static Ports declare(NodeDecl& d, const Params&) { return {d.input<TestInt>("in", "values")}; }
  TestProgress(const Params&, Ports ports) : ports_(ports) {}
  Status process(ProcessContext& ctx) override {
    const int64_t v = ctx.get(ports_.in).value;
    ctx.report_progress("step", static_cast<double>(v) / 10.0);
    if (v == 5) {
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (!Recorder::instance().progress_seen && std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return Status::Ok();
  }

 private:
  Ports ports_;
};
AFFORDFLOW_REGISTER_NODE(TestProgress);

class TestSink : public Node {
 public:
  static constexpr const char* kType = "test_sink";
  using Params = WorkParams;
  struct Ports {
    InputPort<TestInt> in;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.doc("records what it receives").category("test");
    return {d.input<TestInt>("in", "values").allow_fan_in()};
  }
  TestSink(const Params& p, Ports ports) : p_(p), ports_(ports) {}
  Status open(const NodeEnvironment& env) override {
    name_ = env.name;
    return Status::Ok();
  }
  Status process(ProcessContext& ctx) override {
    if (p_.sleep_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(p_.sleep_us));
    if (p_.count_consumption) Recorder::instance().consumed++;
    const Packet& p = ctx.packet(ports_.in);
    if (p.get<TestInt>().value == p_.fail_at) throw std::runtime_error("sink exploded");
    Recorder::instance().add(name_, Received{p.get<TestInt>().value, p.timestamp_ns, p.sequence});
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
  std::string name_;
};
AFFORDFLOW_REGISTER_NODE(TestSink);

/// Sums two inputs of one timestamp.
class TestAdd : public Node {
 public:
  static constexpr const char* kType = "test_add";
  using Params = NoParams;
  struct Ports {
    InputPort<TestInt> a, b;
    OutputPort<TestInt> sum;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.doc("a + b for packets of one timestamp").category("test");
    return {d.input<TestInt>("a", ""), d.input<TestInt>("b", ""), d.output<TestInt>("sum", "")};
  }
  TestAdd(const Params&, Ports ports) : ports_(ports) {}
  Status process(ProcessContext& ctx) override {
    int64_t s = ctx.get(ports_.a).value + ctx.get(ports_.b).value;
    ctx.emit(ports_.sum, std::make_shared<const TestInt>(TestInt{s}));
    return Status::Ok();
  }

 private:
  Ports ports_;
};
AFFORDFLOW_REGISTER_NODE(TestAdd);

/// a + latest b.
class TestLatest : public Node {
 public:
  static constexpr const char* kType = "test_latest";
  using Params = NoParams;
  struct Ports {
    InputPort<TestInt> a, b;
    OutputPort<TestInt> out;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.doc("a * 1000 + latest b").category("test").sync(SyncPolicy::kLatest);
    return {d.input<TestInt>("a", ""), d.input<TestInt>("b", ""), d.output<TestInt>("out", "")};
  }
  TestLatest(const Params&, Ports ports) : ports_(ports) {}
  Status process(ProcessContext& ctx) override {
    int64_t s = ctx.get(ports_.a).value * 1000 + ctx.get(ports_.b).value;
    ctx.emit(ports_.out, std::make_shared<const TestInt>(TestInt{s}));
    return Status::Ok();
  }

 private:
  Ports ports_;
};
AFFORDFLOW_REGISTER_NODE(TestLatest);

/// Merges two streams: each firing has exactly one input; emits input * 1000000 + value.
class TestMerge : public Node {
 public:
  static constexpr const char* kType = "test_merge";
  using Params = NoParams;
  struct Ports {
    InputPort<TestInt> a, b;
    OutputPort<TestInt> out;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.doc("input index * 1e6 + value, one firing per packet").category("test");
    d.sync(SyncPolicy::kMerge);
    return {d.input<TestInt>("a", ""), d.input<TestInt>("b", "").make_optional(),
            d.output<TestInt>("out", "")};
  }
  TestMerge(const Params&, Ports ports) : ports_(ports) {}
  Status process(ProcessContext& ctx) override {
    if (ctx.has(ports_.a) == ctx.has(ports_.b))
      return Status::Error("merge fired with both or no input");
    const int64_t v =
        ctx.has(ports_.a) ? ctx.get(ports_.a).value : 1000000 + ctx.get(ports_.b).value;
    ctx.emit(ports_.out, std::make_shared<const TestInt>(TestInt{v}));
    return Status::Ok();
  }

 private:
  Ports ports_;
};
AFFORDFLOW_REGISTER_NODE(TestMerge);

/// Collects a whole stream and emits its count and its sum.
class TestCollect : public Node {
 public:
  static constexpr const char* kType = "test_collect";
  using Params = NoParams;
  struct Ports {
    InputPort<TestInt> in;
    OutputPort<TestInt> count, sum;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.doc("count and sum of a whole stream").category("test");
    return {d.input<TestInt>("in", "").make_collect(), d.output<TestInt>("count", ""),
            d.output<TestInt>("sum", "")};
  }
  TestCollect(const Params&, Ports ports) : ports_(ports) {}
  Status process(ProcessContext& ctx) override {
    int64_t sum = 0;
    for (const auto& p : ctx.collected(ports_.in)) sum += p.get<TestInt>().value;
    auto n = static_cast<int64_t>(ctx.collected(ports_.in).size());
    ctx.emit(ports_.count, std::make_shared<const TestInt>(TestInt{n}));
    ctx.emit(ports_.sum, std::make_shared<const TestInt>(TestInt{sum}));
    return Status::Ok();
  }

 private:
  Ports ports_;
};
AFFORDFLOW_REGISTER_NODE(TestCollect);

/// Requires a hand-frame input with normals (contract checks).
class TestNeedsNormals : public Node {
 public:
  static constexpr const char* kType = "test_needs_normals";
  using Params = NoParams;
  struct Ports {
    InputPort<PointCloud> cloud;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.doc("takes a PointCloud in the hand frame with normals").category("test");
    return {d.input<PointCloud>("cloud", "").frame("hand").fields({"normals"})};
  }
  TestNeedsNormals(const Params&, Ports) {}
  Status process(ProcessContext&) override { return Status::Ok(); }
};
AFFORDFLOW_REGISTER_NODE(TestNeedsNormals);

/// Adds normals (contract producer for tests).
class TestAddNormals : public Node {
 public:
  static constexpr const char* kType = "test_add_normals";
  using Params = NoParams;
  struct Ports {
    InputPort<PointCloud> cloud;
    OutputPort<PointCloud> out;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.doc("claims to add normals").category("test");
    return {d.input<PointCloud>("cloud", ""),
            d.output<PointCloud>("out", "").same_type_as("cloud").fields({"normals"})};
  }
  TestAddNormals(const Params&, Ports ports) : ports_(ports) {}
  Status process(ProcessContext& ctx) override {
    ctx.emit(ports_.out, ctx.packet(ports_.cloud));
    return Status::Ok();
  }

 private:
  Ports ports_;
};
AFFORDFLOW_REGISTER_NODE(TestAddNormals);

}  // namespace
// ---- typed ports and the shared checks (test_node_api.cpp) -------------------------------

struct CheckedParams {
  double lo = 0.0;
  double hi = 1.0;
  std::string label;
  std::vector<std::string> names{"a"};
  template <class V>
  void visit(V& v) {
    v("lo", lo, "lower bound", range(0.0, 10.0));
    v("hi", hi, "upper bound", range(0.0, 10.0));
    v("label", label, "a name that must be given", non_empty());
    v("names", names, "one input port per name", non_empty());
  }
  std::string validate() const { return lo < hi ? "" : "lo must be below hi"; }
};

/// One input per parameter-named port, summed: declare() sees the parameters.
class TestPorts : public Node {
 public:
  static constexpr const char* kType = "test_ports";
  using Params = CheckedParams;
  struct Ports {
    std::vector<InputPort<TestInt>> in;
    OutputPort<TestInt> sum;
  };
  static Ports declare(NodeDecl& d, const Params& p) {
    d.doc("sums one value from each input named by 'names'").category("test");
    Ports ports;
    for (const auto& n : p.names) ports.in.push_back(d.input<TestInt>(n, "a value"));
    ports.sum = d.output<TestInt>("sum", "the sum");
    return ports;
  }
  TestPorts(const Params&, Ports ports) : ports_(std::move(ports)) {}
  Status process(ProcessContext& ctx) override {
    int64_t s = 0;
    for (const auto& in : ports_.in)
      if (ctx.has(in)) s += ctx.get(in).value;
    ctx.emit(ports_.sum, std::make_shared<const TestInt>(TestInt{s}));
    return Status::Ok();
  }

 private:
  Ports ports_;
};
AFFORDFLOW_REGISTER_NODE(TestPorts);

/// A source whose emit breaks its declaration: a packet of another C++ type on a TestInt port.
class TestBadEmit : public Node {
 public:
  static constexpr const char* kType = "test_bad_emit";
  using Params = NoParams;
  struct Ports {
    OutputPort<TestInt> out;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.doc("emits a packet of the wrong type").category("test");
    return {d.output<TestInt>("out", "declared TestInt")};
  }
  TestBadEmit(const Params&, Ports ports) : ports_(ports) {}
  Status process(ProcessContext& ctx) override {
    // Untyped on purpose: typed emits of the wrong type do not compile.
    ctx.emit(ports_.out, make_packet<std::string>(std::string("not an int"), 0));
    ctx.end_of_stream();
    return Status::Ok();
  }

 private:
  Ports ports_;
};
AFFORDFLOW_REGISTER_NODE(TestBadEmit);

}  // namespace affordflow::test
