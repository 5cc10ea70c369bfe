// Graph endpoints on DDS topics: dds_publish (any port type with a codec -> topic) and
// dds_subscribe (topic -> an output of a declared type).
#include <spdlog/spdlog.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "affordflow/dds/codecs.h"
#include "affordflow/dds/participant.h"
#include "affordflow/dds/topic_names.h"
#include "affordflow/engine/registry.h"
#include "affordflow/types/camera_info.h"
#include "affordflow/types/camera_view.h"
#include "affordflow/types/image.h"
#include "affordflow/types/markers.h"
#include "affordflow/types/point_cloud.h"
#include "affordflow/types/record.h"
#include "typed_emitter.h"

namespace affordflow::dds {
namespace {

using Clock = std::chrono::steady_clock;

std::string codec_types_text() {
  std::string s;
  for (const auto& t : codec_port_types()) s += (s.empty() ? "" : ", ") + t;
  return s;
}

/// QoS parameters shared by both endpoint types.
struct EndpointParams {
  std::string topic;
  std::string reliability = "reliable";
  std::string history = "keep_last";
  int64_t depth = 10;
  std::string durability = "volatile";
  int64_t domain = -1;
  std::string profile;

  template <class V>
  void visit_endpoint(V& v) {
    v("topic", topic, "ROS 2 topic name, e.g. /affordflow/tool_cloud (DDS topic rt/affordflow/...)",
      non_empty());
    v("reliability", reliability, "reliable or best_effort", one_of({"reliable", "best_effort"}));
    v("history", history, "keep_last (the newest `depth` samples) or keep_all",
      one_of({"keep_last", "keep_all"}));
    v("depth", depth, "history depth for keep_last", range(1, 100000));
    v("durability", durability,
      "volatile, or transient_local (late-joining subscribers get the publisher's history)",
      one_of({"volatile", "transient_local"}));
    v("domain", domain, "DDS domain id; -1 = AFFORDFLOW_DDS_DOMAIN or 0", range(-1, 232));
    v("profile", profile,
      "participant profile: local (only this machine), network, secure (network with DDS "
      "Security), or a Fast DDS XML file; empty = AFFORDFLOW_DDS_PROFILE or local");
  }
  std::string validate_endpoint() const { return check_ros_topic_name(topic); }

  template <class Qos>
  void apply(Qos& q) const {
    q.reliability().kind = reliability == "reliable" ? fdds::RELIABLE_RELIABILITY_QOS
                                                     : fdds::BEST_EFFORT_RELIABILITY_QOS;
    q.durability().kind = durability == "transient_local" ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                          : fdds::VOLATILE_DURABILITY_QOS;
    q.history().kind =
        history == "keep_all" ? fdds::KEEP_ALL_HISTORY_QOS : fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = static_cast<int32_t>(depth);
  }
  std::string qos_text() const {
    return reliability + ", " + history +
           (history == "keep_last" ? " " + std::to_string(depth) : "") + ", " + durability;
  }
};

Status resolve_domain_param(const std::string& where, int64_t domain, int* out) {
  Status s = resolve_domain(static_cast<int>(domain), out);
  return s.ok() ? s : Status::Error(where + ": " + s.message());
}

// --- dds_publish --------------------------------------------------------------------------

struct PublishParams : EndpointParams {
  std::string type;
  int64_t wait_for_subscribers = 0;
  double wait_timeout_s = 10.0;
  double linger_s = 0.0;
  double ack_timeout_s = 5.0;

