#include "affordflow/mcap/writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>
#include <map>
#include <tuple>

#include "bytes.h"
#include "compression.h"

namespace affordflow::mcap {

using detail::Out;

// --- POSIX output file --------------------------------------------------------------------

namespace {

class PosixFile final : public OutputFile {
 public:
  explicit PosixFile(int fd) : fd_(fd) {}
  ~PosixFile() override {
    if (fd_ >= 0) ::close(fd_);
  }
  bool write(const uint8_t* data, size_t size, std::string& error) override {
    while (size > 0) {
      const ssize_t n = ::write(fd_, data, size);
      if (n < 0) {
        if (errno == EINTR) continue;
        error = std::strerror(errno);
        return false;
      }
      if (n == 0) {
        error = "write returned 0";
        return false;
      }
      data += n;
      size -= static_cast<size_t>(n);
    }
    return true;
  }
  int reserve(uint64_t offset, uint64_t length) override {
    if (::fallocate(fd_, FALLOC_FL_KEEP_SIZE, static_cast<off_t>(offset),
                    static_cast<off_t>(length)) == 0)
      return 0;
    return errno;
  }
  bool truncate(uint64_t size, std::string& error) override {
    if (::ftruncate(fd_, static_cast<off_t>(size)) == 0 &&
        ::lseek(fd_, static_cast<off_t>(size), SEEK_SET) >= 0)
      return true;
    error = std::strerror(errno);
    return false;
  }
  bool close(std::string& error) override {
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) {
      error = std::strerror(errno);
      return false;
    }
    return true;
  }

 private:
  int fd_;
};

}  // namespace

std::unique_ptr<OutputFile> open_output_file(const std::string& path, std::string& error) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    error = std::strerror(errno);
    return nullptr;
  }
  return std::make_unique<PosixFile>(fd);
}

// --- writer -------------------------------------------------------------------------------

struct Writer::Impl {
  std::unique_ptr<OutputFile> file;
  std::string name;
  WriterOptions options;
  std::unique_ptr<detail::Compressor> compressor;
  bool open = false;
  Result error;  // sticky

  // What is on disk (committed after each successful flush).
  uint64_t offset = 0;        // file size
  uint32_t data_crc = 0;      // CRC of every byte written so far (the data section so far)
  uint64_t reserved_end = 0;  // disk allocated up to here
  bool can_reserve = true;
  Summary summary;  // schemas, channels, chunk/attachment/metadata indexes, statistics

  // Known schemas and channels (ids), whether or not their chunk reached the disk yet.
  std::map<std::tuple<std::string, std::string, std::string>, uint16_t> schema_ids;
  std::map<std::tuple<uint16_t, std::string, std::string, KeyValues>, uint16_t> channel_ids;
  std::vector<Schema> schemas;                        // by id - 1
  std::vector<Channel> channels;                      // by id
  std::vector<bool> schema_written, channel_written;  // into a chunk (open or on disk)

  // The open chunk.
  std::vector<uint8_t> chunk;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index;  // log_time, offset
  uint64_t chunk_start = std::numeric_limits<uint64_t>::max(), chunk_end = 0;
  uint64_t chunk_messages = 0;
  std::vector<uint16_t> chunk_new_schemas, chunk_new_channels;
  std::map<uint16_t, uint64_t> chunk_counts;

  std::vector<uint8_t> out;         // one group of records about to be written
  std::vector<uint8_t> compressed;  // compression buffer

  std::string where() const { return name + ": offset " + std::to_string(offset); }

  /// Writes `out` at the end of the file with the disk space it and the tail reserve need.
  /// On failure the file is cut back to its last complete record and the error is sticky.
  bool flush(const char* what) {
    if (out.empty()) return true;
    const uint64_t need = offset + out.size() + options.tail_reserve;
    if (can_reserve && need > reserved_end) {
      // Grow the allocation geometrically (small files stay cheap), by at most 16 MiB.
      const uint64_t grow = std::max<uint64_t>(
          out.size(), std::min<uint64_t>(16 << 20, std::max<uint64_t>(offset, 64 << 10)));
      int err = file->reserve(offset, need + grow - offset);
      if (err == ENOSPC) err = file->reserve(offset, need - offset);
      if (err == EOPNOTSUPP || err == ENOSYS) {
        can_reserve = false;
      } else if (err != 0) {
        fail_and_salvage(std::string("cannot write ") + what + " of " + std::to_string(out.size()) +
                         " bytes: " + std::strerror(err) + (err == ENOSPC ? " (disk full)" : ""));
        return false;
      } else {
        reserved_end = std::max(reserved_end, need);
      }
    }
    std::string e;
    if (!file->write(out.data(), out.size(), e)) {
      fail_and_salvage(std::string("cannot write ") + what + " of " + std::to_string(out.size()) +
                       " bytes: " + e);
      return false;
    }
    data_crc = crc32_update(data_crc, out.data(), out.size());
    offset += out.size();
    out.clear();
    return true;
  }

