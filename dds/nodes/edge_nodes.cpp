// The two ends of an edge between processes (dds/include/affordflow/dds/placement.h): the
// placement inserts them, graph files do not name them.
//
// Every wait is bounded or ends with the run: the sender waits for the consuming processes'
// readers (match_timeout_s) and, while a reader's history is full, retries as long as the reader
// is matched and the run is not stopping; the receiver ends its stream at the sender's end
// marker, and fails when no sender appears (start_timeout_s) or the sender disappears without
// one (lost_timeout_s).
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

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "affordflow/dds/codecs.h"
#include "affordflow/dds/edge_qos.h"
#include "affordflow/dds/participant.h"
#include "affordflow/dds/placement.h"
#include "affordflow/engine/graph.h"
#include "affordflow/engine/registry.h"
#include "affordflow/types/camera_info.h"
#include "affordflow/types/camera_view.h"
#include "affordflow/types/markers.h"
#include "affordflow/types/record.h"
#include "typed_emitter.h"

namespace affordflow::dds {
namespace {

using Clock = std::chrono::steady_clock;

eprosima::fastrtps::Duration_t duration(double seconds) {
  const auto ms = static_cast<int64_t>(seconds * 1000);
  return eprosima::fastrtps::Duration_t(static_cast<int32_t>(ms / 1000),
                                        static_cast<uint32_t>(ms % 1000) * 1000000u);
}

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// The end marker: one sample, kept for readers that match after it was written.
template <class Qos>
void end_qos(Qos& q) {
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
}

std::string end_topic(const std::string& topic) {
  return topic + "/_end";
}

struct Endpoint {
  std::shared_ptr<Participant> participant;
  std::unique_ptr<TopicCodec> codec;      // the edge's type
  std::unique_ptr<TopicCodec> end_codec;  // Record
  fdds::Topic* topic = nullptr;
  fdds::Topic* end = nullptr;
};

Status open_endpoint(const std::string& dds_topic, const std::string& type, Endpoint* e) {
  e->codec = make_codec_for_port_type(type);
  e->end_codec = make_codec_for_port_type("Record");
  if (!e->codec || !e->end_codec) return Status::Error("no DDS codec for port type '" + type + "'");
  Status s;
  e->participant = Participant::shared({-1, ""}, &s);
  if (!e->participant) return s;
  e->topic = e->participant->topic(dds_topic, *e->codec, &s);
  if (!e->topic) return s;
  e->end = e->participant->topic(end_topic(dds_topic), *e->end_codec, &s);
  if (!e->end) return s;
  e->participant->expect(dds_topic, e->codec->dds_type());
  return Status::Ok();
}

// --- process_edge_send ----------------------------------------------------------------------

struct SendParams {
  std::string topic;
  std::string type;
  int64_t readers = 1;
  std::string to;
  double match_timeout_s = 60.0;
  int64_t depth = kEdgeDepth;
  template <class V>
  void visit(V& v) {
    v("topic", topic, "DDS topic of the edge", non_empty());
    v("type", type, "port type carried (one with a DDS codec)", non_empty());
    v("readers", readers, "consuming processes: readers to wait for before the first sample",
      range(1, 1000));
    v("to", to, "names of the consuming processes (for messages)");
    v("match_timeout_s", match_timeout_s,
      "longest wait for the consuming processes' readers (then an error)", range(0.1, 3600.0));
    v("depth", depth, "samples in flight before the writer is held back", range(1, 100000));
  }
};

class ProcessEdgeSend : public Node {
 public:
  static constexpr const char* kType = kEdgeSendType;
  using Params = SendParams;
  struct Ports {
    InputPort<AnyValue> in;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("dds").doc(
        "One end of an edge between processes, inserted by process placement (`process:`): "
        "writes every packet on the edge's DDS topic, then an end marker with the count.");
    return {d.input<AnyValue>("in", "packets of the edge").queue(16)};
  }
  ProcessEdgeSend(const Params& p, Ports ports) : p_(p), ports_(ports) {}
  ~ProcessEdgeSend() override { close(); }

