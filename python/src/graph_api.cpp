// affordflow.Graph: load, validate and run graph files from Python, feeding input ports from
// Python values and collecting output ports as Python objects. A run happens on its own thread
// with the GIL released; the calling thread wakes every 50 ms to let Python handle signals, so
// Ctrl-C stops the run as it stops `affordflow run` (first: a clean stop, sources end and queues
// drain; second: at once) and raises KeyboardInterrupt once the run has ended.
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "affordflow/engine/graph.h"
#include "affordflow/engine/registry.h"
#include "affordflow/engine/scheduler.h"
#include "convert.h"
#include "module.h"

namespace affordflow::python {

namespace fs = std::filesystem;

namespace {

// ---- the feed and collect nodes the Python run adds to a graph -------------------------------

struct FeedSlot {
  std::string type;  // the port type the feed's output declares
  std::vector<Packet> packets;
};
struct CollectSlot {
  std::vector<Packet> packets;
};

std::mutex g_slots_mu;
std::map<int64_t, std::shared_ptr<FeedSlot>> g_feeds;
std::map<int64_t, std::shared_ptr<CollectSlot>> g_collects;
int64_t g_next_slot = 1;

std::shared_ptr<FeedSlot> feed_slot(int64_t id) {
  std::lock_guard lock(g_slots_mu);
  auto it = g_feeds.find(id);
  return it == g_feeds.end() ? nullptr : it->second;
}
/// A slot taken by the node that uses it: no other node (a second one, or one a graph file names
/// with a guessed id) can share it.
template <class Slot>
std::shared_ptr<Slot> claim(std::map<int64_t, std::shared_ptr<Slot>>& slots, int64_t id,
                            const char* type) {
  std::lock_guard lock(g_slots_mu);
  auto it = slots.find(id);
  if (it == slots.end())
    throw std::invalid_argument(std::string(type) + ": slot " + std::to_string(id) +
                                " is not one of a run's (affordflow.Graph.run adds these nodes; "
                                "graph files cannot use them)");
  std::shared_ptr<Slot> s = std::move(it->second);
  slots.erase(it);
  return s;
}

struct SlotParams {
  int64_t slot = 0;
  template <class V>
  void visit(V& v) {
    v("slot", slot, "the run's value table (set by affordflow.Graph.run)");
  }
};

class PythonFeed : public Node {
 public:
  static constexpr const char* kType = "python_feed";
  using Params = SlotParams;
  struct Ports {
    OutputPort<AnyValue> out;
  };
  static Ports declare(NodeDecl& d, const Params& p) {
    d.doc(
         "Sends the values a Python call of Graph.run gave for an input port (added by "
         "affordflow.Graph.run; not for graph files).")
        .category("python");
    auto slot = feed_slot(p.slot);
    const std::string type = slot ? slot->type : "PointCloud";
    int index = -1;
    const bool known = with_port_type(type, [&](auto tag) {
      using T = typename decltype(tag)::type;
      if constexpr (std::is_same_v<T, AnyValue>) {
        index = d.output<PointCloud>("out", "the values").port().index;
      } else {
        index = d.output<T>("out", "the values").port().index;
      }
    });
    if (!known) index = d.output<PointCloud>("out", "the values").port().index;
    return {OutputPort<AnyValue>{index}};
  }
  PythonFeed(const Params& p, Ports ports) : slot_(claim(g_feeds, p.slot, kType)), ports_(ports) {}
  Status process(ProcessContext& ctx) override {
    if (next_ >= slot_->packets.size()) {
      ctx.end_of_stream();
      return Status::Ok();
    }
    ctx.emit(ports_.out, slot_->packets[next_++]);
    return Status::Ok();
  }

