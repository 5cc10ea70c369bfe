// The node API: a node type declares its ports, parameters and synchronisation once; the
// engine calls process() when the declared policy is met. Ports are typed handles: the port
// type's name comes from the C++ type (PortType<T>), and reads and emits are checked by the
// compiler. declare() sees the node's parameters, so a node may have as many ports as they name.
//
//   class ScaleCloud : public Node {
//    public:
//     static constexpr const char* kType = "scale_cloud";
//     using Params = ScaleParams;
//     struct Ports {
//       InputPort<PointCloud> in;
//       OutputPort<PointCloud> out;
//     };
//     static Ports declare(NodeDecl& d, const Params&) {
//       d.doc("Multiplies every coordinate by a factor.");
//       return {d.input<PointCloud>("in", "cloud to scale"),
//               d.output<PointCloud>("out", "scaled cloud").frame("hand")};
//     }
//     ScaleCloud(const Params& p, Ports ports) : p_(p), ports_(ports) {}
//     Status process(ProcessContext& ctx) override {
//       ctx.emit(ports_.out, scaled(ctx.get(ports_.in), p_.factor));
//       return Status::Ok();
//     }
//   };
//   AFFORDFLOW_REGISTER_NODE(ScaleCloud);
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "affordflow/engine/packet.h"
#include "affordflow/engine/port_type_names.h"
#include "affordflow/engine/status.h"

namespace affordflow {

enum class QueuePolicy { kBlock, kDropOldest };
enum class SyncPolicy {
  kSameTimestamp,  ///< fire with one packet of each connected input, all of one timestamp
  kLatest,         ///< fire on every packet, with the latest value of every other input
  /// Fire once per packet with only that input set (the others empty), taking packets in
  /// timestamp order across the inputs (ties: the lower input index first) once every open
  /// connected input has one queued: a lossless, deterministic merge (e.g. a recorder).
  kMerge,
};
enum class ErrorPolicy { kStop, kSkip };

const char* queue_policy_name(QueuePolicy p);
const char* sync_policy_name(SyncPolicy p);

/// What a port promises (outputs) or requires (inputs) beyond its C++ type.
struct PortContract {
  std::string frame;                ///< e.g. "hand"; empty = not stated
  std::string frame_param;          ///< outputs: take the frame from this parameter's value
  std::vector<std::string> fields;  ///< e.g. {"normals"}
};

struct InputPortDecl {
  std::string name;
  std::string type;  ///< registered port type name, or "any"
  std::string doc;
  bool optional = false;  ///< may be left unconnected
  bool collect = false;   ///< gathers the whole stream; process() runs once at end-of-stream
  bool fan_in = false;    ///< may be fed by several edges (merged in arrival order)
  size_t queue_capacity = 16;
  QueuePolicy queue_policy = QueuePolicy::kBlock;
  PortContract contract;

  InputPortDecl& make_optional() {
    optional = true;
    return *this;
  }
  InputPortDecl& make_collect() {
    collect = true;
    return *this;
  }
  InputPortDecl& allow_fan_in() {
    fan_in = true;
    return *this;
  }
  InputPortDecl& queue(size_t capacity, QueuePolicy policy = QueuePolicy::kBlock) {
    queue_capacity = capacity;
    queue_policy = policy;
    return *this;
  }
  InputPortDecl& frame(std::string f) {
    contract.frame = std::move(f);
    return *this;
  }
  InputPortDecl& fields(std::vector<std::string> f) {
    contract.fields = std::move(f);
    return *this;
  }
};

struct OutputPortDecl {
  std::string name;
  std::string type;  ///< registered type; with same_as set, ignored (resolved from that input)
  std::string doc;
  std::string same_as;  ///< "in": this output carries whatever type/contract feeds input "in"
  PortContract contract;