  Status open(const NodeEnvironment& env) override {
    name_ = env.name;
    Status s = open_endpoint(p_.topic, p_.type, &e_);
    if (!s.ok()) return s;
    fdds::DataWriterQos qos = e_.participant->publisher()->get_default_datawriter_qos();
    edge_data_qos(qos, static_cast<int>(p_.depth));
    writer_ = e_.participant->publisher()->create_datawriter(e_.topic, qos);
    fdds::DataWriterQos eq = e_.participant->publisher()->get_default_datawriter_qos();
    end_qos(eq);
    end_writer_ = e_.participant->publisher()->create_datawriter(e_.end, eq);
    if (!writer_ || !end_writer_) return Status::Error("cannot create DDS writers on " + p_.topic);
    sample_ = e_.codec->new_sample();
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    const Packet& in = ctx.packet(ports_.in);
    if (in.empty()) return Status::Ok();
    if (!matched_) {
      Status s = wait_for_readers(writer_, ctx);
      if (!s.ok() || !matched_) return s;
    }
    Status s = e_.codec->encode(in, sample_.get());
    if (!s.ok()) return s;
    return write(writer_, sample_.get(), ctx);
  }

  Status finish(ProcessContext& ctx) override {
    if (!end_writer_) return Status::Ok();
    Status s = wait_for_readers(end_writer_, ctx);
    if (!s.ok()) return s;
    if (!matched_) return Status::Ok();  // stopping before the readers came
    Record end;
    end.columns =
        std::make_shared<const std::vector<std::string>>(std::vector<std::string>{"sent"});
    end.values.emplace_back(static_cast<int64_t>(written_));
    auto end_sample = e_.end_codec->new_sample();
    s = e_.end_codec->encode(make_packet<Record>(std::move(end), 0), end_sample.get());
    if (!s.ok()) return s;
    s = write(end_writer_, end_sample.get(), ctx);
    if (!s.ok()) return s;
    // Every sample and the marker acknowledged (or the readers gone, or the run stopping).
    for (fdds::DataWriter* w : {writer_, end_writer_}) {
      while (w->wait_for_acknowledgments(duration(0.1)) != ReturnCode_t::RETCODE_OK) {
        if (ctx.stop_requested() || matched(w) == 0) break;
      }
    }
    spdlog::debug("{}: {} packet(s) to process(es) {}", name_, written_, p_.to);
    close();
    return Status::Ok();
  }

