// QoS of the edges between processes (placement.h), shared with tools/bench/bench_dds so its raw
// Fast DDS pair uses exactly the same.
#pragma once

#include <fastdds/dds/core/policy/QosPolicies.hpp>

namespace affordflow::dds {

/// Samples in flight on an edge before the writer is held back.
inline constexpr int kEdgeDepth = 32;

/// Reliable, volatile, keep-all with a bounded history on both sides: a full reader history
/// holds the writer back (back-pressure) instead of dropping; a held-back write() returns after
/// at most 100 ms (the edge sender then checks its readers and the run, and retries).
template <class Qos>
void edge_data_qos(Qos& q, int depth = kEdgeDepth) {
  namespace f = eprosima::fastdds::dds;
  q.reliability().kind = f::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = f::VOLATILE_DURABILITY_QOS;
  q.history().kind = f::KEEP_ALL_HISTORY_QOS;
  q.resource_limits().max_samples = depth;
  q.resource_limits().max_instances = 1;
  q.resource_limits().max_samples_per_instance = depth;
  q.resource_limits().allocated_samples = depth;
  q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 100'000'000);
  if constexpr (requires { q.reliable_writer_qos(); }) {
    // A reader whose history was full rejected samples; they are sent again when the writer's
    // next heartbeat brings the reader's NACK. Fast DDS's default period of 3 s would stall the
    // edge for seconds each time the consumer falls behind; 20 ms keeps it flowing.
    q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 20'000'000);
  }
}

}  // namespace affordflow::dds