  void fail_and_salvage(const std::string& message) {
    error = Result::Error(where() + ": " + message +
                          "; the file was closed with everything written before");
    out.clear();
    std::string e;
    file->truncate(offset, e);  // drop a partial write
    chunk.clear();
    chunk_index.clear();
    finish_file(/*after_failure=*/true);
  }

  // -- records into the chunk --

  void chunk_schema(uint16_t id) {
    const Schema& s = schemas[id - 1];
    Out o(chunk);
    const size_t at = o.begin_record(static_cast<uint8_t>(Opcode::kSchema));
    o.u16(s.id);
    o.str(s.name);
    o.str(s.encoding);
    o.str(s.data);
    o.end_record(at);
    schema_written[id - 1] = true;
    chunk_new_schemas.push_back(id);
  }

  void chunk_channel(uint16_t id) {
    const Channel& c = channels[id];
    if (c.schema_id != 0 && !schema_written[c.schema_id - 1]) chunk_schema(c.schema_id);
    Out o(chunk);
    const size_t at = o.begin_record(static_cast<uint8_t>(Opcode::kChannel));
    o.u16(c.id);
    o.u16(c.schema_id);
    o.str(c.topic);
    o.str(c.message_encoding);
    o.string_map(c.metadata);
    o.end_record(at);
    channel_written[id] = true;
    chunk_new_channels.push_back(id);
  }

  bool flush_chunk() {
    if (chunk.empty()) return true;
    const uint32_t crc = crc32(chunk.data(), chunk.size());
    std::string e;
    if (!compressor->compress(chunk.data(), chunk.size(), compressed, e)) {
      fail_and_salvage("cannot compress a chunk: " + e);
      return false;
    }
    const uint64_t start = chunk_messages ? chunk_start : 0;
    const uint64_t end = chunk_messages ? chunk_end : 0;
    ChunkIndex ci;
    ci.message_start_time = start;
    ci.message_end_time = end;
    ci.chunk_start_offset = offset;
    ci.compression = options.compression;
    ci.compressed_size = compressed.size();
    ci.uncompressed_size = chunk.size();

    out.reserve(compressed.size() + 128);
    Out o(out);
    size_t at = o.begin_record(static_cast<uint8_t>(Opcode::kChunk));
    o.u64(start);
    o.u64(end);
    o.u64(chunk.size());
    o.u32(crc);
    o.str(options.compression);
    o.u64(compressed.size());
    o.raw(compressed.data(), compressed.size());
    o.end_record(at);
    ci.chunk_length = out.size();
    for (const auto& [channel, entries] : chunk_index) {
      ci.message_index_offsets[channel] = offset + out.size();
      at = o.begin_record(static_cast<uint8_t>(Opcode::kMessageIndex));
      o.u16(channel);
      o.u32(static_cast<uint32_t>(entries.size() * 16));
      for (const auto& [t, off] : entries) {
        o.u64(t);
        o.u64(off);
      }
      o.end_record(at);
    }
    ci.message_index_length = out.size() - ci.chunk_length;
    if (!flush("a chunk")) return false;

    // On disk: commit to the summary.
    for (uint16_t id : chunk_new_schemas) summary.schemas[id] = schemas[id - 1];
    for (uint16_t id : chunk_new_channels) summary.channels[id] = channels[id];
    Statistics& st = summary.statistics;
    if (chunk_messages) {
      st.message_start_time =
          st.message_count ? std::min(st.message_start_time, chunk_start) : chunk_start;
      st.message_end_time = std::max(st.message_end_time, chunk_end);
    }
    st.message_count += chunk_messages;
    for (const auto& [ch, n] : chunk_counts) st.channel_message_counts[ch] += n;
    ++st.chunk_count;
    summary.chunks.push_back(std::move(ci));

    chunk.clear();
    chunk_index.clear();
    chunk_counts.clear();
    chunk_new_schemas.clear();
    chunk_new_channels.clear();
    chunk_messages = 0;
    chunk_start = std::numeric_limits<uint64_t>::max();
    chunk_end = 0;
    if (chunk.capacity() > 2 * options.chunk_size + (1 << 20)) chunk.shrink_to_fit();
    return true;
  }

