// Thread-pool scheduler.
//
// Each node instance has one mutex guarding its input queues and state. A node is in the ready
// queue at most once (state kQueued) and runs on one worker at a time (kRunning), so node code is
// never re-entered. Back-pressure never blocks a worker: a node whose blocking downstream queue is
// full is simply not fired, and the consumer wakes it when it pops from that queue. Packets are
// delivered to downstream queues inside emit(), so fan-out shares one shared_ptr and never copies.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "affordflow/engine/registry.h"
#include "affordflow/engine/scheduler.h"

namespace affordflow {

namespace {

using Clock = std::chrono::steady_clock;

struct NodeRt;

struct InputRt {
  const InputPortDecl* decl = nullptr;
  std::deque<Packet> queue;
  std::atomic<size_t> size{0};  // queue.size(), readable without the lock (room checks)
  size_t capacity = 16;
  QueuePolicy policy = QueuePolicy::kBlock;
  bool connected = false;
  int open_producers = 0;
  bool draining = false;  // the node can no longer fire: everything arriving is dropped
  bool has_latest = false;
  Packet latest;
  std::vector<Packet> collected;
  std::vector<NodeRt*> producers;
  std::atomic<uint64_t> received{0}, dropped_full{0}, dropped_unsynced{0}, dropped_after_end{0};
};

struct Link {
  NodeRt* target;
  int input;
};

enum class State { kIdle, kQueued, kRunning, kFinished };
enum class Action { kNone, kFire, kFinish };

struct NodeRt {
  std::mutex mu;
  const GraphNode* gnode = nullptr;
  const NodeTypeInfo* info = nullptr;
  NodeDecl decl;  // for this instance's parameters
  std::unique_ptr<Node> node;
  NodeEnvironment env;
  std::vector<std::unique_ptr<InputRt>> inputs;
  std::vector<std::vector<Link>> outputs;
  std::vector<std::optional<std::type_index>> output_types;  // nullopt: same_as (any)
  std::vector<uint64_t> out_seq;
  State state = State::kIdle;
  bool is_source = false;
  bool is_collect = false;
  bool collect_fired = false;
  bool source_ended = false;
  int connected_inputs = 0;
  // Firing buffer: only the running worker touches it.
  std::vector<Packet> firing;
  int64_t firing_ts = 0;
  std::atomic<uint64_t> fired{0}, packets_out{0}, errors{0}, busy_ns{0};
  std::mutex progress_mu;  // report_progress() may come from a node's own threads
  std::string stage;
  double fraction = 0;
  bool progress_closed = false;  // finished: later reports are ignored
};

const Packet kEmptyPacket{};

class Run;

class ContextImpl final : public ProcessContext {
 public:
  ContextImpl(Run& run, NodeRt& n) : run_(run), n_(n) {}
  const Packet& input(int index) const override {
    if (index < 0 || index >= static_cast<int>(n_.firing.size())) {
      if (index < 0) throw std::runtime_error("asked for an input port this node does not declare");
      return kEmptyPacket;
    }
    return n_.firing[index];
  }
  const std::vector<Packet>& collected(int index) const override {
    if (index < 0 || index >= static_cast<int>(n_.inputs.size()))
      throw std::runtime_error("asked for an input port this node does not declare");
    return n_.inputs[index]->collected;
  }
  int64_t timestamp() const override { return n_.firing_ts; }
  void emit(int output, Packet packet) override;
  void end_of_stream() override { eos_ = true; }
  bool stop_requested() const override;
  void report_progress(const std::string& stage, double fraction) override {
    std::lock_guard lock(n_.progress_mu);
    if (n_.progress_closed) return;
    n_.stage = stage;
    n_.fraction = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0;
  }
  const NodeEnvironment& env() const override { return n_.env; }
  bool eos() const { return eos_; }

 private:
  Run& run_;
  NodeRt& n_;
  bool eos_ = false;
};

class Run {
 public:
  Run(const Graph& graph, const RunOptions& options) : graph_(graph), options_(options) {}