 private:
  static int matched(fdds::DataWriter* w) {
    fdds::PublicationMatchedStatus m;
    w->get_publication_matched_status(m);
    return m.current_count;
  }
  Status wait_for_readers(fdds::DataWriter* w, ProcessContext& ctx) {
    const auto start = Clock::now();
    while (matched(w) < p_.readers) {
      if (ctx.stop_requested()) {
        matched_ = false;
        return Status::Ok();
      }
      if (since(start) > p_.match_timeout_s)
        return Status::Error("edge topic " + p_.topic + ": " + std::to_string(matched(w)) + " of " +
                             std::to_string(p_.readers) + " reader(s) in process(es) " + p_.to +
                             " matched within " + std::to_string(p_.match_timeout_s) +
                             " s (is the process running?)");
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    if (since(start) > 1.0)
      spdlog::info("{}: waited {:.1f} s for the reader(s) in process(es) {}", name_, since(start),
                   p_.to);
    matched_ = true;
    return Status::Ok();
  }
  /// Whether the run is being stopped, waiting up to a second for it: a stop of the whole run
  /// (Ctrl-C, or the supervisor after a child failed) reaches every process, but not at the same
  /// instant, and a reader whose process already drained and ended is then not a failure.
  static bool stop_follows(ProcessContext& ctx) {
    const auto start = Clock::now();
    while (!ctx.stop_requested()) {
      if (since(start) > 1.0) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }
  /// A full history holds write() back for up to 100 ms at a time: retried while the readers
  /// are there.
  Status write(fdds::DataWriter* w, void* sample, ProcessContext& ctx) {
    // A reader that went away (its process ended or was killed: discovery drops it after the
    // participant's lease) would silently lose every later sample.
    if (matched(w) < p_.readers && !stop_follows(ctx))
      return Status::Error("edge topic " + p_.topic + ": a reader in process(es) " + p_.to +
                           " is gone (the process ended or failed)");
    if (matched(w) < p_.readers) return Status::Ok();  // the run is stopping: dropped
    for (;;) {
      const auto t0 = Clock::now();
      const ReturnCode_t rc = w->write(sample, fdds::HANDLE_NIL);
      if (rc == ReturnCode_t::RETCODE_OK) break;
      if (ctx.stop_requested()) return Status::Ok();  // the run is stopping: the packet is dropped
      if (matched(w) < p_.readers) {
        if (stop_follows(ctx)) return Status::Ok();
        return Status::Error("edge topic " + p_.topic + ": a reader in process(es) " + p_.to +
                             " is gone (the process ended or failed)");
      }
      if (rc != ReturnCode_t::RETCODE_TIMEOUT && since(t0) < 0.05)
        return Status::Error("edge topic " + p_.topic + ": DDS write failed (return code " +
                             std::to_string(rc()) + ")");
    }
    if (w == writer_) ++written_;
    return Status::Ok();
  }
  void close() {
    if (e_.participant) {
      if (writer_) e_.participant->publisher()->delete_datawriter(writer_);
      if (end_writer_) e_.participant->publisher()->delete_datawriter(end_writer_);
    }
    writer_ = end_writer_ = nullptr;
  }

  Params p_;
  Ports ports_;
  std::string name_;
  Endpoint e_;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataWriter* end_writer_ = nullptr;
  std::shared_ptr<void> sample_;
  bool matched_ = false;
  uint64_t written_ = 0;
};
AFFORDFLOW_REGISTER_NODE(ProcessEdgeSend);

// --- process_edge_receive -------------------------------------------------------------------

/// An output named by its port type.
template <class T>
OutputBuilder<T> typed_output(NodeDecl& d) {
  const std::string type = PortType<T>::name;
  return d.output<T>(type, "packets of type " + type);
}

struct ReceiveParams {
  std::string topic;
  std::string type;
  std::string from;
  double start_timeout_s = 60.0;
  double lost_timeout_s = 3.0;
  int64_t depth = kEdgeDepth;
  template <class V>
  void visit(V& v) {
    v("topic", topic, "DDS topic of the edge", non_empty());
    v("type", type, "port type carried; packets leave on the output of that name", non_empty());
    v("from", from, "the producing process (for messages)");
    v("start_timeout_s", start_timeout_s, "longest wait for the sender to appear (then an error)",
      range(0.1, 3600.0));
    v("lost_timeout_s", lost_timeout_s,
      "a sender gone without its end marker for this long is an error", range(0.1, 3600.0));
    v("depth", depth, "samples held before the sender is held back", range(1, 100000));
  }
};

class ProcessEdgeReceive : public Node {
 public:
  static constexpr const char* kType = kEdgeReceiveType;
  using Params = ReceiveParams;
  /// One output per codec port type, named by the type, in codec_port_types() order (the
  /// placement wires the output named by the edge's type).
  struct Ports {
    OutputPort<CameraInfo> info;
    OutputPort<CameraView> view;
    OutputPort<FeatureVector> features;
    OutputPort<Image> image;
    OutputPort<MarkerArray> markers;
    OutputPort<PointCloud> cloud;
    OutputPort<Record> record;
  };
  static Ports declare(NodeDecl& d, const Params&) {
    d.category("dds").doc(
        "The other end of an edge between processes, inserted by process placement (`process:`): "
        "emits the edge's packets (timestamps kept, in order) and ends at the sender's end "
        "marker.");
    return {typed_output<CameraInfo>(d),    typed_output<CameraView>(d),
            typed_output<FeatureVector>(d), typed_output<Image>(d),
            typed_output<MarkerArray>(d),   typed_output<PointCloud>(d),
            typed_output<Record>(d)};
  }
  ProcessEdgeReceive(const Params& p, Ports ports) : p_(p) {
    emit_ = emitter_for(p_.type, ports.info, ports.view, ports.features, ports.image, ports.markers,
                        ports.cloud, ports.record);
  }
  ~ProcessEdgeReceive() override { close(); }

  Status open(const NodeEnvironment& env) override {
    name_ = env.name;
    if (!emit_)
      return Status::Error("edge from process '" + p_.from + "': no output of type '" + p_.type +
                           "'");
    Status s = open_endpoint(p_.topic, p_.type, &e_);
    if (!s.ok()) return s;
    fdds::DataReaderQos qos = e_.participant->subscriber()->get_default_datareader_qos();
    edge_data_qos(qos, static_cast<int>(p_.depth));
    reader_ = e_.participant->subscriber()->create_datareader(e_.topic, qos);
    fdds::DataReaderQos eq = e_.participant->subscriber()->get_default_datareader_qos();
    end_qos(eq);
    end_reader_ = e_.participant->subscriber()->create_datareader(e_.end, eq);
    if (!reader_ || !end_reader_) return Status::Error("cannot create DDS readers on " + p_.topic);
    sample_ = e_.codec->new_sample();
    end_sample_ = e_.end_codec->new_sample();
    return Status::Ok();
  }

  Status process(ProcessContext& ctx) override {
    if (!started_) {
      started_ = true;
      start_ = Clock::now();
    }
    if (ctx.stop_requested()) {
      ctx.end_of_stream();
      return Status::Ok();
    }
    fdds::SampleInfo info;
    ReturnCode_t rc = reader_->take_next_sample(sample_.get(), &info);
    if (rc == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) return Status::Ok();
      Packet packet;
      Status s = e_.codec->decode(sample_.get(), &packet);
      if (!s.ok()) return Status::Error("edge from process '" + p_.from + "': " + s.message());
      emit_(ctx, std::move(packet));
      ++received_;
      return Status::Ok();
    }
    if (rc != ReturnCode_t::RETCODE_NO_DATA)
      return Status::Error("edge topic " + p_.topic + ": DDS take failed (return code " +
                           std::to_string(rc()) + ")");
    if (expected_ < 0 &&
        end_reader_->take_next_sample(end_sample_.get(), &info) == ReturnCode_t::RETCODE_OK &&
        info.valid_data) {
      Packet end;
      Status s = e_.end_codec->decode(end_sample_.get(), &end);
      if (!s.ok()) return Status::Error("edge topic " + p_.topic + ": bad end marker");
      expected_ = static_cast<int64_t>(end.get<Record>().number("sent", "end marker"));
    }
    if (expected_ >= 0 && received_ >= static_cast<uint64_t>(expected_)) {
      ctx.end_of_stream();
      return Status::Ok();
    }
    fdds::SubscriptionMatchedStatus m;
    reader_->get_subscription_matched_status(m);
    if (m.current_count > 0) {
      seen_sender_ = true;
      lost_ = false;
    } else if (!seen_sender_) {
      if (since(start_) > p_.start_timeout_s)
        return Status::Error("no sender for the edge from process '" + p_.from + "' within " +
                             std::to_string(p_.start_timeout_s) + " s (topic " + p_.topic + ")");
    } else {
      if (!lost_) {
        lost_ = true;
        lost_since_ = Clock::now();
      } else if (since(lost_since_) > p_.lost_timeout_s) {
        return Status::Error("process '" + p_.from + "' (the sender of topic " + p_.topic +
                             ") disappeared after " + std::to_string(received_) + " packet(s)" +
                             (expected_ >= 0 ? " of " + std::to_string(expected_) : "") +
                             " without ending its stream");
      }
    }
    reader_->wait_for_unread_message(duration(0.002));
    return Status::Ok();
  }

  Status finish(ProcessContext&) override {
    close();
    return Status::Ok();
  }

 private:
  void close() {
    if (e_.participant) {
      if (reader_) e_.participant->subscriber()->delete_datareader(reader_);
      if (end_reader_) e_.participant->subscriber()->delete_datareader(end_reader_);
    }
    reader_ = end_reader_ = nullptr;
  }

  Params p_;
  std::string name_;
  Endpoint e_;
  Emitter emit_;
  fdds::DataReader* reader_ = nullptr;
  fdds::DataReader* end_reader_ = nullptr;
  std::shared_ptr<void> sample_, end_sample_;
  bool started_ = false, seen_sender_ = false, lost_ = false;
  Clock::time_point start_, lost_since_;
  uint64_t received_ = 0;
  int64_t expected_ = -1;
};
AFFORDFLOW_REGISTER_NODE(ProcessEdgeReceive);

/// The loader's check of edges between processes uses the codecs' port types.
const bool kTransportRegistered = [] {
  register_process_transport(ProcessTransport{"DDS", codec_port_types()});
  return true;
}();

}  // namespace
}  // namespace affordflow::dds