  OutputPortDecl& same_type_as(std::string input) {
    same_as = std::move(input);
    return *this;
  }
  OutputPortDecl& frame(std::string f) {
    contract.frame = std::move(f);
    return *this;
  }
  OutputPortDecl& frame_from_param(std::string param) {
    contract.frame_param = std::move(param);
    return *this;
  }
  OutputPortDecl& fields(std::vector<std::string> f) {
    contract.fields = std::move(f);
    return *this;
  }
};

/// A node's handle on one of its input ports: the port's index in the declaration and, in the
/// type, what it carries (AnyValue: whatever feeds it).
template <class T>
struct InputPort {
  int index = -1;
};
/// A node's handle on one of its output ports.
template <class T>
struct OutputPort {
  int index = -1;
};

/// What NodeDecl::input<T>() returns: the declaration's builder, convertible to the handle.
template <class T>
class InputBuilder {
 public:
  InputBuilder(InputPortDecl& decl, int index) : decl_(decl), index_(index) {}
  InputBuilder& make_optional() {
    decl_.make_optional();
    return *this;
  }
  InputBuilder& make_collect() {
    decl_.make_collect();
    return *this;
  }
  InputBuilder& allow_fan_in() {
    decl_.allow_fan_in();
    return *this;
  }
  InputBuilder& queue(size_t capacity, QueuePolicy policy = QueuePolicy::kBlock) {
    decl_.queue(capacity, policy);
    return *this;
  }
  InputBuilder& frame(std::string f) {
    decl_.frame(std::move(f));
    return *this;
  }
  InputBuilder& fields(std::vector<std::string> f) {
    decl_.fields(std::move(f));
    return *this;
  }
  operator InputPort<T>() const { return InputPort<T>{index_}; }  // NOLINT: a builder's result
  InputPort<T> port() const { return InputPort<T>{index_}; }

 private:
  InputPortDecl& decl_;
  int index_;
};

/// What NodeDecl::output<T>() returns.
template <class T>
class OutputBuilder {
 public:
  OutputBuilder(OutputPortDecl& decl, int index) : decl_(decl), index_(index) {}
  /// The output carries the contract (frame, fields) of what feeds `input`, and for AnyValue
  /// outputs its type too.
  OutputBuilder& same_type_as(std::string input) {
    decl_.same_type_as(std::move(input));
    return *this;
  }
  OutputBuilder& frame(std::string f) {
    decl_.frame(std::move(f));
    return *this;
  }
  OutputBuilder& frame_from_param(std::string param) {
    decl_.frame_from_param(std::move(param));
    return *this;
  }
  OutputBuilder& fields(std::vector<std::string> f) {
    decl_.fields(std::move(f));
    return *this;
  }
  operator OutputPort<T>() const { return OutputPort<T>{index_}; }  // NOLINT: a builder's result
  OutputPort<T> port() const { return OutputPort<T>{index_}; }

 private:
  OutputPortDecl& decl_;
  int index_;
};

/// A node type's contract, filled by its static declare().
class NodeDecl {
 public:
  NodeDecl& doc(std::string text) {
    doc_ = std::move(text);
    return *this;
  }
  NodeDecl& category(std::string c) {
    category_ = std::move(c);
    return *this;
  }
  NodeDecl& sync(SyncPolicy p) {
    sync_ = p;
    return *this;
  }
  /// A typed input port; its type name is PortType<T>::name (AnyValue: "any").
  template <class T>
  InputBuilder<T> input(std::string name, std::string doc) {
    int index = static_cast<int>(inputs_.size());
    return InputBuilder<T>(input(std::move(name), PortType<T>::name, std::move(doc)), index);
  }
  /// A typed output port; AnyValue outputs must say same_type_as(input).
  template <class T>
  OutputBuilder<T> output(std::string name, std::string doc) {
    int index = static_cast<int>(outputs_.size());
    return OutputBuilder<T>(output(std::move(name), PortType<T>::name, std::move(doc)), index);
  }
  const std::string& doc() const { return doc_; }
  const std::string& category() const { return category_; }
  SyncPolicy sync() const { return sync_; }
  const std::deque<InputPortDecl>& inputs() const { return inputs_; }
  const std::deque<OutputPortDecl>& outputs() const { return outputs_; }
  int input_index(std::string_view name) const;
  int output_index(std::string_view name) const;

 private:
  InputPortDecl& input(std::string name, std::string type, std::string doc) {
    InputPortDecl& in = inputs_.emplace_back();
    in.name = std::move(name);
    in.type = std::move(type);
    in.doc = std::move(doc);
    return in;
  }
  OutputPortDecl& output(std::string name, std::string type, std::string doc) {
    OutputPortDecl& out = outputs_.emplace_back();
    out.name = std::move(name);
    out.type = std::move(type);
    out.doc = std::move(doc);
    return out;
  }

  std::string doc_;
  std::string category_ = "general";
  SyncPolicy sync_ = SyncPolicy::kSameTimestamp;
  std::deque<InputPortDecl> inputs_;  // deque: references returned above stay valid
  std::deque<OutputPortDecl> outputs_;
};

/// Paths and identity a node gets before data flows.
struct NodeEnvironment {
  std::string name;       ///< instance name in the graph (with include prefixes)
  std::string type;       ///< registered type name
  std::string graph_dir;  ///< directory of the graph file that declared the node
  std::string run_dir;    ///< the run's output directory
  int threads = 1;        ///< the run's worker count: a node that parallelises inside uses this
  /// Directories outside the run directory that this run may write to (`--allow-write`).
  std::vector<std::string> allowed_write_dirs;

