// QoS of the edges between processes (placement.h), shared with tools/bench/bench_dds so its raw
// Fast DDS pair uses exactly the same.
#pragma once

namespace eprosima::fastdds::dds {
class DataWriterQos;
class DataReaderQos;
}  // namespace eprosima::fastdds::dds

namespace affordflow::dds {

/// Samples in flight on an edge before the writer is held back.
inline constexpr int kEdgeDepth = 32;

/// Reliable, volatile, keep-all with a bounded history on both sides: a full reader history
/// holds the writer back (back-pressure) instead of dropping; a held-back write() returns after
/// at most 100 ms (the edge sender then checks its readers and the run, and retries).
void edge_data_qos(eprosima::fastdds::dds::DataWriterQos& q, int depth = kEdgeDepth);
void edge_data_qos(eprosima::fastdds::dds::DataReaderQos& q, int depth = kEdgeDepth);

}  // namespace affordflow::dds