 private:
  std::shared_ptr<FeedSlot> slot_;
  Ports ports_;
  size_t next_ = 0;
};

class PythonCollect : public Node {
 public:
  static constexpr const char* kType = "python_collect";
  using Params = SlotParams;
  struct Ports {
    InputPort<AnyValue> in;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.doc(
         "Keeps every packet of an output port for a Python call of Graph.run (added by "
         "affordflow.Graph.run; not for graph files).")
        .category("python");
    return {d.input<AnyValue>("in", "the packets").make_collect()};
  }
  PythonCollect(const Params& p, Ports ports)
      : slot_(claim(g_collects, p.slot, kType)), ports_(ports) {}
  Status process(ProcessContext& ctx) override {
    slot_->packets = ctx.collected(ports_.in);
    return Status::Ok();
  }

 private:
  std::shared_ptr<CollectSlot> slot_;
  Ports ports_;
};

AFFORDFLOW_REGISTER_NODE(PythonFeed);
AFFORDFLOW_REGISTER_NODE(PythonCollect);

/// Frees a run's slots when the run is over, whatever way it ends.
struct SlotGuard {
  std::vector<int64_t> ids;
  ~SlotGuard() {
    std::lock_guard lock(g_slots_mu);
    for (int64_t id : ids) {
      g_feeds.erase(id);
      g_collects.erase(id);
    }
  }
};

// ---- the Python classes --------------------------------------------------------------------

struct PyGraph {
  std::string path;
  LoadResult result;
};

py::object diagnostic_object(const Diagnostic& d) {
  return py::cast(d);
}

py::list diagnostic_list(const std::vector<Diagnostic>& ds) {
  py::list out;
  for (const auto& d : ds) out.append(diagnostic_object(d));
  return out;
}

[[noreturn]] void raise_graph_error(const std::vector<Diagnostic>& ds, const std::string& what) {
  py::object type = module_attr("GraphError");
  py::object e = type(what + "\n" + format_diagnostics(ds));
  e.attr("diagnostics") = diagnostic_list(ds);
  PyErr_SetObject(type.ptr(), e.ptr());
  throw py::error_already_set();
}

/// A Python value as --set text. A str alone is the text itself (as on the command line); a str
/// inside a list is quoted (JSON's double quotes, which YAML reads the same), so that commas,
/// brackets and colons stay inside it.
std::string override_text(py::handle v, bool in_list = false) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::str>(v)) {
    if (!in_list) return v.cast<std::string>();
    return py::module_::import("json").attr("dumps")(v).cast<std::string>();
  }
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    std::string s = "[";
    bool first = true;
    for (auto item : v) {
      s += (first ? "" : ", ") + override_text(item, true);
      first = false;
    }
    return s + "]";
  }
  // Numbers: Python's repr is the shortest text that reads back to the same value.
  return py::repr(v).cast<std::string>();
}

std::vector<Override> overrides_from(py::handle set) {
  std::vector<Override> out;
  if (set.is_none()) return out;
  if (!py::isinstance<py::dict>(set))
    throw py::type_error("set= takes a dict of 'param' or 'node.param' to value");
  for (auto [k, v] : py::reinterpret_borrow<py::dict>(set)) {
    if (!py::isinstance<py::str>(k))
      throw py::type_error("set=: keys are str ('param', 'node.param')");
    out.push_back({k.cast<std::string>(), override_text(v)});
  }
  return out;
}

struct PortRef {
  std::string node, port;
};