  /// Relative paths a node reads are relative to its graph file; those it writes, to the run dir.
  std::string read_path(const std::string& path) const;
  /// Throws std::runtime_error when the path leads outside the run directory and every allowed
  /// directory (absolute, `..`, or through a symlink that exists).
  std::string write_path(const std::string& path) const;
};

/// Why writing `path` (relative to `run_dir`, or absolute) would leave `run_dir` and every
/// directory of `allowed`; "" when it stays inside. Lexical unless `follow_symlinks`, which
/// resolves the symlinks of the part of each path that exists.
std::string write_path_problem(const std::string& path, const std::string& run_dir,
                               const std::vector<std::string>& allowed, bool follow_symlinks);

/// What a node sees while it runs. Implemented by the scheduler and by the test harness.
class ProcessContext {
 public:
  virtual ~ProcessContext() = default;

  /// The input of this firing on a port: the value (throws when the port has none this time; see
  /// has()), the packet (empty() when none), whether there is one, and everything a collect
  /// input gathered (in arrival order).
  template <class T>
  const T& get(InputPort<T> port) const {
    static_assert(!std::is_same_v<T, AnyValue>, "an AnyValue input is read with packet()");
    return input(port.index).template get<T>();
  }
  template <class T>
  const Packet& packet(InputPort<T> port) const {
    return input(port.index);
  }
  template <class T>
  bool has(InputPort<T> port) const {
    return !input(port.index).empty();
  }
  template <class T>
  const std::vector<Packet>& collected(InputPort<T> port) const {
    return collected(port.index);
  }

  /// Timestamp of this firing (the inputs' common timestamp, or the triggering packet's).
  virtual int64_t timestamp() const = 0;

  /// Sends a value on an output port, at `timestamp_ns` or the firing's timestamp; the engine
  /// assigns the sequence number.
  template <class T>
  void emit(OutputPort<T> port, std::type_identity_t<std::shared_ptr<const T>> value,
            int64_t timestamp_ns) {
    static_assert(!std::is_same_v<T, AnyValue>, "an AnyValue output emits a Packet");
    emit(port.index, make_packet<T>(std::move(value), timestamp_ns));
  }
  template <class T>
  void emit(OutputPort<T> port, std::type_identity_t<std::shared_ptr<const T>> value) {
    static_assert(!std::is_same_v<T, AnyValue>, "an AnyValue output emits a Packet");
    emit(port.index, make_packet<T>(std::move(value), timestamp()));
  }
  /// A packet as it came (e.g. forwarded from an AnyValue input); checked against the port.
  template <class T>
  void emit(OutputPort<T> port, Packet packet) {
    emit(port.index, std::move(packet));
  }

  /// Sources: no more packets will come from this node.
  virtual void end_of_stream() = 0;
  /// True once the run is asked to stop (SIGINT, an error elsewhere): sources should return.
  virtual bool stop_requested() const = 0;
  /// Long work says where it is: a stage ("learning: RAND BALAN") and the fraction of it done,
  /// in [0, 1]. `affordflow run` shows it on its progress line. Thread-safe and cheap: a node may
  /// call it from its own worker threads, as often as it likes, while its process() or finish()
  /// runs (the context does not outlive the call).
  virtual void report_progress(const std::string& stage, double fraction) {
    (void)stage;
    (void)fraction;
  }

  virtual const NodeEnvironment& env() const = 0;

 protected:
  // By port index, for the typed accessors above; implemented by the scheduler and the harness.
  virtual const Packet& input(int index) const = 0;
  virtual const std::vector<Packet>& collected(int index) const = 0;
  virtual void emit(int output, Packet packet) = 0;
};

class Node {
 public:
  virtual ~Node() = default;
  /// Called once before any data flows (open files, allocate). An error stops the run.
  virtual Status open(const NodeEnvironment&) { return Status::Ok(); }
  /// Called when the synchronisation policy is met; for sources, repeatedly until
  /// end_of_stream(); for collect nodes, once when every collect input has ended.
  virtual Status process(ProcessContext& ctx) = 0;
  /// Called once after the last input (or, for sources, at end-of-stream / stop): flush here.
  virtual Status finish(ProcessContext&) { return Status::Ok(); }
};

}  // namespace affordflow
