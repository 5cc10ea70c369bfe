// mcap_record: records ports of a graph into an MCAP file (ros2 profile, CDR), one input per
// topic its parameters name.
// mcap_source: plays channels of an MCAP file into a graph, lock-step or at recorded pace, one
// output per channel its parameters name.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <thread>
#include <vector>

#include "affordflow/dds/codecs.h"
#include "affordflow/dds/topic_names.h"
#include "affordflow/engine/node.h"
#include "affordflow/engine/params.h"
#include "affordflow/engine/port_types.h"
#include "affordflow/engine/registry.h"
#include "affordflow/mcap/reader.h"
#include "affordflow/mcap/ros2.h"
#include "affordflow/mcap/writer.h"
#include "affordflow/types/camera_info.h"
#include "affordflow/types/camera_view.h"
#include "provenance.h"

namespace affordflow::mcap_nodes {
namespace {

namespace fs = std::filesystem;
/// Most ports one list parameter may name (topics; clouds, images, ... each): a bound against
/// hostile values, far above any real recording.
constexpr size_t kMaxListPorts = 256;

// --- mcap_record --------------------------------------------------------------------------

struct RecordParams {
  std::string path = "recording.mcap";
  std::vector<std::string> topics;
  std::string compression = "zstd";
  int64_t chunk_kib = 4096;
  template <class V>
  void visit(V& v) {
    v("path", path, "MCAP file to write (relative to the run directory)", non_empty().written());
    v("topics", topics,
      "ROS 2 topic names of the recorded inputs: one input in<i> per topic, recorded as channel "
      "topics[i]",
      list_size(0, kMaxListPorts));
    v("compression", compression, "chunk compression", one_of({"zstd", "lz4", "none"}));
    v("chunk_kib", chunk_kib, "uncompressed chunk size, KiB (memory held per recorder)",
      range(1, 1 << 20));
  }
};

class McapRecord : public Node {
 public:
  static constexpr const char* kType = "mcap_record";
  using Params = RecordParams;
  struct Ports {
    std::vector<InputPort<AnyValue>> in;  ///< in<i>: channel topics[i]
  };
  static Ports declare(NodeDecl& d, const Params& p) {
    d.category("io").sync(SyncPolicy::kMerge);
    d.doc(
        "Records its inputs into an MCAP file (ros2 profile: CDR messages, ros2msg schemas, "
        "offered QoS), one channel per input named by `topics`. Packets are taken in timestamp "
        "order across the inputs (a deterministic merge: the same run gives the same file); the "
        "packet timestamp is the message's log and publish time. The file carries the resolved "
        "graph as an attachment and the command line, version, parameters and seeds as "
        "metadata. Port types: PointCloud, Image, Record, FeatureVector, CameraView, MarkerArray, "
        "CameraInfo.");
    Ports ports;
    for (size_t i = 0; i < p.topics.size(); ++i)
      ports.in.push_back(d.input<AnyValue>("in" + std::to_string(i),
                                           "recorded as channel topics[" + std::to_string(i) + "]")
                             .make_optional());
    return ports;
  }
  McapRecord(const Params& p, Ports ports) : p_(p), ports_(std::move(ports)) {}