  // -- the end of the file --

  std::vector<uint8_t> ending(bool with_summary) const {
    std::vector<uint8_t> b;
    Out o(b);
    size_t at = o.begin_record(static_cast<uint8_t>(Opcode::kDataEnd));
    o.u32(data_crc);
    o.end_record(at);
    const uint64_t base = offset;  // file offset of b[0]
    uint64_t summary_start = 0, summary_offset_start = 0;
    if (with_summary) {
      summary_start = base + b.size();
      struct Group {
        uint8_t opcode;
        uint64_t start, length;
      };
      std::vector<Group> groups;
      auto group = [&](Opcode op, auto&& body) {
        const uint64_t start = base + b.size();
        body();
        const uint64_t len = base + b.size() - start;
        if (len) groups.push_back({static_cast<uint8_t>(op), start, len});
      };
      group(Opcode::kSchema, [&] {
        for (const auto& [id, s] : summary.schemas) {
          at = o.begin_record(static_cast<uint8_t>(Opcode::kSchema));
          o.u16(s.id);
          o.str(s.name);
          o.str(s.encoding);
          o.str(s.data);
          o.end_record(at);
        }
      });
      group(Opcode::kChannel, [&] {
        for (const auto& [id, c] : summary.channels) {
          at = o.begin_record(static_cast<uint8_t>(Opcode::kChannel));
          o.u16(c.id);
          o.u16(c.schema_id);
          o.str(c.topic);
          o.str(c.message_encoding);
          o.string_map(c.metadata);
          o.end_record(at);
        }
      });
      group(Opcode::kStatistics, [&] {
        const Statistics& st = summary.statistics;
        at = o.begin_record(static_cast<uint8_t>(Opcode::kStatistics));
        o.u64(st.message_count);
        o.u16(static_cast<uint16_t>(summary.schemas.size()));
        o.u32(static_cast<uint32_t>(summary.channels.size()));
        o.u32(static_cast<uint32_t>(summary.attachments.size()));
        o.u32(static_cast<uint32_t>(summary.metadata.size()));
        o.u32(static_cast<uint32_t>(summary.chunks.size()));
        o.u64(st.message_start_time);
        o.u64(st.message_end_time);
        o.u16_u64_map(st.channel_message_counts);
        o.end_record(at);
      });
      group(Opcode::kChunkIndex, [&] {
        for (const ChunkIndex& ci : summary.chunks) {
          at = o.begin_record(static_cast<uint8_t>(Opcode::kChunkIndex));
          o.u64(ci.message_start_time);
          o.u64(ci.message_end_time);
          o.u64(ci.chunk_start_offset);
          o.u64(ci.chunk_length);
          o.u16_u64_map(ci.message_index_offsets);
          o.u64(ci.message_index_length);
          o.str(ci.compression);
          o.u64(ci.compressed_size);
          o.u64(ci.uncompressed_size);
          o.end_record(at);
        }
      });
      group(Opcode::kAttachmentIndex, [&] {
        for (const AttachmentIndex& ai : summary.attachments) {
          at = o.begin_record(static_cast<uint8_t>(Opcode::kAttachmentIndex));
          o.u64(ai.offset);
          o.u64(ai.length);
          o.u64(ai.log_time);
          o.u64(ai.create_time);
          o.u64(ai.data_size);
          o.str(ai.name);
          o.str(ai.media_type);
          o.end_record(at);
        }
      });
      group(Opcode::kMetadataIndex, [&] {
        for (const MetadataIndex& mi : summary.metadata) {
          at = o.begin_record(static_cast<uint8_t>(Opcode::kMetadataIndex));
          o.u64(mi.offset);
          o.u64(mi.length);
          o.str(mi.name);
          o.end_record(at);
        }
      });
      summary_offset_start = base + b.size();
      for (const Group& g : groups) {
        at = o.begin_record(static_cast<uint8_t>(Opcode::kSummaryOffset));
        o.u8(g.opcode);
        o.u64(g.start);
        o.u64(g.length);
        o.end_record(at);
      }
    }
    o.u8(static_cast<uint8_t>(Opcode::kFooter));
    o.u64(8 + 8 + 4);
    o.u64(summary_start);
    o.u64(summary_offset_start);
    const size_t summary_from = with_summary ? static_cast<size_t>(summary_start - base) : 0;
    o.u32(with_summary ? crc32(b.data() + summary_from, b.size() - summary_from) : 0);
    o.raw(kMagic, sizeof kMagic);
    return b;
  }

