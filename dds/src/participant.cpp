#include "affordflow/dds/participant.h"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <spdlog/spdlog.h>
#include <unistd.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <charconv>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "affordflow/dds/shm_cleanup.h"
#include "affordflow/dds/topic_names.h"

namespace affordflow::dds {

namespace {

std::string guid_text(const eprosima::fastrtps::rtps::GUID_t& guid) {
  std::ostringstream s;
  s << guid;
  return s.str();
}

std::string prefix_text(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) {
  std::ostringstream s;
  s << prefix;
  return s.str();
}

/// The participant profile to use from an XML file: NAME in "file.xml#NAME", else the one marked
/// is_default_profile="true", else the first.
Status xml_profile_name(const std::string& spec, std::string* file, std::string* name) {
  const auto hash = spec.find('#');
  *file = spec.substr(0, hash);
  if (hash != std::string::npos) {
    *name = spec.substr(hash + 1);
    return Status::Ok();
  }
  std::ifstream in(*file);
  if (!in) return Status::Error("cannot read DDS profile file '" + *file + "'");
  std::stringstream text;
  text << in.rdbuf();
  const std::string xml = text.str();
  std::smatch m;
  static const std::regex kDefault(
      R"re(<participant[^>]*profile_name="([^"]+)"[^>]*is_default_profile="true")re");
  static const std::regex kDefault2(
      R"re(<participant[^>]*is_default_profile="true"[^>]*profile_name="([^"]+)")re");
  static const std::regex kFirst(R"re(<participant[^>]*profile_name="([^"]+)")re");
  if (std::regex_search(xml, m, kDefault) || std::regex_search(xml, m, kDefault2) ||
      std::regex_search(xml, m, kFirst)) {
    *name = m[1];
    return Status::Ok();
  }
  return Status::Error("DDS profile file '" + *file + "' has no <participant profile_name=...>");
}

// The `secure` profile's files: AFFORDFLOW_DDS_SECURITY_DIR as tools/dds_security/make_lab_pki.sh
// writes it, and this participant's identity AFFORDFLOW_DDS_IDENTITY (NAME_cert.pem, NAME_key.pem).
Status add_security(fdds::DomainParticipantQos* qos) {
  namespace fs = std::filesystem;
  const char* dir_env = std::getenv("AFFORDFLOW_DDS_SECURITY_DIR");
  const char* who_env = std::getenv("AFFORDFLOW_DDS_IDENTITY");
  if (!dir_env || !*dir_env)
    return Status::Error(
        "DDS profile 'secure' needs AFFORDFLOW_DDS_SECURITY_DIR (a directory made by "
        "tools/dds_security/make_lab_pki.sh)");
  if (!who_env || !*who_env)
    return Status::Error(
        "DDS profile 'secure' needs AFFORDFLOW_DDS_IDENTITY (the participant's identity: NAME "
        "of NAME_cert.pem and NAME_key.pem in " +
        std::string(dir_env) + ")");
  std::error_code ec;
  const fs::path dir = fs::absolute(dir_env, ec);
  const std::string who = who_env;
  const std::vector<std::pair<const char*, std::string>> files = {
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", "identity_ca_cert.pem"},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", who + "_cert.pem"},
      {"dds.sec.auth.builtin.PKI-DH.private_key", who + "_key.pem"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", "permissions_ca_cert.pem"},
      {"dds.sec.access.builtin.Access-Permissions.governance", "governance.p7s"},
      {"dds.sec.access.builtin.Access-Permissions.permissions", "permissions.p7s"}};
  auto& props = qos->properties().properties();
  props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  for (const auto& [property, name] : files) {
    const fs::path file = dir / name;
    if (!fs::is_regular_file(file, ec))
      return Status::Error("DDS profile 'secure': " + file.string() + " is missing (identity '" +
                           who + "', AFFORDFLOW_DDS_SECURITY_DIR=" + dir_env + ")");
    // Fast DDS takes file:// URIs; an absolute path makes file:///...
    props.emplace_back(property, "file://" + file.string());
  }
  return Status::Ok();
}

}  // namespace

Status resolve_domain(int requested, int* domain) {
  int d = requested;
  if (d < 0) {
    d = 0;
    if (const char* env = std::getenv("AFFORDFLOW_DDS_DOMAIN"); env && *env) {
      const char* end = env + std::char_traits<char>::length(env);
      auto r = std::from_chars(env, end, d);
      if (r.ec != std::errc() || r.ptr != end)
        return Status::Error(std::string("AFFORDFLOW_DDS_DOMAIN='") + env + "' is not a number");
    }
  }
  if (d < 0 || d > 232)
    return Status::Error("DDS domain id " + std::to_string(d) + " is outside 0..232");
  *domain = d;
  return Status::Ok();
}

std::string resolve_profile(const std::string& requested) {
  if (!requested.empty()) return requested;
  if (const char* env = std::getenv("AFFORDFLOW_DDS_PROFILE"); env && *env) return env;
  return "local";
}

fdds::DomainParticipantQos local_only_qos() {
  using namespace eprosima::fastdds::rtps;
  fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
  qos.name("affordflow/" + std::to_string(::getpid()));
  qos.transport().use_builtin_transports = false;
  qos.transport().user_transports.clear();
  auto shm = std::make_shared<SharedMemTransportDescriptor>();
  // Room for an edge's history of 5k-point clouds (32 x 120 kB) or a few VGA depth frames: with
  // 2 MB, writers ran out of shared memory under bursts and throughput halved.
  shm->segment_size(8 * 1024 * 1024);
  qos.transport().user_transports.push_back(shm);
  auto udp = std::make_shared<UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back("127.0.0.1");
  qos.transport().user_transports.push_back(udp);
  // Processes of one run start within a second or two of each other: after its 5 initial
  // announcements (0.5 s) a participant announces itself every 3 s by default, so one that
  // started a little later waited up to 3 s to be matched. Announcing every 0.5 s costs a
  // packet per second per participant on loopback.
  qos.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod =
      eprosima::fastrtps::Duration_t(0, 500'000'000);
  // A participant silent for 5 s (10 announcements) is gone: a killed peer is noticed in 5 s,
  // not the default 20.
  qos.wire_protocol().builtin.discovery_config.leaseDuration = eprosima::fastrtps::Duration_t(5, 0);
  return qos;
}

Status participant_qos(const std::string& profile, fdds::DomainParticipantQos* qos) {
  if (profile == "local") {
    *qos = local_only_qos();
    return Status::Ok();
  }
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  if (profile == "network") {
    *qos = fdds::PARTICIPANT_QOS_DEFAULT;
    qos->name("affordflow/" + std::to_string(::getpid()));
    return Status::Ok();
  }
  if (profile == "secure") {
    *qos = fdds::PARTICIPANT_QOS_DEFAULT;
    qos->name("affordflow/" + std::to_string(::getpid()));
    return add_security(qos);
  }
  std::string file, name;
  Status s = xml_profile_name(profile, &file, &name);
  if (!s.ok()) return s;
  if (factory->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK)
    return Status::Error("DDS profile '" + profile +
                         "': not 'local', 'network' or a loadable Fast DDS XML profiles file");
  if (factory->get_participant_qos_from_profile(name, *qos) != ReturnCode_t::RETCODE_OK)
    return Status::Error("DDS profile file '" + file + "' has no participant profile '" + name +
                         "'");
  return Status::Ok();
}

class Participant::Listener : public fdds::DomainParticipantListener {
 public:
  explicit Listener(Participant* owner) : owner_(owner) {}
  void on_publisher_discovery(fdds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::WriterDiscoveryInfo;
    RemoteEndpoint e;
    e.topic = info.info.topicName().to_string();
    e.type = info.info.typeName().to_string();
    e.writer = true;
    e.reliable = info.info.m_qos.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS;
    e.transient_local = info.info.m_qos.m_durability.kind != fdds::VOLATILE_DURABILITY_QOS;
    e.guid = guid_text(info.info.guid());
    owner_->on_endpoint(std::move(e), info.status == S::REMOVED_WRITER);
  }
  void on_subscriber_discovery(fdds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::ReaderDiscoveryInfo;
    RemoteEndpoint e;
    e.topic = info.info.topicName().to_string();
    e.type = info.info.typeName().to_string();
    e.writer = false;
    e.reliable = info.info.m_qos.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS;
    e.transient_local = info.info.m_qos.m_durability.kind != fdds::VOLATILE_DURABILITY_QOS;
    e.guid = guid_text(info.info.guid());
    owner_->on_endpoint(std::move(e), info.status == S::REMOVED_READER);
  }
  void on_participant_discovery(
      fdds::DomainParticipant*,
      eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    const bool gone =
        info.status == S::REMOVED_PARTICIPANT || info.status == S::DROPPED_PARTICIPANT;
    owner_->on_participant(prefix_text(info.info.m_guid.guidPrefix), gone);
  }

 private:
  Participant* owner_;
};

std::shared_ptr<Participant> Participant::create(const ParticipantOptions& options,
                                                 Status* status) {
  *status = Status::Ok();
  int domain = 0;
  Status s = resolve_domain(options.domain, &domain);
  if (!s.ok()) {
    *status = s;
    return nullptr;
  }
  const std::string profile = resolve_profile(options.profile);
  fdds::DomainParticipantQos qos;
  s = participant_qos(profile, &qos);
  if (!s.ok()) {
    *status = s;
    return nullptr;
  }
  // Every profile may use shared memory: files that killed processes left would pile up.
  clean_dead_shm_files_once();
  std::shared_ptr<Participant> p(new Participant());
  p->domain_ = domain;
  p->profile_ = profile;
  p->listener_ = std::make_unique<Listener>(p.get());
  p->participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
      static_cast<fdds::DomainId_t>(domain), qos, p->listener_.get(), fdds::StatusMask::none());
  if (!p->participant_) {
    std::string why = "cannot create a DDS participant on domain " + std::to_string(domain) +
                      " with profile '" + profile + "'";
    if (profile == "secure")
      why +=
          ": Fast DDS refused its security setup (a certificate not signed by the identity "
          "CA, a key that is not the certificate's, a document not signed by the permissions "
          "CA, or no grant for the identity's subject in permissions.p7s; its log above says "
          "which)";
    *status = Status::Error(why);
    return nullptr;
  }
  p->publisher_ = p->participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  p->subscriber_ = p->participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!p->publisher_ || !p->subscriber_) {
    *status = Status::Error("cannot create a DDS publisher/subscriber");
    return nullptr;
  }
  spdlog::debug("dds: participant on domain {} (profile {})", domain, profile);
  return p;
}

std::shared_ptr<Participant> Participant::shared(const ParticipantOptions& options,
                                                 Status* status) {
  static std::mutex mutex;
  static std::map<std::pair<int, std::string>, std::weak_ptr<Participant>> cache;
  int domain = 0;
  Status s = resolve_domain(options.domain, &domain);
  if (!s.ok()) {
    *status = s;
    return nullptr;
  }
  const auto key = std::make_pair(domain, resolve_profile(options.profile));
  std::lock_guard<std::mutex> lock(mutex);
  if (auto p = cache[key].lock()) {
    *status = Status::Ok();
    return p;
  }
  ParticipantOptions resolved{domain, key.second};
  auto p = create(resolved, status);
  if (p) cache[key] = p;
  return p;
}

Participant::~Participant() {
  if (participant_) {
    participant_->set_listener(nullptr);
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

fdds::Topic* Participant::topic(const std::string& dds_name, const TopicCodec& codec,
                                Status* status) {
  return topic(
      dds_name, codec.dds_type(),
      [&codec](FailureCounter counter) { return codec.make_type_support(std::move(counter)); },
      status);
}

fdds::Topic* Participant::topic(const std::string& dds_name, const std::string& dds_type,
                                const std::function<fdds::TypeSupport(FailureCounter)>& make,
                                Status* status) {
  std::lock_guard<std::mutex> lock(mutex_);
  *status = Status::Ok();
  if (auto it = topics_.find(dds_name); it != topics_.end()) {
    if (it->second->get_type_name() != dds_type) {
      *status = Status::Error("topic '" + dds_name + "' is used in this process with type " +
                              it->second->get_type_name() + ", not " + dds_type);
      return nullptr;
    }
    return it->second;
  }
  if (!failures_.count(dds_type)) {
    auto counter = std::make_shared<std::atomic<uint64_t>>(0);
    fdds::TypeSupport ts = make(counter);
    if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      *status = Status::Error("cannot register DDS type " + dds_type);
      return nullptr;
    }
    failures_[dds_type] = counter;
  }
  fdds::Topic* t = participant_->create_topic(dds_name, dds_type, fdds::TOPIC_QOS_DEFAULT);
  if (!t) {
    *status = Status::Error("cannot create DDS topic '" + dds_name + "'");
    return nullptr;
  }
  topics_[dds_name] = t;
  return t;
}

uint64_t Participant::undecodable(const std::string& dds_type) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = failures_.find(dds_type);
  return it == failures_.end() ? 0 : it->second->load();
}

void Participant::expect(const std::string& dds_topic, const std::string& dds_type) {
  std::vector<RemoteEndpoint> seen;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    expected_[dds_topic] = dds_type;
    for (const auto& [guid, e] : endpoints_) seen.push_back(e);
  }
  for (auto& e : seen) on_endpoint(e, false);  // endpoints discovered before this one existed
}

uint64_t Participant::type_mismatches(const std::string& dds_topic) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = mismatches_.find(dds_topic);
  return it == mismatches_.end() ? 0 : it->second;
}

void Participant::on_endpoint(RemoteEndpoint e, bool removed) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (removed) {
    endpoints_.erase(e.guid);
    return;
  }
  endpoints_.insert_or_assign(e.guid, e);
  auto it = expected_.find(e.topic);
  if (it == expected_.end() || it->second == e.type) return;
  if (!reported_.insert(e.guid).second) return;  // one report per remote endpoint
  ++mismatches_[e.topic];
  spdlog::error(
      "dds: type mismatch on topic '{}': a remote {} uses type {}, this graph uses {}; they will "
      "not communicate",
      to_ros_topic(e.topic), e.writer ? "publisher" : "subscriber", e.type, it->second);
}

void Participant::on_participant(const std::string& guid_prefix, bool removed) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (removed)
    participants_.erase(guid_prefix);
  else
    participants_[guid_prefix] = 1;
}

std::vector<RemoteEndpoint> Participant::remote_endpoints() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<RemoteEndpoint> out;
  for (const auto& [guid, e] : endpoints_) out.push_back(e);
  return out;
}

size_t Participant::remote_participants() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return participants_.size();
}

}  // namespace affordflow::dds
