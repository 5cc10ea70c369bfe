// `affordflow topics list|echo|hz`: the DDS topics of a domain, decoded messages, rates.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <algorithm>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "affordflow/dds/codecs.h"
#include "affordflow/dds/participant.h"
#include "affordflow/dds/topic_names.h"
#include "affordflow/engine/stop_signal.h"
#include "cli/commands.h"

namespace affordflow::cli {

namespace {

namespace ad = affordflow::dds;
namespace fdds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

struct CommonOptions {
  int domain = -1;
  std::string profile;
};

void add_common(CLI::App* cmd, CommonOptions* o) {
  cmd->add_option("--domain", o->domain, "DDS domain id (default: AFFORDFLOW_DDS_DOMAIN or 0)")
      ->check(CLI::Range(-1, 232));
  cmd->add_option("--dds-profile", o->profile,
                  "local (default: this machine only), network, secure (network with DDS "
                  "Security), or a Fast DDS XML profiles file");
}

std::shared_ptr<ad::Participant> open_participant(const CommonOptions& o) {
  Status s;
  auto p = ad::Participant::create({o.domain, o.profile}, &s);
  if (!p) std::cerr << "error: " << s.message() << "\n";
  return p;
}

struct TopicSummary {
  std::set<std::string> types;
  int publishers = 0, subscribers = 0;
};

std::map<std::string, TopicSummary> summarize(const std::vector<ad::RemoteEndpoint>& endpoints) {
  std::map<std::string, TopicSummary> topics;
  for (const auto& e : endpoints) {
    auto& t = topics[e.topic];
    t.types.insert(e.type);
    (e.writer ? t.publishers : t.subscribers) += 1;
  }
  return topics;
}

/// Waits until a publisher of the topic is discovered; returns its endpoints (empty on timeout).
std::vector<ad::RemoteEndpoint> wait_for_publisher(const ad::Participant& p,
                                                   const std::string& dds_topic, double timeout_s) {
  const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    std::vector<ad::RemoteEndpoint> writers;
    for (const auto& e : p.remote_endpoints())
      if (e.writer && e.topic == dds_topic) writers.push_back(e);
    if (!writers.empty()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let the others show up too
      writers.clear();
      for (const auto& e : p.remote_endpoints())
        if (e.writer && e.topic == dds_topic) writers.push_back(e);
      return writers;
    }
    if (stop_signals() > 0 || Clock::now() >= until) return {};
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

/// A reader for a discovered topic, its QoS chosen to match every publisher seen.
struct Reading {
  std::unique_ptr<ad::TopicCodec> codec;
  fdds::DataReader* reader = nullptr;
  std::shared_ptr<void> sample;
};

bool open_reader(ad::Participant& p, const std::string& user_topic, double timeout_s, Reading* r,
                 int* exit_code) {
  const std::string dds_topic = ad::dds_topic_from_user(user_topic);
  auto writers = wait_for_publisher(p, dds_topic, timeout_s);
  if (writers.empty()) {
    std::cerr << "error: no publisher of " << ad::to_ros_topic(dds_topic) << " (" << dds_topic
              << ") on domain " << p.domain() << " within " << timeout_s << " s\n";
    *exit_code = 1;
    return false;
  }
  const std::string type = writers.front().type;
  r->codec = ad::make_codec_for_dds_type(type);
  if (!r->codec) {
    std::cerr << "error: " << ad::to_ros_topic(dds_topic) << " carries " << type
              << ", which affordflow cannot decode\n";
    *exit_code = 1;
    return false;
  }
  bool all_reliable = true, all_transient = true;
  for (const auto& w : writers) {
    all_reliable = all_reliable && w.reliable;
    all_transient = all_transient && w.transient_local;
  }
  Status s;
  fdds::Topic* topic = p.topic(dds_topic, *r->codec, &s);
  if (!topic) {
    std::cerr << "error: " << s.message() << "\n";
    *exit_code = 1;
    return false;
  }
  fdds::DataReaderQos qos = p.subscriber()->get_default_datareader_qos();
  qos.reliability().kind =
      all_reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind =
      all_transient ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 100;
  r->reader = p.subscriber()->create_datareader(topic, qos);
  if (!r->reader) {
    std::cerr << "error: cannot create a reader on " << dds_topic << "\n";
    *exit_code = 1;
    return false;
  }
  r->sample = r->codec->new_sample();
  return true;
}

void print_text(const nlohmann::json& j) {
  std::cout << "---\n";
  for (auto it = j.begin(); it != j.end(); ++it) {
    std::cout << it.key() << ": ";
    if (it.key() == "fields" && it->is_array()) {
      std::string names;
      for (const auto& f : *it) names += (names.empty() ? "" : " ") + f["name"].get<std::string>();
      std::cout << names << "\n";
    } else if (it->is_string()) {
      std::cout << it->get<std::string>() << "\n";
    } else if (it.key() == "stamp") {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%d.%09u", (*it)["sec"].get<int>(),
                    (*it)["nanosec"].get<unsigned>());
      std::cout << buf << "\n";
    } else {
      std::cout << it->dump() << "\n";
    }
  }
  std::cout << std::flush;
}

}  // namespace

void add_topics_command(CLI::App& app, int* exit_code) {
  auto* topics = app.add_subcommand("topics", "DDS topics: list, echo, hz");
  topics->require_subcommand(1);

  // list
  {
    auto* cmd = topics->add_subcommand(
        "list", "topics seen on the domain: name, type, publishers, subscribers");
    auto o = std::make_shared<CommonOptions>();
    auto json = std::make_shared<bool>(false);
    auto wait = std::make_shared<double>(1.0);
    add_common(cmd, o.get());
    cmd->add_flag("--json", *json, "JSON array of {name, dds_name, type, publishers, subscribers}");
    cmd->add_option("--wait", *wait, "seconds of discovery before listing")
        ->check(CLI::Range(0.0, 60.0));
    cmd->callback([=]() {
      auto p = open_participant(*o);
      if (!p) {
        *exit_code = 1;
        return;
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(*wait));
      auto topics_seen = summarize(p->remote_endpoints());
      if (*json) {
        nlohmann::json out = nlohmann::json::array();
        for (const auto& [name, t] : topics_seen) {
          std::string types;
          for (const auto& ty : t.types) types += (types.empty() ? "" : "|") + ty;
          out.push_back({{"name", ad::to_ros_topic(name)},
                         {"dds_name", name},
                         {"type", types},
                         {"publishers", t.publishers},
                         {"subscribers", t.subscribers}});
        }
        std::cout << out.dump(2) << "\n";
      } else {
        std::printf("%-40s %-45s %4s %4s\n", "TOPIC", "TYPE", "PUB", "SUB");
        for (const auto& [name, t] : topics_seen) {
          std::string types;
          for (const auto& ty : t.types) types += (types.empty() ? "" : "|") + ty;
          std::printf("%-40s %-45s %4d %4d\n", ad::to_ros_topic(name).c_str(), types.c_str(),
                      t.publishers, t.subscribers);
        }
        if (topics_seen.empty())
          std::fprintf(stderr, "(no topics on domain %d after %.1f s)\n", p->domain(), *wait);
      }
      *exit_code = 0;
    });
  }

  // echo
  {
    auto* cmd = topics->add_subcommand("echo", "print the messages of a topic (clouds summarised)");
    auto o = std::make_shared<CommonOptions>();
    auto topic = std::make_shared<std::string>();
    auto count = std::make_shared<int>(0);
    auto json = std::make_shared<bool>(false);
    auto timeout = std::make_shared<double>(10.0);
    auto points = std::make_shared<int>(3);
    add_common(cmd, o.get());
    cmd->add_option("topic", *topic, "topic: /affordflow/tool_cloud (or its DDS name rt/...)")
        ->required();
    cmd->add_option("--count", *count, "stop after N messages (default: until Ctrl-C)")
        ->check(CLI::Range(0, 1 << 30));
    cmd->add_flag("--json", *json, "one JSON object per message and line");
    cmd->add_option("--timeout", *timeout,
                    "give up when no publisher appears / no message comes for this long (s)")
        ->check(CLI::Range(0.1, 86400.0));
    cmd->add_option("--points", *points, "points (or values) shown per message")
        ->check(CLI::Range(0, 1000));
    cmd->callback([=]() {
      install_stop_signals();
      auto p = open_participant(*o);
      if (!p) {
        *exit_code = 1;
        return;
      }
      Reading r;
      if (!open_reader(*p, *topic, *timeout, &r, exit_code)) return;
      int received = 0;
      auto last = Clock::now();
      fdds::SampleInfo info;
      while (stop_signals() == 0 && (*count == 0 || received < *count)) {
        if (r.reader->take_next_sample(r.sample.get(), &info) == ReturnCode_t::RETCODE_OK) {
          if (!info.valid_data) continue;
          ++received;
          last = Clock::now();
          nlohmann::json j = r.codec->describe(r.sample.get(), static_cast<size_t>(*points));
          if (*json)
            std::cout << j.dump() << "\n" << std::flush;
          else
            print_text(j);
          continue;
        }
        if (Clock::now() - last > std::chrono::duration<double>(*timeout)) break;
        r.reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 100'000'000));
      }
      const uint64_t bad = p->undecodable(r.codec->dds_type());
      if (bad > 0) std::cerr << "warning: " << bad << " undecodable message(s) dropped\n";
      p->subscriber()->delete_datareader(r.reader);
      *exit_code = (*count == 0 || received >= *count || stop_signals() > 0) ? 0 : 1;
      if (*exit_code != 0)
        std::cerr << "error: " << received << " of " << *count
                  << " message(s) within the timeout\n";
    });
  }

  // hz
  {
    auto* cmd = topics->add_subcommand("hz", "message rate of a topic, printed every second");
    auto o = std::make_shared<CommonOptions>();
    auto topic = std::make_shared<std::string>();
    auto window = std::make_shared<int>(100);
    auto duration = std::make_shared<double>(0.0);
    auto timeout = std::make_shared<double>(10.0);
    add_common(cmd, o.get());
    cmd->add_option("topic", *topic, "topic: /affordflow/tool_cloud (or rt/...)")->required();
    cmd->add_option("--window", *window, "messages in the rate window")
        ->check(CLI::Range(2, 100000));
    cmd->add_option("--duration", *duration, "stop after this many seconds (default: Ctrl-C)")
        ->check(CLI::Range(0.0, 86400.0));
    cmd->add_option("--timeout", *timeout, "give up when no publisher appears within this long (s)")
        ->check(CLI::Range(0.1, 86400.0));
    cmd->callback([=]() {
      install_stop_signals();
      auto p = open_participant(*o);
      if (!p) {
        *exit_code = 1;
        return;
      }
      Reading r;
      if (!open_reader(*p, *topic, *timeout, &r, exit_code)) return;
      std::vector<double> arrivals;  // seconds since start
      const auto start = Clock::now();
      auto next_print = start + std::chrono::seconds(1);
      uint64_t total = 0;
      fdds::SampleInfo info;
      while (stop_signals() == 0) {
        const auto now = Clock::now();
        if (*duration > 0 && now - start > std::chrono::duration<double>(*duration)) break;
        while (r.reader->take_next_sample(r.sample.get(), &info) == ReturnCode_t::RETCODE_OK) {
          if (!info.valid_data) continue;
          ++total;
          arrivals.push_back(std::chrono::duration<double>(Clock::now() - start).count());
          if (arrivals.size() > static_cast<size_t>(*window) + 1) arrivals.erase(arrivals.begin());
        }
        if (now >= next_print) {
          next_print += std::chrono::seconds(1);
          if (arrivals.size() < 2) {
            std::printf("no new messages (%llu in all)\n", static_cast<unsigned long long>(total));
          } else {
            double mn = 1e300, mx = 0, sum = 0, sq = 0;
            for (size_t i = 1; i < arrivals.size(); ++i) {
              const double d = arrivals[i] - arrivals[i - 1];
              mn = std::min(mn, d);
              mx = std::max(mx, d);
              sum += d;
              sq += d * d;
            }
            const double n = static_cast<double>(arrivals.size() - 1);
            const double mean = sum / n;
            std::printf(
                "average rate: %.3f Hz\n  min: %.4fs max: %.4fs std dev: %.5fs window: %zu\n",
                1.0 / mean, mn, mx, std::sqrt(std::max(0.0, sq / n - mean * mean)),
                arrivals.size());
          }
          std::fflush(stdout);
        }
        r.reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 50'000'000));
      }
      p->subscriber()->delete_datareader(r.reader);
      *exit_code = 0;
    });
  }
}

}  // namespace affordflow::cli