  RunSummary execute();
  void deliver(NodeRt& target, int input, const Packet& p);
  bool stop_requested() const { return stop_.load() || aborting_.load(); }

 private:
  bool build(std::string& error);
  void worker_loop();
  void enqueue_locked(NodeRt& n);
  void schedule(NodeRt& n) {
    std::lock_guard lock(n.mu);
    enqueue_locked(n);
  }
  void run_node(NodeRt& n);
  Action decide(NodeRt& n, std::vector<NodeRt*>& wake);
  bool has_room(const NodeRt& n) const;
  void fire(NodeRt& n);
  void finish(NodeRt& n);
  void fail(NodeRt& n, const std::string& message, bool on_packet);
  std::string stall_report();
  RunSummary snapshot() const;

  const Graph& graph_;
  RunOptions options_;
  std::vector<std::unique_ptr<NodeRt>> nodes_;

  std::mutex ready_mu_;
  std::condition_variable ready_cv_;
  std::deque<NodeRt*> ready_;
  int sleepers_ = 0;
  bool shutdown_ = false;

  std::mutex done_mu_;
  std::condition_variable done_cv_;  // notified when the last node finishes
  std::atomic<int> active_{0};
  std::atomic<size_t> finished_{0};
  std::atomic<bool> stop_{false}, aborting_{false};
  std::mutex error_mu_;
  std::string error_;
  Clock::time_point start_;
  int threads_ = 1;
};

void ContextImpl::emit(int output, Packet packet) {
  if (std::string e = emit_problem(n_.decl, n_.output_types, output, packet); !e.empty())
    throw std::runtime_error(e);
  packet.sequence = n_.out_seq[output]++;
  n_.packets_out.fetch_add(1, std::memory_order_relaxed);
  for (const Link& l : n_.outputs[output]) run_.deliver(*l.target, l.input, packet);
}

bool ContextImpl::stop_requested() const {
  return run_.stop_requested();
}

bool Run::build(std::string& error) {
  const auto& registry = NodeRegistry::instance();
  std::map<std::string, NodeRt*> by_name;
  for (const auto& gn : graph_.nodes) {
    auto n = std::make_unique<NodeRt>();
    n->gnode = &gn;
    n->info = registry.find(gn.type);
    if (!n->info) {
      error = "node '" + gn.name + "': unknown node type '" + gn.type + "'";
      return false;
    }
    n->decl = n->info->declare(gn.params);
    const NodeDecl& d = n->decl;
    n->env = NodeEnvironment{gn.name,          gn.type,  gn.graph_dir,
                             options_.run_dir, threads_, options_.allowed_write_dirs};
    for (const auto& in : d.inputs()) {
      auto rt = std::make_unique<InputRt>();
      rt->decl = &in;
      rt->capacity = std::max<size_t>(1, in.queue_capacity);
      rt->policy = in.queue_policy;
      n->is_collect = n->is_collect || in.collect;
      n->inputs.push_back(std::move(rt));
    }
    n->outputs.resize(d.outputs().size());
    n->out_seq.assign(d.outputs().size(), 0);
    n->output_types = output_types(d);
    for (size_t k = 0; k < d.outputs().size(); ++k) {
      const auto& out = d.outputs()[k];
      if (out.same_as.empty() && !n->output_types[k]) {
        error = "node type '" + gn.type + "': output '" + out.name + "' has unregistered type '" +
                out.type + "'";
        return false;
      }
    }
    n->is_source = d.inputs().empty();
    n->firing.resize(d.inputs().size());
    by_name[gn.name] = n.get();
    nodes_.push_back(std::move(n));
  }
  for (const auto& e : graph_.edges) {
    NodeRt* a = by_name.at(e.from_node);
    NodeRt* b = by_name.at(e.to_node);
    int out = a->decl.output_index(e.from_port);
    int in = b->decl.input_index(e.to_port);
    if (out < 0 || in < 0) {
      error = "edge " + e.from_node + "." + e.from_port + " -> " + e.to_node + "." + e.to_port +
              " names an unknown port";
      return false;
    }
    a->outputs[out].push_back(Link{b, in});
    InputRt& rt = *b->inputs[in];
    if (!rt.connected) b->connected_inputs++;
    rt.connected = true;
    rt.open_producers++;
    if (std::find(rt.producers.begin(), rt.producers.end(), a) == rt.producers.end())
      rt.producers.push_back(a);
    if (e.queue_capacity) rt.capacity = *e.queue_capacity;
    if (e.queue_policy) rt.policy = *e.queue_policy;
  }
  for (auto& n : nodes_) {
    try {
      n->node = n->info->create(n->gnode->params);
    } catch (const std::exception& ex) {
      error =
          "node '" + n->gnode->name + "' (" + n->gnode->type + "): cannot be created: " + ex.what();
      return false;
    }
  }
  return true;
}

void Run::enqueue_locked(NodeRt& n) {
  if (n.state != State::kIdle) return;
  n.state = State::kQueued;
  active_.fetch_add(1);
  std::lock_guard lock(ready_mu_);
  ready_.push_back(&n);
  if (sleepers_ > 0) ready_cv_.notify_one();
}

void Run::deliver(NodeRt& t, int input, const Packet& p) {
  std::lock_guard lock(t.mu);
  InputRt& in = *t.inputs[input];
  in.received.fetch_add(1, std::memory_order_relaxed);
  if (in.draining || t.state == State::kFinished) {
    in.dropped_after_end.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  if (in.decl->collect) {
    in.collected.push_back(p);
    return;  // collect nodes fire at end-of-stream only
  }
  if (in.policy == QueuePolicy::kDropOldest && in.queue.size() >= in.capacity) {
    in.queue.pop_front();
    in.dropped_full.fetch_add(1, std::memory_order_relaxed);
  }
  in.queue.push_back(p);
  in.size.store(in.queue.size());
  enqueue_locked(t);
}

bool Run::has_room(const NodeRt& n) const {
  for (const auto& links : n.outputs) {
    for (const Link& l : links) {
      const InputRt& in = *l.target->inputs[l.input];
      if (in.policy == QueuePolicy::kBlock && !in.decl->collect && in.size.load() >= in.capacity)
        return false;
    }
  }
  return true;
}

// Under n.mu. Picks what the node does next and fills n.firing for kFire.
Action Run::decide(NodeRt& n, std::vector<NodeRt*>& wake) {
  if (n.state == State::kFinished || aborting_.load()) return Action::kNone;
  auto pop = [&](InputRt& in) {
    Packet p = std::move(in.queue.front());
    bool was_full = in.queue.size() >= in.capacity;
    in.queue.pop_front();
    in.size.store(in.queue.size());
    if (was_full && in.policy == QueuePolicy::kBlock)
      wake.insert(wake.end(), in.producers.begin(), in.producers.end());
    return p;
  };
  if (n.is_source) {
    if (n.source_ended || stop_.load()) return Action::kFinish;
    return has_room(n) ? Action::kFire : Action::kNone;
  }
  if (n.is_collect) {
    for (const auto& in : n.inputs)
      if (in->connected && in->open_producers > 0) return Action::kNone;
    if (n.collect_fired) return Action::kFinish;
    n.collect_fired = true;
    n.firing_ts = 0;
    for (const auto& in : n.inputs)
      if (!in->collected.empty())
        n.firing_ts = std::max(n.firing_ts, in->collected.back().timestamp_ns);
    return Action::kFire;
  }
  if (n.connected_inputs == 0) return Action::kFinish;
  if (!has_room(n)) return Action::kNone;

  if (n.decl.sync() == SyncPolicy::kSameTimestamp) {
    while (true) {
      int64_t ts_max = INT64_MIN;
      for (const auto& in : n.inputs) {
        if (!in->connected) continue;
        if (in->queue.empty()) return in->open_producers == 0 ? Action::kFinish : Action::kNone;
        ts_max = std::max(ts_max, in->queue.front().timestamp_ns);
      }
      bool aligned = true;
      for (auto& in : n.inputs) {
        if (!in->connected) continue;
        if (in->queue.front().timestamp_ns < ts_max) {
          pop(*in);
          in->dropped_unsynced.fetch_add(1, std::memory_order_relaxed);
          aligned = false;
        }
      }
      if (!aligned) continue;
      for (size_t i = 0; i < n.inputs.size(); ++i)
        n.firing[i] = n.inputs[i]->connected ? pop(*n.inputs[i]) : Packet{};
      n.firing_ts = ts_max;
      return Action::kFire;
    }
  }

  if (n.decl.sync() == SyncPolicy::kMerge) {
    InputRt* next = nullptr;
    int next_index = -1;
    for (size_t i = 0; i < n.inputs.size(); ++i) {
      InputRt* in = n.inputs[i].get();
      if (!in->connected) continue;
      if (in->queue.empty()) {
        if (in->open_producers > 0) return Action::kNone;  // its next packet may be older
        continue;
      }
      if (!next || in->queue.front().timestamp_ns < next->queue.front().timestamp_ns) {
        next = in;
        next_index = static_cast<int>(i);
      }
    }
    if (!next) return Action::kFinish;
    for (size_t i = 0; i < n.inputs.size(); ++i) n.firing[i] = Packet{};
    n.firing[next_index] = pop(*next);
    n.firing_ts = n.firing[next_index].timestamp_ns;
    return Action::kFire;
  }

  // kLatest: take packets in timestamp order; fire once every connected input has a value.
  // Nothing is taken before every input has at least one packet (queued or latest), so the
  // first firing does not depend on which stream happened to arrive first.
  while (true) {
    bool all_ended = true;
    for (auto& in : n.inputs) {
      if (!in->connected) continue;
      if (!in->has_latest && in->queue.empty())
        return in->open_producers == 0 ? Action::kFinish : Action::kNone;
      if (in->open_producers > 0 || !in->queue.empty()) all_ended = false;
    }
    InputRt* next = nullptr;
    for (auto& in : n.inputs) {
      if (!in->connected || in->queue.empty()) continue;
      if (!next || in->queue.front().timestamp_ns < next->queue.front().timestamp_ns)
        next = in.get();
    }
    if (!next) return all_ended ? Action::kFinish : Action::kNone;
    bool all_before = true;
    for (const auto& in : n.inputs)
      if (in->connected && !in->has_latest) all_before = false;
    if (next->has_latest && !all_before)
      next->dropped_unsynced.fetch_add(1, std::memory_order_relaxed);  // replaced unused
    next->latest = pop(*next);
    next->has_latest = true;
    n.firing_ts = next->latest.timestamp_ns;
    bool all = true;
    for (const auto& in : n.inputs)
      if (in->connected && !in->has_latest) all = false;
    if (!all) continue;
    for (size_t i = 0; i < n.inputs.size(); ++i)
      n.firing[i] = n.inputs[i]->connected ? n.inputs[i]->latest : Packet{};
    return Action::kFire;
  }
}

void Run::run_node(NodeRt& n) {
  constexpr int kBatch = 64;  // firings before the node yields its worker to others
  for (int i = 0; i < kBatch; ++i) {
    std::vector<NodeRt*> wake;
    Action a;
    {
      std::lock_guard lock(n.mu);
      a = decide(n, wake);
      if (a == Action::kNone) n.state = State::kIdle;
    }
    // Wake producers before giving up this node's share of active_, so that active_ never
    // reads 0 while some node still has work.
    for (NodeRt* p : wake) schedule(*p);
    if (a == Action::kNone) {
      active_.fetch_sub(1);
      return;
    }
    if (a == Action::kFinish) {
      finish(n);
      return;
    }
    fire(n);
  }
  std::lock_guard lock(n.mu);
  n.state = State::kQueued;
  std::lock_guard rl(ready_mu_);
  ready_.push_back(&n);
  if (sleepers_ > 0) ready_cv_.notify_one();
}

void Run::fire(NodeRt& n) {
  ContextImpl ctx(*this, n);
  auto t0 = Clock::now();
  Status status;
  try {
    status = n.node->process(ctx);
  } catch (const std::exception& e) {
    status = Status::Error(std::string("exception: ") + e.what());
  } catch (...) {
    status = Status::Error("unknown exception");
  }
  n.busy_ns.fetch_add(
      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count(),
      std::memory_order_relaxed);
  n.fired.fetch_add(1, std::memory_order_relaxed);
  if (!status.ok()) fail(n, status.message(), !n.is_source);
  if (ctx.eos()) {
    std::lock_guard lock(n.mu);
    n.source_ended = true;
  }
  if (!n.is_source)
    for (auto& p : n.firing) p = Packet{};  // release references promptly
}

void Run::fail(NodeRt& n, const std::string& message, bool on_packet) {
  n.errors.fetch_add(1);
  std::string where = "node '" + n.gnode->name + "' (" + n.gnode->type + ")";
  std::string what = on_packet ? where + " failed on the packet of timestamp " +
                                     std::to_string(n.firing_ts) + " ns: " + message
                               : where + " failed: " + message;
  if (n.gnode->on_error == ErrorPolicy::kSkip && on_packet) {
    uint64_t count = n.errors.load();
    if (count <= 5) spdlog::warn("{} (skipped: on_error is skip)", what);
    if (count == 5)
      spdlog::warn("node '{}': further skipped errors are only counted", n.gnode->name);
    return;
  }
  {
    std::lock_guard lock(error_mu_);
    if (error_.empty()) error_ = what;
  }
  aborting_.store(true);
}

void Run::finish(NodeRt& n) {
  if (!aborting_.load()) {
    ContextImpl ctx(*this, n);
    for (auto& p : n.firing) p = Packet{};
    auto t0 = Clock::now();
    Status status;
    try {
      status = n.node->finish(ctx);
    } catch (const std::exception& e) {
      status = Status::Error(std::string("exception in finish: ") + e.what());
    }
    n.busy_ns.fetch_add(
        std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count());
    if (!status.ok()) fail(n, status.message(), false);
  }
  {
    std::lock_guard lock(n.progress_mu);  // a finished node's work is done: off the line for good
    n.stage.clear();
    n.progress_closed = true;
  }
  std::vector<NodeRt*> wake;
  {
    std::lock_guard lock(n.mu);
    n.state = State::kFinished;
    for (auto& in : n.inputs) {
      in->draining = true;
      in->dropped_after_end.fetch_add(in->queue.size());
      in->queue.clear();
      in->size.store(0);
      in->collected.clear();
      in->latest = Packet{};
      wake.insert(wake.end(), in->producers.begin(), in->producers.end());
    }
  }
  for (auto& links : n.outputs) {
    for (const Link& l : links) {
      std::lock_guard lock(l.target->mu);
      l.target->inputs[l.input]->open_producers--;
      enqueue_locked(*l.target);
    }
  }
  for (NodeRt* p : wake) schedule(*p);
  active_.fetch_sub(1);
  if (finished_.fetch_add(1) + 1 == nodes_.size()) {
    std::lock_guard lock(done_mu_);
    done_cv_.notify_all();
  }
}

void Run::worker_loop() {
  while (true) {
    NodeRt* n = nullptr;
    {
      std::unique_lock lock(ready_mu_);
      while (ready_.empty() && !shutdown_) {
        ++sleepers_;
        ready_cv_.wait(lock);
        --sleepers_;
      }
      if (ready_.empty()) return;
      n = ready_.front();
      ready_.pop_front();
    }
    {
      std::lock_guard lock(n->mu);
      n->state = State::kRunning;
    }
    run_node(*n);
  }
}

std::string Run::stall_report() {
  std::ostringstream os;
  os << "the run stalled: no node can run, but not all have finished.";
  for (auto& n : nodes_) {
    std::lock_guard lock(n->mu);
    if (n->state == State::kFinished) continue;
    os << "\n  node '" << n->gnode->name << "' (" << n->gnode->type << ") waits:";
    for (const auto& in : n->inputs) {
      if (!in->connected) continue;
      os << " " << in->decl->name << "=" << in->queue.size() << "/" << in->capacity
         << (in->open_producers == 0 ? " (ended)" : "");
    }
    if (n->is_source) os << " (source blocked by a full downstream queue)";
  }
  os << "\n  A node that fires on one timestamp from several inputs waits for all of them; give a "
        "lagging input a drop_oldest policy or a larger queue.";
  return os.str();
}

RunSummary Run::snapshot() const {
  RunSummary s;
  s.threads = threads_;
  s.wall_s = std::chrono::duration<double>(Clock::now() - start_).count();
  for (const auto& n : nodes_) {
    NodeStats ns;
    ns.name = n->gnode->name;
    ns.type = n->gnode->type;
    ns.fired = n->fired.load();
    ns.packets_out = n->packets_out.load();
    ns.errors = n->errors.load();
    ns.busy_s = n->busy_ns.load() * 1e-9;
    {
      std::lock_guard lock(n->progress_mu);
      ns.stage = n->stage;
      ns.fraction = n->fraction;
    }
    for (const auto& in : n->inputs) {
      InputStats is;
      is.port = in->decl->name;
      is.received = in->received.load();
      is.dropped_full = in->dropped_full.load();
      is.dropped_unsynced = in->dropped_unsynced.load();
      is.dropped_after_end = in->dropped_after_end.load();
      ns.inputs.push_back(is);
    }
    s.nodes.push_back(std::move(ns));
  }
  return s;
}

RunSummary Run::execute() {
  start_ = Clock::now();
  threads_ = options_.threads > 0
                 ? options_.threads
                 : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  RunSummary summary;
  std::string error;
  if (!build(error)) {
    summary = snapshot();
    summary.ok = false;
    summary.error = error;
    return summary;
  }
  for (auto& n : nodes_) {
    Status s;
    try {
      s = n->node->open(n->env);
    } catch (const std::exception& e) {
      s = Status::Error(e.what());
    }
    if (!s.ok()) {
      summary = snapshot();
      summary.ok = false;
      summary.error =
          "node '" + n->gnode->name + "' (" + n->gnode->type + ") failed to open: " + s.message();
      return summary;
    }
  }
  std::vector<std::thread> workers;
  for (int i = 0; i < threads_; ++i) workers.emplace_back([this] { worker_loop(); });
  for (auto& n : nodes_) schedule(*n);

  auto last_progress = Clock::now();
  uint64_t last_fired = UINT64_MAX;
  int idle_polls = 0;
  bool stalled = false;
  const auto poll = std::chrono::milliseconds(5);
  int ticks = 0;
  while (finished_.load() < nodes_.size()) {
    {
      std::unique_lock lock(done_mu_);
      done_cv_.wait_for(lock, poll, [&] { return finished_.load() == nodes_.size(); });
    }
    if (finished_.load() == nodes_.size()) break;
    ++ticks;
    if (options_.stop_requests) {
      int requests = options_.stop_requests->load();
      if (requests >= 1 && !stop_.exchange(true)) {
        spdlog::info("stop requested: ending sources, draining queues");
        for (auto& n : nodes_)
          if (n->is_source) schedule(*n);
      }
      if (requests >= 2 && !aborting_.exchange(true)) spdlog::warn("second stop request: aborting");
    }
    if (aborting_.load() && active_.load() == 0) break;
    if (ticks % 10 == 0) {  // stall detection every 50 ms
      uint64_t fired = 0;
      for (auto& n : nodes_) fired += n->fired.load() + n->errors.load();
      if (active_.load() == 0 && fired == last_fired && finished_.load() < nodes_.size()) {
        if (++idle_polls >= 2) {
          stalled = true;
          break;
        }
      } else {
        idle_polls = 0;
      }
      last_fired = fired;
    }
    if (options_.progress && std::chrono::duration<double>(Clock::now() - last_progress).count() >=
                                 options_.progress_period_s) {
      last_progress = Clock::now();
      options_.progress(snapshot());
    }
  }
  std::string stall;
  if (stalled) {
    stall = stall_report();
    aborting_.store(true);
  }
  {
    std::lock_guard lock(ready_mu_);
    shutdown_ = true;
    ready_cv_.notify_all();
  }
  for (auto& w : workers) w.join();

  summary = snapshot();
  summary.interrupted = stop_.load();
  std::lock_guard lock(error_mu_);
  if (!error_.empty()) {
    summary.ok = false;
    summary.error = error_;
  } else if (stalled) {
    summary.ok = false;
    summary.error = stall;
  } else if (aborting_.load()) {
    summary.ok = false;
    summary.error = "aborted by a second stop request; queued packets were dropped";
  }
  return summary;
}

}  // namespace

uint64_t NodeStats::packets_in() const {
  uint64_t n = 0;
  for (const auto& i : inputs) n += i.received;
  return n;
}

uint64_t NodeStats::drops() const {
  uint64_t n = 0;
  for (const auto& i : inputs) n += i.dropped_full + i.dropped_unsynced + i.dropped_after_end;
  return n;
}

std::string RunSummary::to_json(int indent) const {
  nlohmann::json j;
  j["ok"] = ok;
  j["interrupted"] = interrupted;
  j["error"] = error;
  j["wall_s"] = wall_s;
  j["threads"] = threads;
  j["nodes"] = nlohmann::json::array();
  for (const auto& n : nodes) {
    nlohmann::json jn{{"name", n.name},
                      {"type", n.type},
                      {"fired", n.fired},
                      {"packets_in", n.packets_in()},
                      {"packets_out", n.packets_out},
                      {"drops", n.drops()},
                      {"errors", n.errors},
                      {"busy_s", n.busy_s}};
    jn["inputs"] = nlohmann::json::array();
    for (const auto& i : n.inputs)
      jn["inputs"].push_back({{"port", i.port},
                              {"received", i.received},
                              {"dropped_full", i.dropped_full},
                              {"dropped_unsynced", i.dropped_unsynced},
                              {"dropped_after_end", i.dropped_after_end}});
    j["nodes"].push_back(jn);
  }
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string RunSummary::to_table() const {
  std::ostringstream os;
  size_t w = 4;
  for (const auto& n : nodes) w = std::max(w, n.name.size() + n.type.size() + 3);
  char line[512];
  std::snprintf(line, sizeof line, "%-*s %10s %10s %8s %7s %9s\n", static_cast<int>(w), "node",
                "in", "out", "drops", "errors", "busy_s");
  os << line;
  for (const auto& n : nodes) {
    std::string label = n.name + " (" + n.type + ")";
    std::snprintf(line, sizeof line, "%-*s %10llu %10llu %8llu %7llu %9.3f\n", static_cast<int>(w),
                  label.c_str(), static_cast<unsigned long long>(n.packets_in()),
                  static_cast<unsigned long long>(n.packets_out),
                  static_cast<unsigned long long>(n.drops()),
                  static_cast<unsigned long long>(n.errors), n.busy_s);
    os << line;
    for (const auto& i : n.inputs) {
      if (i.dropped_full + i.dropped_unsynced + i.dropped_after_end == 0) continue;
      os << "    drops on " << i.port << ": " << i.dropped_full << " queue full (drop_oldest), "
         << i.dropped_unsynced << " unsynchronised, " << i.dropped_after_end << " after end\n";
    }
  }
  std::snprintf(line, sizeof line, "%s in %.3f s on %d thread(s)%s\n", ok ? "ok" : "FAILED", wall_s,
                threads, interrupted ? " (stopped by request)" : "");
  os << line;
  return os.str();
}

RunSummary run_graph(const Graph& graph, const RunOptions& options) {
  Run run(graph, options);
  return run.execute();
}

}  // namespace affordflow
