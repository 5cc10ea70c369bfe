// Domain participants for affordflow's DDS endpoints.
//
// Profiles:
//   local    (default) shared memory + UDPv4 bound to 127.0.0.1 only, builtin transports off:
//            processes on this machine discover each other, nothing leaves it (no multicast on
//            any other interface).
//   network  Fast DDS's defaults (UDPv4 on every interface, multicast discovery, SHM): for
//            graphs split over machines.
//   secure   network with DDS Security (Fast DDS's PKI-DH authentication, permissions and
//            AES-GCM-GMAC encryption): the files of AFFORDFLOW_DDS_SECURITY_DIR (made by
//            tools/dds_security/make_lab_pki.sh) for identity AFFORDFLOW_DDS_IDENTITY.
//   FILE.xml a Fast DDS XML profiles file: its default participant profile is used (e.g. a
//            discovery-server client setup).
// The profile comes from the node's `profile` parameter, else AFFORDFLOW_DDS_PROFILE, else
// local. The domain id from the node's `domain` parameter (>= 0), else AFFORDFLOW_DDS_DOMAIN,
// else 0.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "affordflow/dds/codecs.h"
#include "affordflow/engine/status.h"

// Fast DDS's classes are only named here; code that calls them includes their headers.
namespace eprosima::fastdds::dds {
class DomainParticipant;
class DomainParticipantQos;
class Publisher;
class Subscriber;
class Topic;
class TypeSupport;
}  // namespace eprosima::fastdds::dds

namespace affordflow::dds {

namespace fdds = eprosima::fastdds::dds;

struct ParticipantOptions {
  int domain = -1;      ///< -1: AFFORDFLOW_DDS_DOMAIN, else 0
  std::string profile;  ///< "": AFFORDFLOW_DDS_PROFILE, else "local"
};

/// The effective domain id; an error for a bad AFFORDFLOW_DDS_DOMAIN or an id outside 0..232.
Status resolve_domain(int requested, int* domain);
std::string resolve_profile(const std::string& requested);
/// The local-only participant QoS.
fdds::DomainParticipantQos local_only_qos();
Status participant_qos(const std::string& profile, fdds::DomainParticipantQos* qos);

/// A remote reader or writer seen by discovery.
struct RemoteEndpoint {
  std::string topic;  ///< DDS name, e.g. rt/affordflow/tool_cloud
  std::string type;
  bool writer = false;
  bool reliable = false;
  bool transient_local = false;
  std::string guid;
};

class Participant {
 public:
  /// One participant per (domain, profile) in a process, shared by every endpoint node.
  static std::shared_ptr<Participant> shared(const ParticipantOptions& options, Status* status);
  /// A participant of its own (the CLI's topic tools, tests).
  static std::shared_ptr<Participant> create(const ParticipantOptions& options, Status* status);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  fdds::DomainParticipant* get() const { return participant_; }
  fdds::Publisher* publisher() const { return publisher_; }
  fdds::Subscriber* subscriber() const { return subscriber_; }
  int domain() const { return domain_; }
  const std::string& profile() const { return profile_; }

  /// The topic of a DDS name, created on first use with the codec's type (registered once).
  /// An error when the name is already used here with another type.
  fdds::Topic* topic(const std::string& dds_name, const TopicCodec& codec, Status* status);
  /// The same for a type without a port codec (e.g. the simulator service's messages): `make`
  /// builds its type support, counting undecodable samples in the counter it is given.
  fdds::Topic* topic(const std::string& dds_name, const std::string& dds_type,
                     const std::function<fdds::TypeSupport(FailureCounter)>& make, Status* status);
  /// Samples of a type whose CDR could not be deserialised, on this participant.
  uint64_t undecodable(const std::string& dds_type) const;

  /// Local endpoints state the type they use on a topic; a remote endpoint on that topic with
  /// another type is logged once and counted.
  void expect(const std::string& dds_topic, const std::string& dds_type);
  uint64_t type_mismatches(const std::string& dds_topic) const;
  /// Remote endpoints discovered and not gone.
  std::vector<RemoteEndpoint> remote_endpoints() const;
  /// Remote participants discovered and not gone.
  size_t remote_participants() const;

 private:
  class Listener;
  Participant() = default;
  void on_endpoint(RemoteEndpoint endpoint, bool removed);
  void on_participant(const std::string& guid_prefix, bool removed);

  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::unique_ptr<Listener> listener_;
  int domain_ = 0;
  std::string profile_;

  mutable std::mutex mutex_;
  std::map<std::string, fdds::Topic*> topics_;
  std::map<std::string, FailureCounter> failures_;   // by DDS type name
  std::map<std::string, std::string> expected_;      // DDS topic -> DDS type
  std::map<std::string, uint64_t> mismatches_;       // DDS topic -> count
  std::map<std::string, RemoteEndpoint> endpoints_;  // by GUID
  std::map<std::string, int> participants_;
  std::set<std::string> reported_;  // GUIDs of mismatching endpoints already logged
};

}  // namespace affordflow::dds