  Status open(const NodeEnvironment& env) override {
    name_ = env.name;
    if (p_.topics.empty())
      return Status::Error("node '" + name_ + "': `topics` names no topic (one per input)");
    for (const std::string& t : p_.topics) {
      const std::string problem = dds::check_ros_topic_name(t);
      if (!problem.empty())
        return Status::Error("node '" + name_ + "': topics: '" + t + "': " + problem);
    }
    path_ = env.write_path(p_.path);
    std::error_code ec;
    if (fs::path(path_).has_parent_path())
      fs::create_directories(fs::path(path_).parent_path(), ec);
    mcap::WriterOptions o;
    o.compression = p_.compression == "none" ? "" : p_.compression;
    o.chunk_size = static_cast<uint64_t>(p_.chunk_kib) << 10;
    mcap::Result r = writer_.open(path_, o);
    if (!r.ok()) return Status::Error("node '" + name_ + "': " + r.message());
    std::string graph_yaml;
    const fs::path resolved = fs::path(env.run_dir) / "graph.resolved.yaml";
    if (std::ifstream f(resolved); f)
      graph_yaml.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    std::string topics;
    for (const auto& t : p_.topics) topics += (topics.empty() ? "" : " ") + t;
    r = write_provenance(writer_, graph_yaml,
                         {{"recorder", "mcap_record node '" + env.name + "'"}, {"topics", topics}});
    if (!r.ok()) return Status::Error("node '" + name_ + "': " + r.message());
    channels_.assign(ports_.in.size(), 0);
    codecs_.resize(ports_.in.size());
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    for (size_t i = 0; i < ports_.in.size(); ++i) {
      const Packet& p = ctx.packet(ports_.in[i]);
      if (p.empty()) continue;
      if (channels_[i] == 0) {
        Status s = make_channel(i, p);
        if (!s.ok()) return s;
      }
      Status s = codecs_[i]->encode_cdr(p, buffer_);
      if (!s.ok()) return Status::Error("in" + std::to_string(i) + ": " + s.message());
      const uint64_t t = p.timestamp_ns < 0 ? 0 : static_cast<uint64_t>(p.timestamp_ns);
      mcap::Result r = writer_.write(channels_[i], static_cast<uint32_t>(p.sequence), t, t,
                                     buffer_.data(), buffer_.size());
      if (!r.ok()) return Status::Error(r.message());
    }
    return Status::Ok();
  }

  Status finish(ProcessContext&) override {
    mcap::Result r = writer_.close();
    if (!r.ok()) return Status::Error(r.message());
    return Status::Ok();
  }

 private:
  Status make_channel(size_t i, const Packet& p) {
    const PortTypeInfo* info = PortTypeRegistry::instance().find(p.type);
    const std::string type = info ? info->name : p.type.name();
    codecs_[i] = dds::make_codec_for_port_type(type);
    if (!codecs_[i]) {
      std::string known;
      for (const auto& t : dds::codec_port_types()) known += (known.empty() ? "" : ", ") + t;
      return Status::Error("input in" + std::to_string(i) + " carries " + type +
                           ", which has no message codec (recordable: " + known + ")");
    }
    const std::string& ros = codecs_[i]->ros_type();
    const uint16_t schema =
        writer_.add_schema(ros, mcap::ros2::kSchemaEncoding, mcap::ros2::schema_text(ros));
    // The engine's queues are lossless (block): reliable, keep all, volatile.
    mcap::ros2::Qos qos;
    qos.history = 2;
    qos.depth = 0;
    channels_[i] = writer_.add_channel(
        schema, p_.topics[i], mcap::ros2::kMessageEncoding,
        {{mcap::ros2::kQosKey, mcap::ros2::offered_qos_yaml(qos)}, {"affordflow.port_type", type}});
    return Status::Ok();
  }

