// MCAP (https://mcap.dev/spec, major version 0): record types and the plain values the writer
// and reader exchange. Times are uint64 nanoseconds (log_time: when recorded; publish_time: the
// message's own stamp). All integers on disk are little-endian. No engine dependency.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace affordflow::mcap {

inline constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

enum class Opcode : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};
const char* opcode_name(uint8_t opcode);

/// Result of a file operation: ok, or a message naming the file, the byte offset and the record.
class Result {
 public:
  Result() = default;
  static Result Ok() { return Result(); }
  static Result Error(std::string message) { return Result(std::move(message)); }
  bool ok() const { return !error_; }
  const std::string& message() const { return message_; }

 private:
  explicit Result(std::string message) : message_(std::move(message)), error_(true) {}
  std::string message_;
  bool error_ = false;
};

using KeyValues = std::map<std::string, std::string>;

struct Schema {
  uint16_t id = 0;
  std::string name;      ///< e.g. sensor_msgs/msg/PointCloud2
  std::string encoding;  ///< e.g. ros2msg
  std::string data;      ///< the schema text (or bytes)
};

struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  ///< e.g. cdr
  KeyValues metadata;            ///< ros2: offered_qos_profiles
};

/// A message as the reader hands it out: `data` points into the reader's buffers and is valid
/// until the next call on the reader.
struct MessageView {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;
  uint64_t publish_time = 0;
  const uint8_t* data = nullptr;
  size_t size = 0;
};

struct Attachment {
  uint64_t log_time = 0;
  uint64_t create_time = 0;
  std::string name;
  std::string media_type;
  std::string data;
};

struct Metadata {
  std::string name;
  KeyValues values;
};

struct ChunkIndex {
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  uint64_t chunk_start_offset = 0;
  uint64_t chunk_length = 0;
  std::map<uint16_t, uint64_t> message_index_offsets;
  uint64_t message_index_length = 0;
  std::string compression;
  uint64_t compressed_size = 0;
  uint64_t uncompressed_size = 0;
};

struct AttachmentIndex {
  uint64_t offset = 0;
  uint64_t length = 0;
  uint64_t log_time = 0;
  uint64_t create_time = 0;
  uint64_t data_size = 0;
  std::string name;
  std::string media_type;
};

struct MetadataIndex {
  uint64_t offset = 0;
  uint64_t length = 0;
  std::string name;
};

struct Statistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0;
  uint32_t attachment_count = 0;
  uint32_t metadata_count = 0;
  uint32_t chunk_count = 0;
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
};

/// What the summary section holds (or, for a file without one, what a linear scan found).
struct Summary {
  std::string profile;
  std::string library;
  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  std::vector<ChunkIndex> chunks;
  std::vector<AttachmentIndex> attachments;
  std::vector<MetadataIndex> metadata;
  Statistics statistics;
  bool has_statistics = false;
};

/// CRC-32 (ISO-HDLC, the zlib/PNG polynomial) as MCAP uses it; `crc` continues a running value.
uint32_t crc32_update(uint32_t crc, const void* data, size_t size);
inline uint32_t crc32(const void* data, size_t size) {
  return crc32_update(0, data, size);
}

}  // namespace affordflow::mcap
