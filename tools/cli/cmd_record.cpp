// `affordflow record -o FILE.mcap [TOPIC...]`: records DDS topics into an MCAP file (ros2
// profile). Every sample is taken from a reliable keep-all reader when the publishers are
// reliable, re-serialised as the CDR it arrived as, and written with log_time = reception time
// (ns since the epoch) and publish_time = the writer's source timestamp.
#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <map>
#include <thread>

#include "affordflow/dds/codecs.h"
#include "affordflow/dds/participant.h"
#include "affordflow/dds/topic_names.h"
#include "affordflow/engine/stop_signal.h"
#include "affordflow/mcap/ros2.h"
#include "affordflow/mcap/writer.h"
#include "cli/commands.h"
#include "provenance.h"

namespace affordflow::cli {

namespace {

namespace ad = affordflow::dds;
namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

struct Recorded {
  std::string ros_topic;
  std::unique_ptr<ad::TopicCodec> codec;
  fdds::DataReader* reader = nullptr;
  std::shared_ptr<void> sample;
  uint16_t channel = 0;
  uint64_t count = 0;
  uint32_t sequence = 0;
};

uint64_t now_ns() {
  return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count());
}

}  // namespace

void add_record_command(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("record", "record DDS topics into an MCAP file");
  struct Opts {
    std::string out;
    std::vector<std::string> topics;
    int domain = -1;
    std::string profile, compression = "zstd";
    double duration = 0, wait = 5;
    uint64_t count = 0;
    int64_t chunk_kib = 4096;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("-o,--output", o->out, "MCAP file to write")->required();
  cmd->add_option("topics", o->topics,
                  "ROS 2 topic names (/x or rt/x); none: every topic with a known type seen "
                  "within --wait");
  cmd->add_option("--domain", o->domain, "DDS domain id (default: AFFORDFLOW_DDS_DOMAIN or 0)")
      ->check(CLI::Range(-1, 232));
  cmd->add_option("--dds-profile", o->profile, "local (default), network, secure, or an XML file");
  cmd->add_option("--duration", o->duration, "stop after this many seconds (0: until SIGINT)");
  cmd->add_option("--count", o->count, "stop after this many messages in total (0: no limit)");
  cmd->add_option("--wait", o->wait, "seconds to wait for the publishers of the topics")
      ->check(CLI::Range(0.0, 3600.0));
  cmd->add_option("--compression", o->compression, "zstd, lz4 or none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}));
  cmd->add_option("--chunk-kib", o->chunk_kib, "uncompressed chunk size, KiB")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 20));
  cmd->callback([=]() {
    install_stop_signals();
    Status s;
    auto participant = ad::Participant::create({o->domain, o->profile}, &s);
    if (!participant) {
      std::cerr << "error: " << s.message() << "\n";
      *exit_code = 1;
      return;
    }
    // Discovery: wait until every named topic has a publisher (or, with none named, --wait s).
    std::vector<std::string> wanted;
    for (const auto& t : o->topics) wanted.push_back(ad::dds_topic_from_user(t));
    std::map<std::string, std::vector<ad::RemoteEndpoint>> writers;
    const auto until = Clock::now() + std::chrono::duration<double>(o->wait);
    while (stop_signals() == 0) {
      writers.clear();
      for (const auto& e : participant->remote_endpoints())
        if (e.writer) writers[e.topic].push_back(e);
      bool all = !wanted.empty();
      for (const auto& w : wanted) all = all && writers.count(w);
      if (all || Clock::now() >= until) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (wanted.empty())
      for (const auto& [topic, ws] : writers)
        if (ad::make_codec_for_dds_type(ws.front().type)) wanted.push_back(topic);
    if (wanted.empty()) {
      std::cerr << "error: no topic with a known type has a publisher on domain "
                << participant->domain() << " (waited " << o->wait << " s)\n";
      *exit_code = 1;
      return;
    }
    mcap::Writer writer;
    mcap::WriterOptions wo;
    wo.compression = o->compression == "none" ? "" : o->compression;
    wo.chunk_size = static_cast<uint64_t>(o->chunk_kib) << 10;
    if (mcap::Result r = writer.open(o->out, wo); !r.ok()) {
      std::cerr << "error: " << r.message() << "\n";
      *exit_code = 1;
      return;
    }
    std::string topic_list;
    for (const auto& t : wanted)
      topic_list += (topic_list.empty() ? "" : " ") + ad::to_ros_topic(t);
    mcap::Result wr =
        mcap_nodes::write_provenance(writer, "",
                                     {{"recorder", "affordflow record"},
                                      {"topics", topic_list},
                                      {"dds_domain", std::to_string(participant->domain())},
                                      {"dds_profile", participant->profile()}});
    std::vector<std::unique_ptr<Recorded>> recs;
    for (const std::string& dds_topic : wanted) {
      auto it = writers.find(dds_topic);
      if (it == writers.end()) {
        std::cerr << "error: no publisher of " << ad::to_ros_topic(dds_topic) << " on domain "
                  << participant->domain() << " within " << o->wait << " s\n";
        writer.close();
        *exit_code = 1;
        return;
      }
      auto rec = std::make_unique<Recorded>();
      rec->ros_topic = ad::to_ros_topic(dds_topic);
      rec->codec = ad::make_codec_for_dds_type(it->second.front().type);
      if (!rec->codec) {
        std::cerr << "error: " << rec->ros_topic << " carries " << it->second.front().type
                  << ", which affordflow cannot record\n";
        writer.close();
        *exit_code = 1;
        return;
      }
      bool reliable = true, transient = true;
      for (const auto& w : it->second) {
        reliable = reliable && w.reliable;
        transient = transient && w.transient_local;
      }
      fdds::Topic* topic = participant->topic(dds_topic, *rec->codec, &s);
      if (!topic) {
        std::cerr << "error: " << s.message() << "\n";
        writer.close();
        *exit_code = 1;
        return;
      }
      fdds::DataReaderQos qos = participant->subscriber()->get_default_datareader_qos();
      qos.reliability().kind =
          reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
      qos.durability().kind =
          transient ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
      qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;  // nothing is overwritten unread
      qos.resource_limits().max_samples = 5000;
      qos.resource_limits().max_samples_per_instance = 5000;
      rec->reader = participant->subscriber()->create_datareader(topic, qos);
      if (!rec->reader) {
        std::cerr << "error: cannot create a reader on " << dds_topic << "\n";
        writer.close();
        *exit_code = 1;
        return;
      }
      rec->sample = rec->codec->new_sample();
      const std::string& ros_type = rec->codec->ros_type();
      const uint16_t schema = writer.add_schema(ros_type, mcap::ros2::kSchemaEncoding,
                                                mcap::ros2::schema_text(ros_type));
      mcap::ros2::Qos offered;
      offered.history = 3;  // unknown: discovery does not tell a remote writer's history
      offered.depth = 0;
      offered.reliability = reliable ? 1 : 2;
      offered.durability = transient ? 1 : 2;
      rec->channel =
          writer.add_channel(schema, rec->ros_topic, mcap::ros2::kMessageEncoding,
                             {{mcap::ros2::kQosKey, mcap::ros2::offered_qos_yaml(offered)}});
      recs.push_back(std::move(rec));
    }
    std::cerr << "recording " << topic_list << " to " << o->out << " (Ctrl-C to stop)\n";
    const auto start = Clock::now();
    uint64_t total = 0;
    std::vector<uint8_t> bytes;
    while (wr.ok() && stop_signals() == 0) {
      if (o->duration > 0 && Clock::now() - start >= std::chrono::duration<double>(o->duration))
        break;
      if (o->count > 0 && total >= o->count) break;
      bool any = false;
      for (auto& rec : recs) {
        fdds::SampleInfo info;
        while (wr.ok() && (o->count == 0 || total < o->count) &&
               rec->reader->take_next_sample(rec->sample.get(), &info) ==
                   eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
          if (!info.valid_data) continue;
          any = true;
          const uint64_t log_time = now_ns();
          if (!rec->codec->sample_to_cdr(rec->sample.get(), bytes).ok()) continue;
          const auto& st = info.source_timestamp;
          const uint64_t publish =
              st.seconds() < 0 ? log_time
                               : static_cast<uint64_t>(st.seconds()) * 1000000000ull + st.nanosec();
          wr = writer.write(rec->channel, rec->sequence++, log_time, publish, bytes.data(),
                            bytes.size());
          if (wr.ok()) {
            ++rec->count;
            ++total;
          }
        }
      }
      if (!any)
        recs.front()->reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 5'000'000));
    }
    for (auto& rec : recs) participant->subscriber()->delete_datareader(rec->reader);
    mcap::Result cr = writer.close();
    if (wr.ok()) wr = cr;
    for (const auto& rec : recs) std::cout << rec->ros_topic << ": " << rec->count << " messages\n";
    if (!wr.ok()) {
      std::cerr << "error: " << wr.message() << "\n";
      *exit_code = 1;
      return;
    }
    std::cout << o->out << ": " << total << " messages\n";
    *exit_code = 0;
  });
}

}  // namespace affordflow::cli
