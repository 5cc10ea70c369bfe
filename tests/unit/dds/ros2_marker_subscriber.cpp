// A plain Fast DDS subscriber of ROS 2 visualization_msgs/MarkerArray, built only from ROS 2's
// own message definitions (ros2_idl/, compiled by fastddsgen for this program alone): no
// affordflow code. It proves that the table-cleaning scene affordflow publishes is what a ROS 2
// viewer (RViz, Foxglove) receives.
//
//   ros2_marker_subscriber DOMAIN TOPIC COUNT TIMEOUT_S
// prints the type name, then one line per array (its markers, their frame, the objects and the
// status text) and exits 0 after COUNT arrays, 1 on timeout. Transport settings come from
// FASTRTPS_DEFAULT_PROFILES_FILE, as in any Fast DDS program.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "MarkerArrayPubSubTypes.h"

namespace edds = eprosima::fastdds::dds;

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s DOMAIN TOPIC COUNT TIMEOUT_S\n", argv[0]);
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const std::string topic_name = argv[2];
  const int count = std::atoi(argv[3]);
  const double timeout_s = std::atof(argv[4]);

  auto* factory = edds::DomainParticipantFactory::get_instance();
  edds::DomainParticipant* participant =
      factory->create_participant(domain, edds::PARTICIPANT_QOS_DEFAULT);
  if (!participant) return 3;
  edds::TypeSupport type(new visualization_msgs::msg::MarkerArrayPubSubType());
  type.register_type(participant);
  std::printf("type %s\n", type.get_type_name().c_str());
  std::fflush(stdout);
  edds::Topic* topic =
      participant->create_topic(topic_name, type.get_type_name(), edds::TOPIC_QOS_DEFAULT);
  edds::Subscriber* subscriber = participant->create_subscriber(edds::SUBSCRIBER_QOS_DEFAULT);
  edds::DataReaderQos qos = edds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = edds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = edds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = edds::KEEP_ALL_HISTORY_QOS;
  edds::DataReader* reader = subscriber->create_datareader(topic, qos);
  if (!topic || !subscriber || !reader) return 3;

  int received = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  visualization_msgs::msg::MarkerArray msg;
  edds::SampleInfo info;
  while (received < count && std::chrono::steady_clock::now() < deadline) {
    if (!reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 100000000))) continue;
    while (received < count && reader->take_next_sample(&msg, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      ++received;
      int objects = 0, deleted = 0, delete_all = 0;
      std::string frame, text, first_object;
      for (const auto& m : msg.markers()) {
        if (frame.empty()) frame = m.header().frame_id();
        if (m.action() == visualization_msgs::msg::Marker_Constants::DELETEALL) ++delete_all;
        if (m.ns() == "objects") {
          if (m.action() == visualization_msgs::msg::Marker_Constants::DELETE) {
            ++deleted;
          } else {
            ++objects;
            if (first_object.empty()) {
              char b[160];
              std::snprintf(b, sizeof b, "type=%d pos=%.3f,%.3f,%.3f scale=%.3f,%.3f,%.3f",
                            m.type(), m.pose().position().x(), m.pose().position().y(),
                            m.pose().position().z(), m.scale().x(), m.scale().y(), m.scale().z());
              first_object = b;
            }
          }
        }
        if (m.type() == visualization_msgs::msg::Marker_Constants::TEXT_VIEW_FACING)
          text = m.text();
      }
      std::printf(
          "array %d markers=%zu frame=%s stamp=%d.%09u delete_all=%d objects=%d "
          "deleted=%d first_object=[%s] text=[%s]\n",
          received, msg.markers().size(), frame.c_str(),
          msg.markers().empty() ? 0 : msg.markers()[0].header().stamp().sec(),
          msg.markers().empty() ? 0u : msg.markers()[0].header().stamp().nanosec(), delete_all,
          objects, deleted, first_object.c_str(), text.c_str());
      std::fflush(stdout);
    }
  }
  participant->delete_contained_entities();
  factory->delete_participant(participant);
  return received >= count ? 0 : 1;
}
