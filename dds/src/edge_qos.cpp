#include "affordflow/dds/edge_qos.h"

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace affordflow::dds {

namespace {

namespace f = eprosima::fastdds::dds;

template <class Qos>
void common_qos(Qos& q, int depth) {
  q.reliability().kind = f::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = f::VOLATILE_DURABILITY_QOS;
  q.history().kind = f::KEEP_ALL_HISTORY_QOS;
  q.resource_limits().max_samples = depth;
  q.resource_limits().max_instances = 1;
  q.resource_limits().max_samples_per_instance = depth;
  q.resource_limits().allocated_samples = depth;
  q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 100'000'000);
}

}  // namespace

void edge_data_qos(f::DataWriterQos& q, int depth) {
  common_qos(q, depth);
  // A reader whose history was full rejected samples; they are sent again when the writer's next
  // heartbeat brings the reader's NACK. Fast DDS's default period of 3 s would stall the edge for
  // seconds each time the consumer falls behind; 20 ms keeps it flowing.
  q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 20'000'000);
}

void edge_data_qos(f::DataReaderQos& q, int depth) {
  common_qos(q, depth);
}

}  // namespace affordflow::dds