  template <class V>
  void visit(V& v) {
    visit_endpoint(v);
    v("type", type,
      "port type expected on the input (PointCloud, Image, Record, FeatureVector, CameraView, "
      "MarkerArray, CameraInfo); "
      "empty = the type of the first packet");
    v("wait_for_subscribers", wait_for_subscribers,
      "before the first message, wait until this many subscribers have matched", range(0, 1000));
    v("wait_timeout_s", wait_timeout_s,
      "how long to wait for them (then an error), and the longest a keep_all write may block",
      range(0.0, 3600.0));
    v("linger_s", linger_s,
      "after the last input, keep the writer this long (for transient_local late joiners)",
      range(0.0, 86400.0));
    v("ack_timeout_s", ack_timeout_s,
      "reliable: at the end, wait up to this long for every subscriber to acknowledge",
      range(0.0, 3600.0));
  }
  std::string validate() const {
    std::string e = validate_endpoint();
    if (!e.empty()) return "topic: " + e;
    if (!type.empty() && !make_codec_for_port_type(type))
      return "type: no DDS codec for '" + type + "' (codecs: " + codec_types_text() + ")";
    return "";
  }
};

class DdsPublish : public Node {
 public:
  static constexpr const char* kType = "dds_publish";
  using Params = PublishParams;
  struct Ports {
    InputPort<AnyValue> in;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("dds").doc(
        "Publishes every input packet on a DDS topic (ROS 2 naming: /a/b is DDS topic rt/a/b) with "
        "the QoS given; header.stamp is the packet timestamp. Types with a codec: PointCloud "
        "(sensor_msgs/PointCloud2), Image (sensor_msgs/Image), Record (affordflow_msgs/Record), "
        "FeatureVector (affordflow_msgs/FeatureVector), CameraView (affordflow_msgs/CameraView), "
        "MarkerArray (visualization_msgs/MarkerArray), CameraInfo (sensor_msgs/CameraInfo).");
    return {d.input<AnyValue>("in", "packets to publish (a type with a DDS codec)").queue(16)};
  }
  DdsPublish(const Params& p, Ports ports) : p_(p), ports_(ports) {}
  ~DdsPublish() override { close(); }

  Status open(const NodeEnvironment& env) override {
    name_ = env.name;
    if (!p_.type.empty()) return setup(p_.type);
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    const Packet& in = ctx.packet(ports_.in);
    if (in.empty()) return Status::Ok();
    if (!codec_) {
      const PortTypeInfo* info = PortTypeRegistry::instance().find(in.type);
      if (!info) return Status::Error("input packet of an unregistered C++ type");
      Status s = setup(info->name);
      if (!s.ok()) return s;
    }
    Status s = codec_->encode(in, sample_.get());
    if (!s.ok()) return Status::Error("topic " + p_.topic + ": " + s.message());
    if (!writer_->write(sample_.get()))
      return Status::Error("topic " + p_.topic +
                           ": DDS write failed (a keep_all history full for " +
                           std::to_string(p_.wait_timeout_s) + " s, or the sample is too large)");
    ++written_;
    return Status::Ok();
  }

  Status finish(ProcessContext& ctx) override {
    if (writer_) {
      if (p_.reliability == "reliable" && p_.ack_timeout_s > 0) {
        const auto ms = static_cast<int64_t>(p_.ack_timeout_s * 1000);
        if (writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(
                static_cast<int32_t>(ms / 1000), static_cast<uint32_t>(ms % 1000) * 1000000u)) !=
            ReturnCode_t::RETCODE_OK)
          spdlog::warn("{}: not every subscriber of {} acknowledged within {} s", name_, p_.topic,
                       p_.ack_timeout_s);
      }
      const auto until = Clock::now() + std::chrono::duration<double>(p_.linger_s);
      while (Clock::now() < until && !ctx.stop_requested())
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      fdds::PublicationMatchedStatus matched;
      writer_->get_publication_matched_status(matched);
      spdlog::info("{}: {} message(s) on {} ({} subscriber(s) matched in all)", name_, written_,
                   p_.topic, matched.total_count);
    }
    close();
    return Status::Ok();
  }