/// "NODE.PORT" split at the last dot (node names may hold dots and slashes, ports do not).
bool split_port(const std::string& key, PortRef* out) {
  const size_t dot = key.rfind('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == key.size()) return false;
  out->node = key.substr(0, dot);
  out->port = key.substr(dot + 1);
  return true;
}

NodeDecl decl_of(const GraphNode& n) {
  const NodeTypeInfo* info = NodeRegistry::instance().find(n.type);
  if (!info) throw py::value_error("node '" + n.name + "': unknown node type '" + n.type + "'");
  return info->declare(n.params);
}

std::vector<std::string> node_names(const Graph& g) {
  std::vector<std::string> out;
  for (const auto& n : g.nodes) out.push_back(n.name);
  return out;
}

const GraphNode& find_node_or_raise(const Graph& g, const std::string& name,
                                    const std::string& key) {
  const GraphNode* n = g.find_node(name);
  if (!n) {
    std::string hint = nearest_name(name, node_names(g));
    throw py::key_error("'" + key + "': the graph has no node '" + name + "'" +
                        (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
  }
  return *n;
}

struct RunResult {
  bool ok = true;
  bool interrupted = false;
  std::string error;
  double wall_s = 0;
  int threads = 0;
  std::string run_dir;
  std::string summary_json;  // parsed when `summary` is first read
  py::object summary;
  py::dict outputs;
  py::dict stamps;
};

/// Removes the nodes that only fed ports the Python values replaced: a node in `cut` whose every
/// output edge is gone (it had some in the file), and then its producers by the same rule. Sinks
/// and nodes that still feed something stay.
void prune_unused_producers(Graph& graph, const Graph& file, std::set<std::string> cut) {
  while (!cut.empty()) {
    const std::string name = *cut.begin();
    cut.erase(cut.begin());
    auto feeds = [&](const Graph& g) {
      return std::any_of(g.edges.begin(), g.edges.end(),
                         [&](const GraphEdge& e) { return e.from_node == name; });
    };
    if (!feeds(file) || feeds(graph)) continue;
    std::erase_if(graph.edges, [&](const GraphEdge& e) {
      if (e.to_node != name) return false;
      cut.insert(e.from_node);
      return true;
    });
    std::erase_if(graph.nodes, [&](const GraphNode& n) { return n.name == name; });
  }
}

/// One input of a run: its key ("node.port" or an interface input) and, once the port's type
/// is known, its packets.
struct FeedRequest {
  std::string key;
  std::function<std::vector<Packet>(const std::string& type)> packets;  // by the port's type
  std::function<std::string()> type_of_values;                          // for ports of type any
};

struct CoreResult {
  RunSummary summary;
  std::string run_dir;
  std::string summary_json;  // as summary.json has it
  bool interrupted = false;  // by a signal Python saw
  std::vector<std::pair<std::string, std::vector<Packet>>> collected;
};

/// What Graph.run does but the conversions between Python and C++ values: wires feeds and
/// collectors, writes the run directory as `affordflow run` does, runs with the GIL released.
CoreResult run_core(const PyGraph& g, int threads, const std::string& out_dir,
                    const std::vector<FeedRequest>& feeds, const std::vector<std::string>& keys,
                    const std::vector<std::string>& allow_write) {
  if (!g.result.ok()) raise_graph_error(g.result.diagnostics, g.path + ": the graph is not valid");
  if (threads < 0 || threads > 256) throw py::value_error("threads: 0 (the cores) to 256");
  const Graph& loaded = *g.result.graph;
  if (loaded.processes().size() > 1)
    throw py::value_error(g.path +
                          ": its nodes run in several processes (process:); run it with "
                          "`affordflow run`, which starts and supervises them");
  Graph graph = loaded;
  SlotGuard guard;
  std::set<std::string> fed_interface;
  std::set<std::string> cut_producers;  // nodes that fed a port the Python values now feed

  // Inputs: a feed node per key, wired to the port(s) the key names.
  int feed_count = 0;
  for (const FeedRequest& feed : feeds) {
    const std::string& key = feed.key;
    std::vector<PortRef> targets;
    std::string type;  // the port type the values are sent as
    auto iface = std::find_if(graph.inputs.begin(), graph.inputs.end(),
                              [&](const GraphPort& p) { return p.name == key; });
    if (iface != graph.inputs.end()) {
      for (const auto& t : iface->targets) {
        PortRef r;
        split_port(t, &r);
        targets.push_back(r);
      }
      fed_interface.insert(key);
      if (iface->type != kAnyType) type = iface->type;  // what the file says it takes
    } else {
      PortRef r;
      if (!split_port(key, &r))
        throw py::key_error("inputs: '" + key + "' is neither NODE.PORT nor an interface input");
      targets.push_back(r);
    }
    for (const auto& t : targets) {
      const GraphNode& n = find_node_or_raise(graph, t.node, key);
      const NodeDecl d = decl_of(n);
      const int index = d.input_index(t.port);
      if (index < 0) {
        std::vector<std::string> names;
        for (const auto& in : d.inputs()) names.push_back(in.name);
        std::string hint = nearest_name(t.port, names);
        throw py::key_error("inputs: node '" + t.node + "' (" + n.type + ") has no input '" +
                            t.port + "'" + (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
      }
      const InputPortDecl& in = d.inputs()[static_cast<size_t>(index)];
      // The values replace what feeds the port in the file.
      std::erase_if(graph.edges, [&](const GraphEdge& e) {
        if (e.to_node != t.node || e.to_port != t.port) return false;
        cut_producers.insert(e.from_node);
        return true;
      });
      if (in.type != kAnyType) {
        if (!type.empty() && type != in.type)
          throw py::value_error("inputs: '" + key + "' feeds ports of two types (" + type + ", " +
                                in.type + ")");
        type = in.type;
      }
    }
    if (type.empty()) type = feed.type_of_values();  // every target takes any
    if (type.empty()) type = "PointCloud";
    if (!with_port_type(type, [](auto) {}) || type == kAnyType)
      throw py::type_error("inputs: '" + key + "' is a port of type " + type +
                           ", which Python cannot feed (it feeds " +
                           "PointCloud, Image, FeatureVector, Record, CameraView, CameraInfo, "
                           "Dataset, MarkerArray)");
    auto slot = std::make_shared<FeedSlot>();
    slot->type = type;
    slot->packets = feed.packets(type);
    for (size_t i = 1; i < slot->packets.size(); ++i) {
      if (slot->packets[i].timestamp_ns <= slot->packets[i - 1].timestamp_ns)
        throw py::value_error("inputs['" + key + "']: timestamps must increase (item " +
                              std::to_string(i) + ")");
    }
    int64_t id;
    {
      std::lock_guard lock(g_slots_mu);
      id = g_next_slot++;
      g_feeds[id] = slot;
    }
    guard.ids.push_back(id);
    GraphNode node;
    node.name = "python.in" + std::to_string(feed_count++);
    node.type = PythonFeed::kType;
    node.params["slot"] = id;
    node.graph_dir = ".";
    graph.nodes.push_back(node);
    for (const auto& t : targets) {
      GraphEdge e;
      e.from_node = node.name;
      e.from_port = "out";
      e.to_node = t.node;
      e.to_port = t.port;
      e.type = type;
      graph.edges.push_back(e);
    }
  }
  prune_unused_producers(graph, loaded, cut_producers);
  for (const auto& in : graph.inputs) {
    if (!in.optional && !fed_interface.count(in.name))
      throw py::value_error(g.path + ": the graph's input '" + in.name +
                            "' is not fed: give it in inputs= (only an including graph or "
                            "inputs= can feed an interface input)");
  }

  // Outputs: a collect node per key.
  std::vector<std::pair<std::string, std::shared_ptr<CollectSlot>>> collected;
  int collect_count = 0;
  for (const auto& key : keys) {
    PortRef r;
    auto iface = std::find_if(graph.outputs.begin(), graph.outputs.end(),
                              [&](const GraphPort& p) { return p.name == key; });
    if (iface != graph.outputs.end()) {
      split_port(iface->source, &r);
    } else if (!split_port(key, &r)) {
      throw py::key_error("outputs: '" + key + "' is neither NODE.PORT nor an interface output");
    }
    const GraphNode& n = find_node_or_raise(graph, r.node, key);
    const NodeDecl d = decl_of(n);
    if (d.output_index(r.port) < 0) {
      std::vector<std::string> names;
      for (const auto& o : d.outputs()) names.push_back(o.name);
      std::string hint = nearest_name(r.port, names);
      throw py::key_error("outputs: node '" + r.node + "' (" + n.type + ") has no output '" +
                          r.port + "'" + (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
    }
    auto slot = std::make_shared<CollectSlot>();
    int64_t id;
    {
      std::lock_guard lock(g_slots_mu);
      id = g_next_slot++;
      g_collects[id] = slot;
    }
    guard.ids.push_back(id);
    GraphNode sink;
    sink.name = "python.out" + std::to_string(collect_count++);
    sink.type = PythonCollect::kType;
    sink.params["slot"] = id;
    sink.graph_dir = ".";
    graph.nodes.push_back(sink);
    GraphEdge e;
    e.from_node = r.node;
    e.from_port = r.port;
    e.to_node = sink.name;
    e.to_port = "in";
    graph.edges.push_back(e);
    collected.emplace_back(key, slot);
  }

  // The run directory, as `affordflow run` makes it.
  CoreResult result;
  result.run_dir = out_dir.empty() ? default_run_dir(loaded.name) : out_dir;
  const std::string& run_dir = result.run_dir;
  auto outside = check_write_paths(loaded, run_dir, allow_write);
  if (!outside.empty())
    raise_graph_error(outside, g.path + ": a node would write outside the run directory");
  std::error_code ec;
  fs::create_directories(run_dir, ec);
  if (ec) throw py::value_error("cannot create run directory '" + run_dir + "': " + ec.message());
  {
    std::ofstream f(fs::path(run_dir) / "graph.resolved.yaml");
    f << graph_to_yaml(loaded);
    if (!f) throw py::value_error("cannot write to run directory '" + run_dir + "'");
  }

  std::atomic<int> stop{0};
  RunOptions options;
  options.threads = threads;
  options.run_dir = run_dir;
  options.allowed_write_dirs = allow_write;
  options.stop_requests = &stop;
  std::exception_ptr failure;
  std::mutex mu;
  std::condition_variable cv;
  bool done = false;
  {
    std::thread worker([&] {
      try {
        result.summary = run_graph(graph, options);
      } catch (...) {
        failure = std::current_exception();
      }
      std::lock_guard lock(mu);
      done = true;
      cv.notify_all();
    });
    for (;;) {
      bool finished;
      {
        py::gil_scoped_release release;
        std::unique_lock lock(mu);
        finished = cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; });
      }
      if (finished) break;
      if (PyErr_CheckSignals() != 0) {
        // KeyboardInterrupt (or another handler's exception): ask the run to stop, keep waiting.
        PyErr_Clear();
        result.interrupted = true;
        stop.fetch_add(1);
      }
    }
    worker.join();
  }
  if (failure) std::rethrow_exception(failure);

  // The summary without the nodes the Python run added.
  std::erase_if(result.summary.nodes, [](const NodeStats& s) {
    return s.type == PythonFeed::kType || s.type == PythonCollect::kType;
  });
  {
    std::ofstream f(fs::path(run_dir) / "summary.json");
    result.summary_json = result.summary.to_json();
    f << result.summary_json << "\n";
  }
  for (auto& [key, slot] : collected) result.collected.emplace_back(key, std::move(slot->packets));
  return result;
}

/// The Python values of one input: a list of values (timestamps 0, 1, ...) or of
/// (timestamp_ns, value) pairs; one value alone is a list of one.
std::vector<py::object> items_of(py::handle values) {
  std::vector<py::object> out;  // owned: a conversion that changes the list cannot free them
  if (py::isinstance<py::list>(values) || py::isinstance<py::tuple>(values)) {
    for (auto item : values) out.push_back(py::reinterpret_borrow<py::object>(item));
  } else {
    out.push_back(py::reinterpret_borrow<py::object>(values));
  }
  return out;
}

bool stamped(py::handle item) {
  return py::isinstance<py::tuple>(item) && py::len(item) == 2 &&
         py::isinstance<py::int_>(py::reinterpret_borrow<py::tuple>(item)[0]);
}

RunResult run(const PyGraph& g, int threads, py::object out, py::object inputs, py::object outputs,
              std::vector<std::string> allow_write, bool check) {
  std::vector<FeedRequest> feeds;
  if (!inputs.is_none()) {
    if (!py::isinstance<py::dict>(inputs))
      throw py::type_error("inputs= takes a dict of 'node.port' (or an interface input) to values");
    for (auto [key_obj, values_obj] : py::reinterpret_borrow<py::dict>(inputs)) {
      FeedRequest f;
      f.key = py::str(key_obj).cast<std::string>();
      const std::string key = f.key;
      std::vector<py::object> items = items_of(values_obj);
      f.packets = [key, items](const std::string& type) {
        std::vector<Packet> packets;
        ColumnsCache columns;
        for (size_t i = 0; i < items.size(); ++i) {
          int64_t ts = static_cast<int64_t>(i);
          py::object value = items[i];
          if (stamped(value)) {
            auto t = py::reinterpret_borrow<py::tuple>(value);
            try {
              ts = t[0].cast<int64_t>();
            } catch (const py::cast_error&) {
              throw py::value_error("inputs['" + key + "'][" + std::to_string(i) +
                                    "]: the timestamp is outside int64 nanoseconds");
            }
            value = t[1];
          }
          packets.push_back(from_python(
              value, type, ts, "inputs['" + key + "'][" + std::to_string(i) + "]", &columns));
        }
        return packets;
      };
      f.type_of_values = [items]() -> std::string {
        if (items.empty()) return "";
        py::object first = items[0];
        if (stamped(first)) first = py::reinterpret_borrow<py::tuple>(first)[1];
        return python_type_of(first);
      };
      feeds.push_back(std::move(f));
    }
  }
  std::vector<std::string> keys;
  if (py::isinstance<py::str>(outputs)) {
    keys.push_back(outputs.cast<std::string>());
  } else if (!outputs.is_none()) {
    keys = outputs.cast<std::vector<std::string>>();
  }
  CoreResult core = run_core(g, threads, out.is_none() ? "" : py::str(out).cast<std::string>(),
                             feeds, keys, allow_write);
  RunResult r;
  r.ok = core.summary.ok;
  r.interrupted = core.summary.interrupted || core.interrupted;
  r.error = core.summary.error;
  r.wall_s = core.summary.wall_s;
  r.threads = core.summary.threads;
  r.run_dir = core.run_dir;
  r.summary_json = std::move(core.summary_json);
  for (const auto& [key, packets] : core.collected) {
    py::list values, stamps;
    for (const auto& p : packets) {
      values.append(to_python(p));
      stamps.append(p.timestamp_ns);
    }
    r.outputs[py::str(key)] = values;
    r.stamps[py::str(key)] = stamps;
  }
  if (core.interrupted) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  if (check && !r.ok) {
    py::object type = module_attr("RunError");
    py::object e = type(r.error);
    e.attr("result") = py::cast(r);
    PyErr_SetObject(type.ptr(), e.ptr());
    throw py::error_already_set();
  }
  return r;
}

/// The benchmark's baseline: Graph.run's path with a cloud of `points` points made in C++ fed to
/// `input` and the packets of `output` counted, not converted: what the run costs without Python.
size_t round_trip_native(const PyGraph& g, const std::string& out, const std::string& input,
                         const std::string& output, size_t points) {
  FeedRequest f;
  f.key = input;
  f.packets = [points](const std::string&) {
    PointCloud c;
    c.frame = "hand";
    c.points.assign(points, Eigen::Vector3f(0.1f, -0.2f, 0.3f));
    return std::vector<Packet>{make_packet<PointCloud>(std::move(c), 0)};
  };
  f.type_of_values = [] { return std::string("PointCloud"); };
  CoreResult core = run_core(g, 1, out, {f}, {output}, {});
  size_t n = 0;
  for (const auto& [key, packets] : core.collected)
    for (const auto& p : packets) n += p.get<PointCloud>().size();
  return n;
}

}  // namespace

void register_graph_api(py::module_& m) {
  py::class_<SourceLocation>(m, "SourceLocation")
      .def_readonly("file", &SourceLocation::file)
      .def_readonly("line", &SourceLocation::line)
      .def_readonly("column", &SourceLocation::column);
  py::class_<Diagnostic>(m, "Diagnostic",
                         "A problem the loader found: where (file, 1-based line and column), a "
                         "stable code (e.g. 'unknown-node-type'), the message and a hint.")
      .def_property_readonly("file", [](const Diagnostic& d) { return d.where.file; })
      .def_property_readonly("line", [](const Diagnostic& d) { return d.where.line; })
      .def_property_readonly("column", [](const Diagnostic& d) { return d.where.column; })
      .def_readonly("code", &Diagnostic::code)
      .def_readonly("message", &Diagnostic::message)
      .def_readonly("hint", &Diagnostic::hint)
      .def("__str__", [](const Diagnostic& d) { return format_diagnostic(d); })
      .def("__repr__", [](const Diagnostic& d) {
        return "<affordflow.Diagnostic " + d.where.file + ":" + std::to_string(d.where.line) + ":" +
               std::to_string(d.where.column) + " " + d.code + ">";
      });

  py::class_<RunResult>(m, "RunResult",
                        "What a run did: ok, interrupted, the first error, wall time, the "
                        "summary (as summary.json has it) and the collected outputs.")
      .def_readonly("ok", &RunResult::ok)
      .def_readonly("interrupted", &RunResult::interrupted)
      .def_readonly("error", &RunResult::error)
      .def_readonly("wall_s", &RunResult::wall_s)
      .def_readonly("threads", &RunResult::threads)
      .def_readonly("run_dir", &RunResult::run_dir)
      .def_property_readonly(
          "summary",
          [](RunResult& r) {
            if (!r.summary) r.summary = py::module_::import("json").attr("loads")(r.summary_json);
            return r.summary;
          },
          "summary.json as a dict: per-node statistics")
      .def_readonly("outputs", &RunResult::outputs, "output key -> list of values, in order")
      .def_readonly("stamps", &RunResult::stamps, "output key -> list of timestamps (ns)")
      .def("__repr__", [](const RunResult& r) {
        return std::string("<affordflow.RunResult ") + (r.ok ? "ok" : "failed") + ", " +
               std::to_string(r.wall_s) + " s, " + r.run_dir + ">";
      });

  py::class_<PyGraph>(m, "Graph",
                      "A graph file, loaded, resolved and validated as `affordflow validate` "
                      "does; run() runs it as `affordflow run` does.")
      .def_static(
          "load",
          [](const std::string& path, py::object set) {
            auto overrides = overrides_from(set);
            PyGraph g{path, {}};
            g.result = load_graph_file(path, overrides);
            return g;
          },
          py::arg("path"), py::arg("set") = py::none(),
          "Loads a graph file; set= overrides parameters ({'param': v, 'node.param': v}) as "
          "--set does. Never raises for a bad graph: validate() lists what is wrong.")
      .def_static(
          "from_text",
          [](const std::string& text, const std::string& file, py::object set) {
            auto overrides = overrides_from(set);
            PyGraph g{file, {}};
            g.result = load_graph_text(text, file, overrides);
            return g;
          },
          py::arg("text"), py::arg("file") = "<string>", py::arg("set") = py::none(),
          "A graph from YAML text; `file` names it in diagnostics and anchors relative paths.")
      .def(
          "validate",
          [](const PyGraph& g, std::vector<std::string> allow_write) {
            std::vector<Diagnostic> ds = g.result.diagnostics;
            if (g.result.ok())
              ds = check_write_paths(*g.result.graph, "runs/" + g.result.graph->name, allow_write);
            return ds;
          },
          py::arg("allow_write") = std::vector<std::string>{},
          "The diagnostics `affordflow validate` prints (a list of Diagnostic; empty: valid).")
      .def_property_readonly("ok", [](const PyGraph& g) { return g.result.ok(); })
      .def_property_readonly("path", [](const PyGraph& g) { return g.path; })
      .def_property_readonly(
          "name",
          [](const PyGraph& g) { return g.result.ok() ? g.result.graph->name : std::string(); })
      .def_property_readonly(
          "nodes",
          [](const PyGraph& g) {
            py::list out;
            if (!g.result.ok()) return out;
            for (const auto& n : g.result.graph->nodes) {
              py::dict params;
              for (const auto& [k, v] : n.params) params[py::str(k)] = param_value_text(v);
              py::dict d;
              d["name"] = n.name;
              d["type"] = n.type;
              d["params"] = params;
              out.append(d);
            }
            return out;
          },
          "[{name, type, params (as text)}] of the resolved graph")
      .def_property_readonly(
          "inputs",
          [](const PyGraph& g) {
            std::vector<std::string> out;
            if (g.result.ok())
              for (const auto& p : g.result.graph->inputs) out.push_back(p.name);
            return out;
          },
          "the graph file's interface inputs")
      .def_property_readonly(
          "outputs",
          [](const PyGraph& g) {
            std::vector<std::string> out;
            if (g.result.ok())
              for (const auto& p : g.result.graph->outputs) out.push_back(p.name);
            return out;
          },
          "the graph file's interface outputs")
      .def("to_yaml",
           [](const PyGraph& g) {
             if (!g.result.ok())
               raise_graph_error(g.result.diagnostics, g.path + ": the graph is not valid");
             return graph_to_yaml(*g.result.graph);
           })
      .def("run", &run, py::arg("threads") = 0, py::arg("out") = py::none(),
           py::arg("inputs") = py::none(), py::arg("outputs") = py::none(),
           py::arg("allow_write") = std::vector<std::string>{}, py::arg("check") = true,
           "Runs the graph (the GIL released) and returns a RunResult.\n"
           "threads: workers (0: the cores); out: the run directory (default runs/NAME-DATE), "
           "where graph.resolved.yaml, summary.json and what the nodes write go, as with "
           "`affordflow run --out`.\n"
           "inputs: {'node.port' or interface input: values}, values a list (timestamps 0, 1, "
           "...) or of (timestamp_ns, value) pairs, each an affordflow value, a dict (Record) or "
           "an (N, 3) array (PointCloud). They replace what feeds that port in the file (the "
           "nodes that only fed it are left out).\n"
           "outputs: ['node.port' or interface output, ...] collected into RunResult.outputs.\n"
           "Raises GraphError for an invalid graph, RunError when the run fails (check=False "
           "returns the failed RunResult instead), KeyboardInterrupt after a Ctrl-C has stopped "
           "the run.")
      .def("_round_trip_native", &round_trip_native, py::arg("out"), py::arg("input"),
           py::arg("output"), py::arg("points"),
           "For the benchmark: run() with a cloud made in C++ and the outputs not converted.")
      .def("__repr__", [](const PyGraph& g) {
        if (!g.result.ok())
          return "<affordflow.Graph " + g.path + ": " +
                 std::to_string(g.result.diagnostics.size()) + " error(s)>";
        return "<affordflow.Graph '" + g.result.graph->name + "' " +
               std::to_string(g.result.graph->nodes.size()) + " nodes>";
      });
}

}  // namespace affordflow::python
