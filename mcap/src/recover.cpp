#include "affordflow/mcap/recover.h"

#include <map>
#include <vector>

#include "affordflow/mcap/reader.h"

namespace affordflow::mcap {

namespace {

struct PendingMessage {
  uint16_t channel;
  uint32_t sequence;
  uint64_t log_time, publish_time;
  std::string data;
};

}  // namespace

Result recover(const std::string& input, const std::string& output, WriterOptions options,
               RecoverReport* report) {
  RecoverReport rep;
  Reader reader;
  Result r = reader.open(input);
  if (!r.ok()) return Result::Error(r.message() + ": nothing to recover");
  rep.input_size = reader.size();
  options.profile = reader.summary().profile;
  options.library = reader.summary().library;
  Writer writer;
  r = writer.open(output, options);
  if (!r.ok()) return r;

  std::map<uint16_t, uint16_t> schema_ids;   // input id -> output id
  std::map<uint16_t, uint16_t> channel_ids;  // input id -> output id
  auto map_schema = [&](const Schema& s) {
    schema_ids[s.id] = writer.add_schema(s.name, s.encoding, s.data);
  };
  auto map_channel = [&](const Channel& c) {
    const auto it = schema_ids.find(c.schema_id);
    channel_ids[c.id] = writer.add_channel(it == schema_ids.end() ? 0 : it->second, c.topic,
                                           c.message_encoding, c.metadata);
  };
  // Records of the open chunk are committed only once the whole chunk has been read.
  std::vector<Schema> chunk_schemas;
  std::vector<Channel> chunk_channels;
  std::vector<PendingMessage> chunk_messages;
  auto write_message = [&](const PendingMessage& m) {
    Result w = writer.write(channel_ids.at(m.channel), m.sequence, m.log_time, m.publish_time,
                            m.data.data(), m.data.size());
    if (w.ok()) ++rep.messages;
    return w;
  };

  RecordCursor cursor(reader, true);
  ScanEvent ev;
  while (cursor.next(&ev)) {
    if (ev.in_chunk) {
      switch (ev.kind) {
        case ScanEvent::Kind::kSchema:
          chunk_schemas.push_back(*ev.schema);
          break;
        case ScanEvent::Kind::kChannel:
          chunk_channels.push_back(*ev.channel);
          break;
        case ScanEvent::Kind::kMessage: {
          const MessageView& m = ev.message;
          chunk_messages.push_back({m.channel_id, m.sequence, m.log_time, m.publish_time,
                                    std::string(reinterpret_cast<const char*>(m.data), m.size)});
          break;
        }
        case ScanEvent::Kind::kChunkEnd: {
          for (const Schema& s : chunk_schemas) map_schema(s);
          for (const Channel& c : chunk_channels) map_channel(c);
          for (const PendingMessage& m : chunk_messages)
            if (Result w = write_message(m); !w.ok()) return w;
          chunk_schemas.clear();
          chunk_channels.clear();
          chunk_messages.clear();
          ++rep.chunks;
          break;
        }
        default:
          break;
      }
      continue;
    }
    Result w;
    switch (ev.kind) {
      case ScanEvent::Kind::kSchema:
        map_schema(*ev.schema);
        break;
      case ScanEvent::Kind::kChannel:
        map_channel(*ev.channel);
        break;
      case ScanEvent::Kind::kMessage: {
        const MessageView& m = ev.message;
        w = write_message({m.channel_id, m.sequence, m.log_time, m.publish_time,
                           std::string(reinterpret_cast<const char*>(m.data), m.size)});
        break;
      }
      case ScanEvent::Kind::kAttachment:
        w = writer.attach(*ev.attachment);
        if (w.ok()) ++rep.attachments;
        break;
      case ScanEvent::Kind::kMetadata:
        w = writer.add_metadata(*ev.metadata);
        if (w.ok()) ++rep.metadata;
        break;
      default:
        break;
    }
    if (!w.ok()) return w;
  }
  rep.good_offset = cursor.good_offset();
  rep.clean = cursor.reached_data_end() && cursor.error().ok();
  if (!cursor.error().ok()) rep.stopped = cursor.error().message();
  r = writer.close();
  if (report) *report = rep;
  return r;
}

}  // namespace affordflow::mcap