 private:
  Status setup(const std::string& port_type) {
    codec_ = make_codec_for_port_type(port_type);
    if (!codec_)
      return Status::Error("no DDS codec for port type '" + port_type +
                           "' (codecs: " + codec_types_text() + ")");
    if (!p_.type.empty() && p_.type != port_type)
      return Status::Error("input carries " + port_type + " but type is " + p_.type);
    int domain = 0;
    Status s = resolve_domain_param(name_, p_.domain, &domain);
    if (!s.ok()) return s;
    participant_ = Participant::shared({domain, p_.profile}, &s);
    if (!participant_) return s;
    const std::string dds_topic = to_dds_topic(p_.topic);
    fdds::Topic* topic = participant_->topic(dds_topic, *codec_, &s);
    if (!topic) return s;
    participant_->expect(dds_topic, codec_->dds_type());
    fdds::DataWriterQos qos = participant_->publisher()->get_default_datawriter_qos();
    p_.apply(qos);
    const auto block_ms = static_cast<int64_t>(p_.wait_timeout_s * 1000);
    qos.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(
        static_cast<int32_t>(block_ms / 1000), static_cast<uint32_t>(block_ms % 1000) * 1000000u);
    writer_ = participant_->publisher()->create_datawriter(topic, qos);
    if (!writer_) return Status::Error("cannot create a DDS writer on " + dds_topic);
    sample_ = codec_->new_sample();
    spdlog::debug("{}: publishing {} on {} (domain {}, {})", name_, codec_->dds_type(), dds_topic,
                  domain, p_.qos_text());
    if (p_.wait_for_subscribers > 0) {
      const auto until = Clock::now() + std::chrono::duration<double>(p_.wait_timeout_s);
      fdds::PublicationMatchedStatus matched;
      for (;;) {
        writer_->get_publication_matched_status(matched);
        if (matched.current_count >= p_.wait_for_subscribers) break;
        if (Clock::now() >= until)
          return Status::Error("topic " + p_.topic + ": " + std::to_string(matched.current_count) +
                               " of " + std::to_string(p_.wait_for_subscribers) +
                               " subscriber(s) matched within " +
                               std::to_string(p_.wait_timeout_s) + " s");
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    return Status::Ok();
  }
  void close() {
    if (writer_ && participant_) participant_->publisher()->delete_datawriter(writer_);
    writer_ = nullptr;
  }

  Params p_;
  Ports ports_;
  std::string name_;
  std::unique_ptr<TopicCodec> codec_;
  std::shared_ptr<Participant> participant_;
  fdds::DataWriter* writer_ = nullptr;
  std::shared_ptr<void> sample_;
  uint64_t written_ = 0;
};
AFFORDFLOW_REGISTER_NODE(DdsPublish);

// --- dds_subscribe ------------------------------------------------------------------------

struct SubscribeParams : EndpointParams {
  std::string type = "PointCloud";
  int64_t count = 0;
  double idle_timeout_s = 0.0;
  std::string frame;

  template <class V>
  void visit(V& v) {
    visit_endpoint(v);
    v("type", type,
      "port type of the topic's messages; packets leave on the output of that type (cloud, "
      "image, record, features, view, markers, info)",
      one_of({"PointCloud", "Image", "Record", "FeatureVector", "CameraView", "MarkerArray",
              "CameraInfo"}));
    v("count", count, "stop after this many messages; 0 = no limit", at_least(0));
    v("idle_timeout_s", idle_timeout_s,
      "stop when no message came for this long (from the start, then from the last message); "
      "0 = never (until SIGINT or count)",
      range(0.0, 86400.0));
    v("frame", frame,
      "the frame the messages must be in (and the output's frame contract); messages in another "
      "frame are dropped and counted; empty = any");
  }
  std::string validate() const {
    std::string e = validate_endpoint();
    return e.empty() ? "" : "topic: " + e;
  }
};

class DdsSubscribe : public Node {
 public:
  static constexpr const char* kType = "dds_subscribe";
  using Params = SubscribeParams;
  struct Ports {
    OutputPort<PointCloud> cloud;
    OutputPort<Image> image;
    OutputPort<Record> record;
    OutputPort<FeatureVector> features;
    OutputPort<CameraView> view;
    OutputPort<MarkerArray> markers;
    OutputPort<CameraInfo> info;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("dds").doc(
        "Receives messages of a DDS topic (ROS 2 naming: /a/b is DDS topic rt/a/b) and emits them "
        "on the output of the declared `type`, timestamped with header.stamp. Stops after `count` "
        "messages, after `idle_timeout_s` without one, or on SIGINT. Malformed messages (bad CDR, "
        "inconsistent sizes, unknown encodings, wrong frame) are dropped, counted and logged; a "
        "publisher of another type on the topic is reported.");
    return {d.output<PointCloud>("cloud", "type PointCloud: sensor_msgs/PointCloud2 messages")
                .frame_from_param("frame"),
            d.output<Image>("image", "type Image: sensor_msgs/Image messages")
                .frame_from_param("frame"),
            d.output<Record>("record", "type Record: affordflow_msgs/Record messages"),
            d.output<FeatureVector>("features",
                                    "type FeatureVector: affordflow_msgs/FeatureVector messages"),
            d.output<CameraView>("view",
                                 "type CameraView: affordflow_msgs/CameraView messages (depth, "
                                 "labels, colour, intrinsics, poses)"),
            d.output<MarkerArray>("markers",
                                  "type MarkerArray: visualization_msgs/MarkerArray messages")
                .frame_from_param("frame"),
            d.output<CameraInfo>("info", "type CameraInfo: sensor_msgs/CameraInfo messages")};
  }
  DdsSubscribe(const Params& p, Ports ports) : p_(p) {
    // The output of the declared `type` (one_of() admits only the codecs' types).
    emit_ = emitter_for(p_.type, ports.cloud, ports.image, ports.record, ports.features, ports.view,
                        ports.markers, ports.info);
  }
  ~DdsSubscribe() override { close(); }

  Status open(const NodeEnvironment& env) override {
    name_ = env.name;
    if (!emit_) return Status::Error("no output of type '" + p_.type + "'");
    codec_ = make_codec_for_port_type(p_.type);
    if (!codec_) return Status::Error("no DDS codec for port type '" + p_.type + "'");
    int domain = 0;
    Status s = resolve_domain_param(name_, p_.domain, &domain);
    if (!s.ok()) return s;
    participant_ = Participant::shared({domain, p_.profile}, &s);
    if (!participant_) return s;
    dds_topic_ = to_dds_topic(p_.topic);
    fdds::Topic* topic = participant_->topic(dds_topic_, *codec_, &s);
    if (!topic) return s;
    participant_->expect(dds_topic_, codec_->dds_type());
    fdds::DataReaderQos qos = participant_->subscriber()->get_default_datareader_qos();
    p_.apply(qos);
    reader_ = participant_->subscriber()->create_datareader(topic, qos);
    if (!reader_) return Status::Error("cannot create a DDS reader on " + dds_topic_);
    sample_ = codec_->new_sample();
    undecodable_base_ = participant_->undecodable(codec_->dds_type());
    last_activity_ = Clock::now();
    spdlog::debug("{}: subscribed to {} ({}) on domain {}, {}", name_, dds_topic_,
                  codec_->dds_type(), domain, p_.qos_text());
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    if (ctx.stop_requested() || (p_.count > 0 && emitted_ >= static_cast<uint64_t>(p_.count))) {
      ctx.end_of_stream();
      return Status::Ok();
    }
    check_health();
    fdds::SampleInfo info;
    ReturnCode_t rc = reader_->take_next_sample(sample_.get(), &info);
    if (rc == ReturnCode_t::RETCODE_NO_DATA) {
      if (p_.idle_timeout_s > 0 &&
          Clock::now() - last_activity_ > std::chrono::duration<double>(p_.idle_timeout_s)) {
        spdlog::info("{}: no message on {} for {} s: ending", name_, p_.topic, p_.idle_timeout_s);
        ctx.end_of_stream();
        return Status::Ok();
      }
      reader_->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 20'000'000));
      return Status::Ok();
    }
    if (rc != ReturnCode_t::RETCODE_OK)
      return Status::Error("topic " + p_.topic + ": DDS take failed (return code " +
                           std::to_string(rc()) + ")");
    if (!info.valid_data) return Status::Ok();  // disposal / unregistration notices
    last_activity_ = Clock::now();
    ++received_;
    Packet packet;
    Status s = codec_->decode(sample_.get(), &packet);
    if (!s.ok()) {
      drop("malformed message: " + s.message());
      return Status::Ok();
    }
    if (!p_.frame.empty()) {
      const std::string* frame = nullptr;
      if (packet.holds<PointCloud>()) frame = &packet.get<PointCloud>().frame;
      if (packet.holds<Image>()) frame = &packet.get<Image>().frame;
      if (frame && *frame != p_.frame) {
        drop("message in frame '" + *frame + "', expected '" + p_.frame + "'");
        return Status::Ok();
      }
    }
    emit_(ctx, std::move(packet));
    ++emitted_;
    if (p_.count > 0 && emitted_ >= static_cast<uint64_t>(p_.count)) ctx.end_of_stream();
    return Status::Ok();
  }

