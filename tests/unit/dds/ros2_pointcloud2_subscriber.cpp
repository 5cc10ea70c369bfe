// A plain Fast DDS subscriber of ROS 2 sensor_msgs/PointCloud2, built only from ROS 2's own
// message definitions (ros2_idl/, compiled by fastddsgen for this program alone): no affordflow
// code. It proves that what affordflow publishes is what a ROS 2 / Fast DDS user receives.
//
//   ros2_pointcloud2_subscriber DOMAIN TOPIC COUNT TIMEOUT_S
// prints one line per cloud (frame, size, fields, first point) and exits 0 after COUNT clouds,
// 1 on timeout. Transport settings come from FASTRTPS_DEFAULT_PROFILES_FILE, as in any Fast DDS
// program.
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
#include <cstring>
#include <string>

#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"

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
  edds::TypeSupport type(new sensor_msgs::msg::PointCloud2PubSubType());
  type.register_type(participant);
  std::printf("type %s\n", type.get_type_name().c_str());
  edds::Topic* topic =
      participant->create_topic(topic_name, type.get_type_name(), edds::TOPIC_QOS_DEFAULT);
  edds::Subscriber* subscriber = participant->create_subscriber(edds::SUBSCRIBER_QOS_DEFAULT);
  edds::DataReaderQos qos = edds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = edds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = edds::TRANSIENT_LOCAL_DURABILITY_QOS;
  qos.history().kind = edds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 10;
  edds::DataReader* reader = subscriber->create_datareader(topic, qos);
  if (!topic || !subscriber || !reader) return 3;

  int received = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  sensor_msgs::msg::PointCloud2 msg;
  edds::SampleInfo info;
  while (received < count && std::chrono::steady_clock::now() < deadline) {
    if (!reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 100000000))) continue;
    while (received < count && reader->take_next_sample(&msg, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      ++received;
      std::string fields;
      int xo = -1, yo = -1, zo = -1;
      for (const auto& f : msg.fields()) {
        fields += (fields.empty() ? "" : ",") + f.name();
        const bool f32 = f.datatype() == sensor_msgs::msg::PointField_Constants::FLOAT32;
        if (f.name() == "x" && f32) xo = static_cast<int>(f.offset());
        if (f.name() == "y" && f32) yo = static_cast<int>(f.offset());
        if (f.name() == "z" && f32) zo = static_cast<int>(f.offset());
      }
      float p[3] = {0, 0, 0};
      const bool has_point = xo >= 0 && yo >= 0 && zo >= 0 && msg.width() * msg.height() > 0 &&
                             msg.data().size() >= msg.point_step();
      if (has_point) {
        std::memcpy(&p[0], msg.data().data() + xo, 4);
        std::memcpy(&p[1], msg.data().data() + yo, 4);
        std::memcpy(&p[2], msg.data().data() + zo, 4);
      }
      std::printf(
          "cloud %d frame=%s stamp=%d.%09u height=%u width=%u point_step=%u bytes=%zu fields=%s "
          "first=%s%.4f,%.4f,%.4f\n",
          received, msg.header().frame_id().c_str(), msg.header().stamp().sec(),
          msg.header().stamp().nanosec(), msg.height(), msg.width(), msg.point_step(),
          msg.data().size(), fields.c_str(), has_point ? "" : "none:", p[0], p[1], p[2]);
      std::fflush(stdout);
    }
  }
  participant->delete_contained_entities();
  factory->delete_participant(participant);
  return received >= count ? 0 : 1;
}