  Params p_;
  Ports ports_;
  std::string name_, path_;
  mcap::Writer writer_;
  std::vector<uint16_t> channels_;
  std::vector<std::unique_ptr<dds::TopicCodec>> codecs_;
  std::vector<uint8_t> buffer_;
};
AFFORDFLOW_REGISTER_NODE(McapRecord);

// --- mcap_source --------------------------------------------------------------------------

/// A list parameter of mcap_source: its channels play on outputs <prefix><i>.
struct Slot {
  const char* param;
  const char* prefix;
  const char* ros_type;
};
constexpr Slot kClouds{"clouds", "cloud", "sensor_msgs/msg/PointCloud2"};
constexpr Slot kImages{"images", "image", "sensor_msgs/msg/Image"};
constexpr Slot kRecords{"records", "record", "affordflow_msgs/msg/Record"};
constexpr Slot kFeatures{"features", "features", "affordflow_msgs/msg/FeatureVector"};
constexpr Slot kViews{"views", "view", "affordflow_msgs/msg/CameraView"};
constexpr Slot kInfos{"infos", "info", "sensor_msgs/msg/CameraInfo"};

/// The outputs of one slot: one per channel named in its list.
template <class T>
std::vector<OutputPort<T>> slot_outputs(NodeDecl& d, const Slot& slot,
                                        const std::vector<std::string>& topics) {
  std::vector<OutputPort<T>> ports;
  for (size_t i = 0; i < topics.size(); ++i)
    ports.push_back(d.output<T>(std::string(slot.prefix) + std::to_string(i),
                                std::string(slot.param) + "[" + std::to_string(i) + "]"));
  return ports;
}

struct SourceParams {
  std::string path;
  std::vector<std::string> clouds, images, records, features, views, infos;
  double rate = 0.0;
  template <class V>
  void visit(V& v) {
    v("path", path, "MCAP file to play (relative to the graph file)", non_empty());
    v("clouds", clouds, "PointCloud2 channels: clouds[i] plays on output cloud<i>",
      list_size(0, kMaxListPorts));
    v("images", images, "Image channels: images[i] plays on output image<i>",
      list_size(0, kMaxListPorts));
    v("records", records, "Record channels: records[i] plays on output record<i>",
      list_size(0, kMaxListPorts));
    v("features", features, "FeatureVector channels: features[i] plays on output features<i>",
      list_size(0, kMaxListPorts));
    v("views", views, "CameraView channels: views[i] plays on output view<i>",
      list_size(0, kMaxListPorts));
    v("infos", infos,
      "CameraInfo channels (a camera's calibration, e.g. /camera/depth/camera_info): infos[i] "
      "plays on output info<i>",
      list_size(0, kMaxListPorts));
    v("rate", rate,
      "0: as fast as the graph takes the packets (lock-step, lossless); R > 0: R times the "
      "recorded pace (log times)",
      range(0, 1e6));
  }
};

class McapSource : public Node {
 public:
  static constexpr const char* kType = "mcap_source";
  using Params = SourceParams;
  struct Ports {
    std::vector<OutputPort<PointCloud>> clouds;  ///< cloud<i>: channel clouds[i]
    std::vector<OutputPort<Image>> images;
    std::vector<OutputPort<Record>> records;
    std::vector<OutputPort<FeatureVector>> features;
    std::vector<OutputPort<CameraView>> views;
    std::vector<OutputPort<CameraInfo>> infos;
  };
  static Ports declare(NodeDecl& d, const Params& p) {
    d.category("io");
    d.doc(
        "Plays channels of an MCAP file (CDR, ros2 profile) into the graph, in file order; each "
        "packet has the timestamp of its message's header.stamp, so a replay reproduces the "
        "recorded stream. Lock-step by default (the graph's back-pressure sets the pace: "
        "nothing is dropped and outputs are identical on every replay); `rate` keeps the "
        "recorded timing. CRCs are checked: a damaged file stops the run with its offset.");
    Ports ports;
    ports.clouds = slot_outputs<PointCloud>(d, kClouds, p.clouds);
    ports.images = slot_outputs<Image>(d, kImages, p.images);
    ports.records = slot_outputs<Record>(d, kRecords, p.records);
    ports.features = slot_outputs<FeatureVector>(d, kFeatures, p.features);
    ports.views = slot_outputs<CameraView>(d, kViews, p.views);
    ports.infos = slot_outputs<CameraInfo>(d, kInfos, p.infos);
    return ports;
  }
  McapSource(const Params& p, Ports ports) : p_(p), ports_(std::move(ports)) {}