  Status finish(ProcessContext&) override {
    if (reader_) {
      check_health();
      const uint64_t undecodable =
          participant_->undecodable(codec_->dds_type()) - undecodable_base_;
      spdlog::info(
          "{}: {} message(s) from {}: {} emitted, {} dropped (malformed/wrong frame), {} "
          "undecodable, {} type mismatch(es)",
          name_, received_, p_.topic, emitted_, dropped_, undecodable,
          participant_->type_mismatches(dds_topic_));
    }
    close();
    return Status::Ok();
  }

 private:
  void drop(const std::string& why) {
    ++dropped_;
    if (dropped_ <= 5 || dropped_ % 100 == 0)
      spdlog::warn("{}: dropped message {} on {} ({} dropped so far): {}", name_, received_,
                   p_.topic, dropped_, why);
  }
  /// Logs what discovery and deserialisation saw since the last check.
  void check_health() {
    const uint64_t undecodable = participant_->undecodable(codec_->dds_type()) - undecodable_base_;
    if (undecodable != undecodable_logged_) {
      spdlog::warn(
          "{}: {} undecodable (malformed CDR) {} sample(s) dropped so far on this "
          "participant",
          name_, undecodable, codec_->dds_type());
      undecodable_logged_ = undecodable;
    }
    fdds::RequestedIncompatibleQosStatus qos;
    if (reader_->get_requested_incompatible_qos_status(qos) == ReturnCode_t::RETCODE_OK &&
        qos.total_count > incompatible_logged_) {
      incompatible_logged_ = qos.total_count;
      spdlog::error(
          "{}: a publisher of {} has QoS incompatible with this subscriber ({}); "
          "policy id {}",
          name_, p_.topic, p_.qos_text(), qos.last_policy_id);
    }
  }
  void close() {
    if (reader_ && participant_) participant_->subscriber()->delete_datareader(reader_);
    reader_ = nullptr;
  }

  Params p_;
  Emitter emit_;
  std::string name_;
  std::string dds_topic_;
  std::unique_ptr<TopicCodec> codec_;
  std::shared_ptr<Participant> participant_;
  fdds::DataReader* reader_ = nullptr;
  std::shared_ptr<void> sample_;
  Clock::time_point last_activity_;
  uint64_t received_ = 0, emitted_ = 0, dropped_ = 0;
  uint64_t undecodable_base_ = 0, undecodable_logged_ = 0;
  uint32_t incompatible_logged_ = 0;
};
AFFORDFLOW_REGISTER_NODE(DdsSubscribe);

}  // namespace
}  // namespace affordflow::dds