  /// Writes the summary and footer. After a failure only the reserved tail is used: the full
  /// summary when it fits, else a footer without summary (still a valid file).
  void finish_file(bool after_failure) {
    std::string e;
    std::vector<uint8_t> full = ending(true);
    bool ok = false;
    if (!after_failure || !can_reserve || full.size() <= options.tail_reserve) {
      ok = file->write(full.data(), full.size(), e);
      if (ok) offset += full.size();
    }
    if (!ok) {
      file->truncate(offset, e);
      std::vector<uint8_t> bare = ending(false);
      ok = file->write(bare.data(), bare.size(), e);
      if (ok) offset += bare.size();
      if (!ok) file->truncate(offset, e);
      if (!ok && error.ok())
        error = Result::Error(where() + ": cannot write the summary and footer: " + e +
                              "; every complete chunk is recoverable (affordflow bag recover)");
    }
    if (ok) file->truncate(offset, e);  // release reserved blocks past the end
    if (!file->close(e) && error.ok()) error = Result::Error(name + ": close failed: " + e);
    open = false;
  }
};

Writer::Writer() : impl_(std::make_unique<Impl>()) {}

Writer::~Writer() {
  if (impl_->open) close();
}

Result Writer::open(const std::string& path, const WriterOptions& options) {
  std::string e;
  auto file = open_output_file(path, e);
  if (!file) return Result::Error(path + ": cannot create: " + e);
  return open(std::move(file), path, options);
}

Result Writer::open(std::unique_ptr<OutputFile> file, const std::string& name,
                    const WriterOptions& options) {
  if (impl_->open) return Result::Error(name + ": writer already open on " + impl_->name);
  if (!detail::known_compression(options.compression))
    return Result::Error(name + ": unknown compression '" + options.compression +
                         "' (zstd, lz4 or none)");
  impl_ = std::make_unique<Impl>();
  Impl& m = *impl_;
  m.file = std::move(file);
  m.name = name;
  m.options = options;
  m.options.chunk_size = std::max<uint64_t>(options.chunk_size, 1);
  m.compressor =
      std::make_unique<detail::Compressor>(options.compression, options.compression_level);
  m.channels.resize(1);  // channel ids start at 1 (0 is valid in MCAP, but reads as "none")
  m.channel_written.resize(1, false);
  m.summary.profile = options.profile;
  m.summary.library = options.library;
  m.open = true;
  Out o(m.out);
  o.raw(kMagic, sizeof kMagic);
  const size_t at = o.begin_record(static_cast<uint8_t>(Opcode::kHeader));
  o.str(options.profile);
  o.str(options.library);
  o.end_record(at);
  if (!m.flush("the header")) return m.error;
  return Result::Ok();
}

uint16_t Writer::add_schema(const std::string& name, const std::string& encoding,
                            const std::string& data) {
  Impl& m = *impl_;
  auto key = std::make_tuple(name, encoding, data);
  auto it = m.schema_ids.find(key);
  if (it != m.schema_ids.end()) return it->second;
  if (m.schemas.size() >= 65535) return 0;
  const auto id = static_cast<uint16_t>(m.schemas.size() + 1);
  m.schemas.push_back({id, name, encoding, data});
  m.schema_written.push_back(false);
  m.schema_ids.emplace(std::move(key), id);
  return id;
}

uint16_t Writer::add_channel(uint16_t schema_id, const std::string& topic,
                             const std::string& message_encoding, const KeyValues& metadata) {
  Impl& m = *impl_;
  auto key = std::make_tuple(schema_id, topic, message_encoding, metadata);
  auto it = m.channel_ids.find(key);
  if (it != m.channel_ids.end()) return it->second;
  if (m.channels.size() >= 65535 || schema_id > m.schemas.size()) return 0;
  const auto id = static_cast<uint16_t>(m.channels.size());
  m.channels.push_back({id, schema_id, topic, message_encoding, metadata});
  m.channel_written.push_back(false);
  m.channel_ids.emplace(std::move(key), id);
  return id;
}

