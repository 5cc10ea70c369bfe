// What the simulator service's server, supervisor and client share: the topics' type support
// (GuardedPubSubType: undecodable samples dropped and counted), their QoS, request checks and the
// stop signal (internal).
#pragma once

#include <unistd.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <sys/wait.h>
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <thread>
#include <vector>

#include "affordflow/dds/participant.h"
#include "affordflow/dds/type_support.h"
#include "affordflow/engine/stop_signal.h"
#include "affordflow/sim/table_actions.h"
#include "affordflow/sim_service/topics.h"
#include "affordflow_msgsPubSubTypes.h"

namespace affordflow::sim_service::detail {

using namespace affordflow::dds;  // Participant, FailureCounter, fdds, resolve_domain ...
namespace msg = affordflow_msgs::msg;

using Clock = std::chrono::steady_clock;

constexpr int32_t kDepth = 1024;  // history of the request and result topics
/// A request unanswered this long by a server that still sends heartbeats is sent again (a
/// backstop: requests are reliable, and a window's worth of actions takes well under a second).
constexpr std::chrono::seconds kRequestTimeout{15};

template <class PubSub>
std::string type_name() {
  PubSub probe;
  return probe.getName();
}

template <class PubSub>
fdds::Topic* service_topic(Participant& p, const char* name, Status* status) {
  fdds::Topic* t = p.topic(
      name, type_name<PubSub>(),
      [](FailureCounter c) {
        return fdds::TypeSupport(new GuardedPubSubType<PubSub>(std::move(c)));
      },
      status);
  if (t) p.expect(name, type_name<PubSub>());
  return t;
}

/// The service's three topics (requests, results, server status) on one participant, with their
/// guarded types; false (and `status` set) when one cannot be made.
struct ServiceTopics {
  fdds::Topic* requests = nullptr;
  fdds::Topic* results = nullptr;
  fdds::Topic* status = nullptr;
};
inline bool make_service_topics(Participant& p, ServiceTopics* t, Status* status) {
  t->requests = service_topic<msg::ActionRequestPubSubType>(p, kSimRequestTopic, status);
  if (t->requests)
    t->results = service_topic<msg::ActionResultPubSubType>(p, kSimResultTopic, status);
  if (t->results)
    t->status = service_topic<msg::SimServerStatusPubSubType>(p, kSimStatusTopic, status);
  return t->status != nullptr;
}

// A lost sample is sent again when the writer's next heartbeat brings the reader's NACK. Fast
// DDS's default period of 3 s stalled every request and result that a lossy network dropped, and
// heartbeats repaired that late made live servers look silent (20 % of packets dropped: 880 of
// 1200 drags done in 8 minutes); 50 ms repairs them within a round trip or two.
inline void repair_soon(fdds::DataWriterQos& q) {
  q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 50'000'000);
}
inline void repair_soon(fdds::DataReaderQos&) {}

template <class Qos>
void work_qos(Qos& q) {
  repair_soon(q);
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  // Transient-local: an endpoint matched a moment after a sample was written still gets it
  // (a client may hear a server's heartbeat before its request writer matched the server).
  q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = kDepth;
  q.resource_limits().max_instances = 1;
  q.resource_limits().max_samples = kDepth;
  q.resource_limits().max_samples_per_instance = kDepth;
}

template <class Qos>
void status_qos(Qos& q) {
  repair_soon(q);
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 16;
}

inline std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0 || !buf[0]) return "host";
  return buf;
}

inline std::string default_server_name() {
  return host_name() + ":" + std::to_string(::getpid());
}

/// Empty when the request can be executed, else why not.
inline std::string check_request(const msg::ActionRequest& r) {
  if (r.action() != "drag" && r.action() != "pull" && r.action() != "table_drag")
    return "action '" + r.action() + "' is not drag, pull or table_drag";
  if (r.action() == "table_drag") {
    const size_t n = r.scene().size() / sim::kTableObjectValues;
    if (r.scene().size() % sim::kTableObjectValues != 0 || n == 0 || n > 1000)
      return "table_drag: the scene must hold 1 .. 1000 objects of 17 values";
    if (r.target() >= n) return "table_drag: target beyond the scene's objects";
    if (!std::isfinite(r.start_x_m()) || !std::isfinite(r.start_y_m()) ||
        std::abs(r.start_x_m()) > 10 || std::abs(r.start_y_m()) > 10)
      return "table_drag: the tooltip's start is not finite or more than 10 m away";
    if (!(r.length_m() > 0 && r.length_m() < 1)) return "table_drag: length outside (0, 1) m";
  }
  if (!std::isfinite(r.phi_deg()) || std::abs(r.phi_deg()) > 180)
    return "phi_deg outside -180..180";
  if (!std::isfinite(r.delta_cm()) || std::abs(r.delta_cm()) > 10)
    return "delta_cm outside -10..10";
  if (!std::isfinite(r.tilt_deg()) || std::abs(r.tilt_deg()) > 90)
    return "tilt_deg outside -90..90";
  if (r.aim() &&
      (!std::isfinite(r.aim_x_m()) || !std::isfinite(r.aim_y_m()) || !std::isfinite(r.aim_z_m()) ||
       std::abs(r.aim_x_m()) > 1 || std::abs(r.aim_y_m()) > 1 || std::abs(r.aim_z_m()) > 1))
    return "aim tooltip not finite or more than 1 m from the hand";
  if (!std::isfinite(r.param()) || std::abs(r.param()) > 1e6) return "param is not finite";
  if (r.action() == "pull" && std::abs(r.param()) > 20) return "pull alpha_cm outside -20..20";
  return "";
}

template <class Entity>
void delete_reader(Participant& p, Entity*& r) {
  if (!r) return;
  r->set_listener(nullptr);
  p.subscriber()->delete_datareader(r);
  r = nullptr;
}

template <class Entity>
void delete_writer(Participant& p, Entity*& w) {
  if (!w) return;
  p.publisher()->delete_datawriter(w);
  w = nullptr;
}

/// SIGINT/SIGTERM (the process-wide counter) or `stop` ask the server loop to end.
inline void install_stop_handlers() {
  install_stop_signals();
}

inline bool stop_asked(const std::atomic<bool>* stop) {
  return stop_signals() > 0 || (stop && stop->load());
}

}  // namespace affordflow::sim_service::detail
