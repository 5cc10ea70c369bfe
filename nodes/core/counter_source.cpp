// counter: a source of numbered Records, optionally paced in wall-clock time.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/registry.h"
#include "affordflow/types/record.h"

namespace affordflow {
namespace {

struct CounterParams {
  int64_t count = 10;
  double period_s = 0.0;
  bool realtime = false;

  template <class V>
  void visit(V& v) {
    v("count", count,
      "number of records to emit; 0 with realtime and period_s > 0 runs until stopped",
      at_least(0));
    v("period_s", period_s, "timestamp step in seconds: record i has timestamp i * period_s",
      at_least(0.0));
    v("realtime", realtime, "emit at period_s wall-clock pace instead of as fast as possible");
  }
};

class CounterSource : public Node {
 public:
  static constexpr const char* kType = "counter";
  using Params = CounterParams;

  struct Ports {
    OutputPort<Record> record;
  };

  static Ports declare(NodeDecl& d, const Params&) {
    d.category("core");
    d.doc(
        "Emits `count` records {index (int64), time_s (double, seconds)}; record i has "
        "timestamp i * period_s.");
    return {d.output<Record>("record", "columns index, time_s")};
  }

  CounterSource(const Params& p, Ports ports)
      : p_(p),
        ports_(ports),
        period_ns_(static_cast<int64_t>(std::llround(p.period_s * 1e9))),
        columns_(std::make_shared<const std::vector<std::string>>(
            std::vector<std::string>{"index", "time_s"})) {}

  Status process(ProcessContext& ctx) override {
    const bool endless = p_.count == 0 && p_.realtime && period_ns_ > 0;
    if (ctx.stop_requested() || (!endless && next_ >= p_.count)) {
      ctx.end_of_stream();
      return Status::Ok();
    }
    const int64_t timestamp_ns = next_ * period_ns_;
    if (p_.realtime && period_ns_ > 0) {
      const auto now = std::chrono::steady_clock::now();
      if (next_ == 0) start_ = now;
      const auto due = start_ + std::chrono::nanoseconds(timestamp_ns);
      for (auto t = now; t < due; t = std::chrono::steady_clock::now()) {
        if (ctx.stop_requested()) {
          ctx.end_of_stream();
          return Status::Ok();
        }
        std::this_thread::sleep_for(
            std::min<std::chrono::steady_clock::duration>(due - t, std::chrono::milliseconds(10)));
      }
    }
    auto record = std::make_shared<Record>();
    record->columns = columns_;
    record->values = {RecordValue(next_), RecordValue(static_cast<double>(timestamp_ns) * 1e-9)};
    ctx.emit(ports_.record, std::move(record), timestamp_ns);
    ++next_;
    if (!endless && next_ >= p_.count) ctx.end_of_stream();
    return Status::Ok();
  }

 private:
  Params p_;
  Ports ports_;
  int64_t period_ns_;
  std::shared_ptr<const std::vector<std::string>> columns_;
  int64_t next_ = 0;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

AFFORDFLOW_REGISTER_NODE(CounterSource);

}  // namespace affordflow