Result Writer::write(uint16_t channel_id, uint32_t sequence, uint64_t log_time,
                     uint64_t publish_time, const void* data, size_t size) {
  Impl& m = *impl_;
  if (!m.error.ok()) return m.error;
  if (!m.open) return Result::Error(m.name + ": writer is not open");
  if (channel_id == 0 || channel_id >= m.channels.size())
    return Result::Error(m.name + ": message on unknown channel " + std::to_string(channel_id));
  if (!m.channel_written[channel_id]) m.chunk_channel(channel_id);
  Out o(m.chunk);
  const uint64_t record_offset = m.chunk.size();
  m.chunk.reserve(m.chunk.size() + size + 31);
  o.u8(static_cast<uint8_t>(Opcode::kMessage));
  o.u64(2 + 4 + 8 + 8 + size);
  o.u16(channel_id);
  o.u32(sequence);
  o.u64(log_time);
  o.u64(publish_time);
  o.raw(data, size);
  m.chunk_index[channel_id].emplace_back(log_time, record_offset);
  m.chunk_start = std::min(m.chunk_start, log_time);
  m.chunk_end = std::max(m.chunk_end, log_time);
  ++m.chunk_messages;
  ++m.chunk_counts[channel_id];
  if (m.chunk.size() >= m.options.chunk_size) {
    if (!m.flush_chunk()) return m.error;
    // Channels and schemas are repeated in the next chunk that uses them only when that chunk
    // is the first to reach disk; the ones already on disk stay valid for later chunks.
  }
  return Result::Ok();
}

Result Writer::write(const MessageView& msg) {
  return write(msg.channel_id, msg.sequence, msg.log_time, msg.publish_time, msg.data, msg.size);
}

Result Writer::attach(const Attachment& a) {
  Impl& m = *impl_;
  if (!m.error.ok()) return m.error;
  if (!m.open) return Result::Error(m.name + ": writer is not open");
  // The open chunk goes first so the attachment's offset stays between whole chunks.
  if (!m.flush_chunk()) return m.error;
  Out o(m.out);
  const size_t at = o.begin_record(static_cast<uint8_t>(Opcode::kAttachment));
  o.u64(a.log_time);
  o.u64(a.create_time);
  o.str(a.name);
  o.str(a.media_type);
  o.u64(a.data.size());
  o.raw(a.data.data(), a.data.size());
  const uint32_t crc = crc32(m.out.data() + at + 8, m.out.size() - at - 8);
  o.u32(crc);
  o.end_record(at);
  AttachmentIndex ai{m.offset,      m.out.size(), a.log_time,  a.create_time,
                     a.data.size(), a.name,       a.media_type};
  if (!m.flush("an attachment")) return m.error;
  m.summary.attachments.push_back(std::move(ai));
  return Result::Ok();
}

Result Writer::add_metadata(const Metadata& md) {
  Impl& m = *impl_;
  if (!m.error.ok()) return m.error;
  if (!m.open) return Result::Error(m.name + ": writer is not open");
  if (!m.flush_chunk()) return m.error;
  Out o(m.out);
  const size_t at = o.begin_record(static_cast<uint8_t>(Opcode::kMetadata));
  o.str(md.name);
  o.string_map(md.values);
  o.end_record(at);
  MetadataIndex mi{m.offset, m.out.size(), md.name};
  if (!m.flush("a metadata record")) return m.error;
  m.summary.metadata.push_back(std::move(mi));
  return Result::Ok();
}

Result Writer::close() {
  Impl& m = *impl_;
  if (!m.open) return m.error;
  if (m.flush_chunk()) m.finish_file(false);
  return m.error;
}

bool Writer::is_open() const {
  return impl_->open;
}
const std::string& Writer::name() const {
  return impl_->name;
}
uint64_t Writer::message_count() const {
  return impl_->summary.statistics.message_count + impl_->chunk_messages;
}
uint64_t Writer::file_size() const {
  return impl_->offset;
}

}  // namespace affordflow::mcap