  Status open(const NodeEnvironment& env) override {
    path_ = env.read_path(p_.path);
    mcap::Result r = reader_.open(path_);
    if (!r.ok()) return Status::Error(r.message());
    for (const std::string& w : reader_.warnings()) spdlog::warn("{}", w);
    Status routed = add_routes(kClouds, p_.clouds, ports_.clouds);
    if (routed.ok()) routed = add_routes(kImages, p_.images, ports_.images);
    if (routed.ok()) routed = add_routes(kRecords, p_.records, ports_.records);
    if (routed.ok()) routed = add_routes(kFeatures, p_.features, ports_.features);
    if (routed.ok()) routed = add_routes(kViews, p_.views, ports_.views);
    if (routed.ok()) routed = add_routes(kInfos, p_.infos, ports_.infos);
    if (!routed.ok()) return routed;
    if (routes_.empty())
      return Status::Error("node '" + env.name +
                           "': no channel to play (set clouds, images, "
                           "records, features, views or infos)");
    cursor_ = std::make_unique<mcap::RecordCursor>(reader_);
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    mcap::MessageView m;
    while (!ctx.stop_requested() && cursor_->next_message(&m)) {
      auto it = routes_.find(m.channel_id);
      if (it == routes_.end()) continue;
      Packet p;
      Status s = it->second.codec->decode_cdr(m.data, m.size, &p);
      if (!s.ok())
        return Status::Error(path_ + ": channel '" + it->second.topic + "', message " +
                             std::to_string(m.sequence) + ": " + s.message());
      if (p_.rate > 0) pace(ctx, m.log_time);
      it->second.emit(ctx, std::move(p));
      return Status::Ok();
    }
    if (!cursor_->error().ok() && !ctx.stop_requested())
      return Status::Error(cursor_->error().message());
    ctx.end_of_stream();
    return Status::Ok();
  }

 private:
  /// Routes the channels of one slot's list to its outputs (list entry i: outputs[i]).
  template <class T>
  Status add_routes(const Slot& slot, const std::vector<std::string>& topics,
                    const std::vector<OutputPort<T>>& outputs) {
    const auto& channels = reader_.summary().channels;
    for (size_t i = 0; i < topics.size() && i < outputs.size(); ++i) {
      const mcap::Channel* found = nullptr;
      std::string names;
      for (const auto& [id, c] : channels) {
        names += (names.empty() ? "" : ", ") + c.topic;
        if (c.topic == topics[i]) found = &c;
      }
      if (!found)
        return Status::Error(path_ + " has no channel '" + topics[i] + "' (" + slot.param + "[" +
                             std::to_string(i) + "]); its channels: " + names);
      const auto s = reader_.summary().schemas.find(found->schema_id);
      const std::string schema = s == reader_.summary().schemas.end() ? "" : s->second.name;
      if (schema != slot.ros_type || found->message_encoding != mcap::ros2::kMessageEncoding)
        return Status::Error(path_ + ": channel '" + topics[i] + "' holds " + schema + " (" +
                             found->message_encoding + "), but " + slot.param + " plays " +
                             slot.ros_type + " (cdr)");
      Route& route = routes_[found->id];
      const OutputPort<T> port = outputs[i];
      route.emit = [port](ProcessContext& ctx, Packet packet) {
        ctx.emit(port, std::move(packet));
      };
      route.codec = dds::make_codec_for_port_type(PortType<T>::name);
      route.topic = topics[i];
    }
    return Status::Ok();
  }

  void pace(ProcessContext& ctx, uint64_t log_time) {
    const auto now = std::chrono::steady_clock::now();
    if (!started_) {
      started_ = true;
      start_ = now;
      first_log_ = log_time;
    }
    const double dt = static_cast<double>(log_time - std::min(log_time, first_log_)) / p_.rate;
    const auto due = start_ + std::chrono::nanoseconds(static_cast<int64_t>(dt));
    for (auto t = now; t < due && !ctx.stop_requested(); t = std::chrono::steady_clock::now())
      std::this_thread::sleep_for(
          std::min<std::chrono::steady_clock::duration>(due - t, std::chrono::milliseconds(10)));
  }

  struct Route {
    std::function<void(ProcessContext&, Packet)> emit;  ///< on the list entry's output
    std::string topic;
    std::unique_ptr<dds::TopicCodec> codec;
  };
  Params p_;
  Ports ports_;
  std::string path_;
  mcap::Reader reader_;
  std::unique_ptr<mcap::RecordCursor> cursor_;
  std::map<uint16_t, Route> routes_;
  bool started_ = false;
  std::chrono::steady_clock::time_point start_;
  uint64_t first_log_ = 0;
};
AFFORDFLOW_REGISTER_NODE(McapSource);

}  // namespace
}  // namespace affordflow::mcap_nodes
