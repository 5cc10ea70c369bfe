#include "affordflow/mcap/reader.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <cstring>

#include "bytes.h"
#include "compression.h"

namespace affordflow::mcap {

using detail::hex32;
using detail::In;

namespace {

constexpr uint64_t kRecordPrefix = 9;  // opcode + uint64 length
constexpr uint64_t kFooterRecord = kRecordPrefix + 20;

bool parse_schema(In& in, Schema* s) {
  s->id = in.u16();
  s->name = in.str();
  s->encoding = in.str();
  const uint32_t n = in.u32();
  const uint8_t* p = in.bytes(n);
  if (p) s->data.assign(reinterpret_cast<const char*>(p), n);
  return in.ok();
}

bool parse_channel(In& in, Channel* c) {
  c->id = in.u16();
  c->schema_id = in.u16();
  c->topic = in.str();
  c->message_encoding = in.str();
  c->metadata = in.string_map();
  return in.ok();
}

bool parse_metadata(In& in, Metadata* m) {
  m->name = in.str();
  m->values = in.string_map();
  return in.ok();
}

}  // namespace

struct Reader::Impl {
  std::string path;
  int fd = -1;
  const uint8_t* map = nullptr;
  uint64_t size = 0;
  Summary summary;
  bool from_scan = false;
  std::vector<std::string> warnings;
  std::vector<std::string> notes;

  ~Impl() {
    if (map) ::munmap(const_cast<uint8_t*>(map), size);
    if (fd >= 0) ::close(fd);
  }
  std::string at(uint64_t offset) const { return path + ": offset " + std::to_string(offset); }

  Result read_summary(uint64_t start, uint64_t end) {
    uint64_t pos = start;
    while (pos < end) {
      if (end - pos < kRecordPrefix)
        return Result::Error(at(pos) + ": summary record header runs past the footer");
      const uint8_t op = map[pos];
      uint64_t len;
      std::memcpy(&len, map + pos + 1, 8);
      if (len > end - pos - kRecordPrefix)
        return Result::Error(at(pos) + ": " + opcode_name(op) + " record of " +
                             std::to_string(len) + " bytes runs past the footer");
      In in(map + pos + kRecordPrefix, len);
      bool ok = true;
      switch (static_cast<Opcode>(op)) {
        case Opcode::kSchema: {
          Schema s;
          ok = parse_schema(in, &s);
          if (ok && s.id != 0) summary.schemas[s.id] = std::move(s);
          break;
        }
        case Opcode::kChannel: {
          Channel c;
          ok = parse_channel(in, &c);
          if (ok) summary.channels[c.id] = std::move(c);
          break;
        }
        case Opcode::kChunkIndex: {
          ChunkIndex ci;
          ci.message_start_time = in.u64();
          ci.message_end_time = in.u64();
          ci.chunk_start_offset = in.u64();
          ci.chunk_length = in.u64();
          ci.message_index_offsets = in.u16_u64_map();
          ci.message_index_length = in.u64();
          ci.compression = in.str();
          ci.compressed_size = in.u64();
          ci.uncompressed_size = in.u64();
          ok = in.ok();
          if (ok) summary.chunks.push_back(std::move(ci));
          break;
        }
        case Opcode::kAttachmentIndex: {
          AttachmentIndex ai;
          ai.offset = in.u64();
          ai.length = in.u64();
          ai.log_time = in.u64();
          ai.create_time = in.u64();
          ai.data_size = in.u64();
          ai.name = in.str();
          ai.media_type = in.str();
          ok = in.ok();
          if (ok) summary.attachments.push_back(std::move(ai));
          break;
        }
        case Opcode::kMetadataIndex: {
          MetadataIndex mi;
          mi.offset = in.u64();
          mi.length = in.u64();
          mi.name = in.str();
          ok = in.ok();
          if (ok) summary.metadata.push_back(std::move(mi));
          break;
        }
        case Opcode::kStatistics: {
          Statistics& st = summary.statistics;
          st.message_count = in.u64();
          st.schema_count = in.u16();
          st.channel_count = in.u32();
          st.attachment_count = in.u32();
          st.metadata_count = in.u32();
          st.chunk_count = in.u32();
          st.message_start_time = in.u64();
          st.message_end_time = in.u64();
          st.channel_message_counts = in.u16_u64_map();
          ok = in.ok();
          summary.has_statistics = ok;
          break;
        }
        default:
          break;  // Summary Offset, unknown records: not needed
      }
      if (!ok) return Result::Error(at(pos) + ": " + opcode_name(op) + " record is malformed");
      pos += kRecordPrefix + len;
    }
    return Result::Ok();
  }

  /// What a summary section that was read leaves out, as a note ("" when it is complete): the
  /// MCAP writer options that omit statistics, the repeated channels and schemas, or the
  /// attachment and metadata indexes give valid files whose summary alone would miscount.
  std::string incomplete_summary() const {
    const Statistics& st = summary.statistics;
    std::string what;
    if (!summary.has_statistics) {
      what = "no Statistics record";
    } else if (st.channel_count > summary.channels.size() ||
               st.schema_count > summary.schemas.size()) {
      what = "not every channel and schema";
    } else if (st.attachment_count > summary.attachments.size() ||
               st.metadata_count > summary.metadata.size()) {
      what = "not every attachment and metadata index";
    }
    if (what.empty()) return "";
    return path + ": the summary section holds " + what + "; counted by scanning the data section";
  }

  /// Builds the summary from the data section (files without a usable summary section).
  Result scan(const Reader& reader) {
    Summary s;
    s.profile = summary.profile;
    s.library = summary.library;
    RecordCursor cursor(reader, true);
    ScanEvent ev;
    uint64_t last_chunk = UINT64_MAX;
    while (cursor.next(&ev)) {
      Statistics& st = s.statistics;
      switch (ev.kind) {
        case ScanEvent::Kind::kMessage:
          st.message_start_time = st.message_count
                                      ? std::min(st.message_start_time, ev.message.log_time)
                                      : ev.message.log_time;
          st.message_end_time = std::max(st.message_end_time, ev.message.log_time);
          ++st.message_count;
          ++st.channel_message_counts[ev.message.channel_id];
          if (ev.in_chunk && ev.offset != last_chunk) {
            last_chunk = ev.offset;
            ++st.chunk_count;
          }
          break;
        case ScanEvent::Kind::kAttachment: {
          AttachmentIndex ai;
          ai.offset = ev.offset;
          ai.log_time = ev.attachment->log_time;
          ai.create_time = ev.attachment->create_time;
          ai.data_size = ev.attachment->data.size();
          ai.name = ev.attachment->name;
          ai.media_type = ev.attachment->media_type;
          std::memcpy(&ai.length, map + ev.offset + 1, 8);
          ai.length += kRecordPrefix;
          s.attachments.push_back(std::move(ai));
          break;
        }
        case ScanEvent::Kind::kMetadata: {
          MetadataIndex mi;
          mi.offset = ev.offset;
          std::memcpy(&mi.length, map + ev.offset + 1, 8);
          mi.length += kRecordPrefix;
          mi.name = ev.metadata->name;
          s.metadata.push_back(std::move(mi));
          break;
        }
        default:
          break;
      }
    }
    s.schemas = cursor.schemas();
    s.channels = cursor.channels();
    s.statistics.schema_count = static_cast<uint16_t>(s.schemas.size());
    s.statistics.channel_count = static_cast<uint32_t>(s.channels.size());
    s.statistics.attachment_count = static_cast<uint32_t>(s.attachments.size());
    s.statistics.metadata_count = static_cast<uint32_t>(s.metadata.size());
    s.has_statistics = true;
    summary = std::move(s);
    if (!cursor.error().ok())
      warnings.push_back(cursor.error().message() + " (read up to offset " +
                         std::to_string(cursor.good_offset()) + ")");
    return Result::Ok();
  }
};

Reader::Reader() : impl_(std::make_unique<Impl>()) {}
Reader::~Reader() = default;

Result Reader::open(const std::string& path) {
  impl_ = std::make_unique<Impl>();
  Impl& m = *impl_;
  m.path = path;
  m.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (m.fd < 0) return Result::Error(path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(m.fd, &st) != 0)
    return Result::Error(path + ": cannot stat: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) return Result::Error(path + ": not a regular file");
  m.size = static_cast<uint64_t>(st.st_size);
  if (m.size < sizeof kMagic + kRecordPrefix)
    return Result::Error(path + ": " + std::to_string(m.size) +
                         " bytes: too short for an MCAP file (magic + header)");
  void* p = ::mmap(nullptr, m.size, PROT_READ, MAP_PRIVATE, m.fd, 0);
  if (p == MAP_FAILED) return Result::Error(path + ": cannot map: " + std::strerror(errno));
  m.map = static_cast<const uint8_t*>(p);
  ::madvise(p, m.size, MADV_SEQUENTIAL);
  if (std::memcmp(m.map, kMagic, sizeof kMagic) != 0)
    return Result::Error(path + ": offset 0: not an MCAP file (bad magic)");
  // Header.
  const uint64_t hpos = sizeof kMagic;
  if (m.map[hpos] != static_cast<uint8_t>(Opcode::kHeader))
    return Result::Error(m.at(hpos) + ": expected a Header record, found opcode " +
                         std::to_string(m.map[hpos]));
  uint64_t hlen;
  std::memcpy(&hlen, m.map + hpos + 1, 8);
  if (hlen > m.size - hpos - kRecordPrefix)
    return Result::Error(m.at(hpos) + ": Header record runs past the end of the file");
  In hin(m.map + hpos + kRecordPrefix, hlen);
  m.summary.profile = hin.str();
  m.summary.library = hin.str();
  if (!hin.ok()) return Result::Error(m.at(hpos) + ": Header record is malformed");

  // Footer + trailing magic.
  std::string problem, note;
  const uint64_t data_start = hpos + kRecordPrefix + hlen;
  if (m.size < data_start + kFooterRecord + sizeof kMagic ||
      std::memcmp(m.map + m.size - sizeof kMagic, kMagic, sizeof kMagic) != 0) {
    problem = path +
              ": no footer and trailing magic (the file is truncated: a writer that did not "
              "finish); scanning the data section";
  } else {
    const uint64_t fpos = m.size - sizeof kMagic - kFooterRecord;
    uint64_t flen;
    std::memcpy(&flen, m.map + fpos + 1, 8);
    if (m.map[fpos] != static_cast<uint8_t>(Opcode::kFooter) || flen != 20) {
      problem = m.at(fpos) + ": expected a Footer record before the trailing magic; scanning";
    } else {
      In fin(m.map + fpos + kRecordPrefix, 20);
      const uint64_t summary_start = fin.u64();
      const uint64_t summary_offset_start = fin.u64();
      const uint32_t summary_crc = fin.u32();
      (void)summary_offset_start;
      if (summary_start == 0) {
        // Valid: the summary section is optional (writers that stream, or were told not to).
        note = path + ": the file has no summary section; read by scanning the data section";
      } else if (summary_start < data_start || summary_start > fpos) {
        problem = m.at(fpos) + ": Footer: summary_start " + std::to_string(summary_start) +
                  " is outside the file; scanning";
      } else {
        const uint32_t crc =
            crc32(m.map + summary_start, fpos + kRecordPrefix + 16 - summary_start);
        if (summary_crc != 0 && crc != summary_crc) {
          problem = m.at(summary_start) + ": summary section CRC mismatch (footer states " +
                    hex32(summary_crc) + ", computed " + hex32(crc) + "); scanning";
        } else {
          Result r = m.read_summary(summary_start, fpos);
          if (!r.ok())
            problem = r.message() + "; scanning";
          else
            note = m.incomplete_summary();
        }
      }
    }
  }
  if (!problem.empty()) {
    m.warnings.push_back(problem);
    m.from_scan = true;
    return m.scan(*this);
  }
  if (!note.empty()) {
    // A valid file whose summary leaves something out: the counts, channels, schemas,
    // attachments and metadata come from a scan; the summary's chunk indexes stay for reading.
    m.notes.push_back(note);
    m.from_scan = true;
    std::vector<ChunkIndex> chunks = std::move(m.summary.chunks);
    Result r = m.scan(*this);
    if (m.summary.chunks.empty()) m.summary.chunks = std::move(chunks);
    return r;
  }
  return Result::Ok();
}

const std::string& Reader::path() const {
  return impl_->path;
}
const Summary& Reader::summary() const {
  return impl_->summary;
}
bool Reader::summary_from_scan() const {
  return impl_->from_scan;
}
const std::vector<std::string>& Reader::warnings() const {
  return impl_->warnings;
}
const std::vector<std::string>& Reader::notes() const {
  return impl_->notes;
}
const uint8_t* Reader::data() const {
  return impl_->map;
}
uint64_t Reader::size() const {
  return impl_->size;
}

Result Reader::read_attachment(const AttachmentIndex& index, Attachment* out) const {
  const Impl& m = *impl_;
  if (index.offset > m.size || index.length > m.size - index.offset || index.length < kRecordPrefix)
    return Result::Error(m.at(index.offset) + ": Attachment '" + index.name +
                         "' lies outside the file");
  if (m.map[index.offset] != static_cast<uint8_t>(Opcode::kAttachment))
    return Result::Error(m.at(index.offset) + ": expected an Attachment record");
  uint64_t len;
  std::memcpy(&len, m.map + index.offset + 1, 8);
  if (len != index.length - kRecordPrefix)
    return Result::Error(m.at(index.offset) + ": Attachment length differs from its index");
  const uint8_t* body = m.map + index.offset + kRecordPrefix;
  In in(body, len);
  out->log_time = in.u64();
  out->create_time = in.u64();
  out->name = in.str();
  out->media_type = in.str();
  const uint64_t n = in.u64();
  const uint8_t* d = in.bytes(n);
  const uint64_t crc_at = in.pos();
  const uint32_t stored = in.u32();
  if (!in.ok() || !d) return Result::Error(m.at(index.offset) + ": Attachment is malformed");
  out->data.assign(reinterpret_cast<const char*>(d), n);
  if (stored != 0) {
    const uint32_t crc = crc32(body, crc_at);
    if (crc != stored)
      return Result::Error(m.at(index.offset) + ": Attachment '" + out->name +
                           "': CRC mismatch (stored " + hex32(stored) + ", computed " + hex32(crc) +
                           ")");
  }
  return Result::Ok();
}

Result Reader::read_metadata(const MetadataIndex& index, Metadata* out) const {
  const Impl& m = *impl_;
  if (index.offset > m.size || index.length > m.size - index.offset ||
      index.length < kRecordPrefix ||
      m.map[index.offset] != static_cast<uint8_t>(Opcode::kMetadata))
    return Result::Error(m.at(index.offset) + ": expected a Metadata record '" + index.name + "'");
  In in(m.map + index.offset + kRecordPrefix, index.length - kRecordPrefix);
  if (!parse_metadata(in, out))
    return Result::Error(m.at(index.offset) + ": Metadata record is malformed");
  return Result::Ok();
}

Result Reader::verify() const {
  RecordCursor cursor(*this, true);
  ScanEvent ev;
  while (cursor.next(&ev)) {
  }
  if (!cursor.error().ok()) return cursor.error();
  if (!cursor.reached_data_end())
    return Result::Error(impl_->path + ": offset " + std::to_string(cursor.good_offset()) +
                         ": the data section has no Data End record");
  return Result::Ok();
}

// --- cursor -------------------------------------------------------------------------------

/// One chunk decoded: decompressed (or pointing into the map), its CRC checked, and the CRC of
/// the whole record (for the data section CRC).
struct DecodedChunk {
  uint64_t offset = 0;
  std::vector<uint8_t> buffer;
  detail::Decompressor decompressor;
  const uint8_t* records = nullptr;
  uint64_t records_size = 0;
  uint32_t record_crc = 0;
  std::string error;

  /// `map`: the file; the record at `offset` is known to be complete.
  void decode(const uint8_t* map, bool check_crcs) {
    error.clear();
    uint64_t len;
    std::memcpy(&len, map + offset + 1, 8);
    const uint8_t* body = map + offset + kRecordPrefix;
    In in(body, len);
    in.u64();
    in.u64();
    const uint64_t usize = in.u64();
    const uint32_t ucrc = in.u32();
    const std::string compression = in.str();
    const uint64_t csize = in.u64();
    const uint8_t* cdata = in.bytes(csize);
    if (!in.ok() || !cdata) {
      error = "Chunk record is malformed";
      return;
    }
    if (compression.empty()) {
      if (usize != csize) {
        error = "Chunk: uncompressed_size " + std::to_string(usize) +
                " differs from the records' size " + std::to_string(csize);
        return;
      }
      records = cdata;
    } else {
      std::string e;
      if (!decompressor.decompress(compression, cdata, csize, usize, buffer, e)) {
        error = "Chunk: " + e;
        return;
      }
      records = buffer.data();
    }
    records_size = usize;
    if (check_crcs && ucrc != 0) {
      const uint32_t crc = crc32(records, records_size);
      if (crc != ucrc) {
        error = "Chunk: uncompressed CRC mismatch (stored " + hex32(ucrc) + ", computed " +
                hex32(crc) + ")";
        return;
      }
    }
    if (check_crcs) record_crc = crc32(map + offset, kRecordPrefix + len);
  }
};

struct RecordCursor::Impl {
  const Reader::Impl& r;
  std::unique_ptr<DecodedChunk> current;
  bool check_crcs;
  uint64_t pos = 0;  // next top-level record
  uint64_t good = 0;
  uint32_t data_crc = 0;
  uint64_t crc_pos = 0;  // data_crc covers [0, crc_pos)
  bool done = false, data_end = false;
  Result error;

  // The open chunk.
  bool in_chunk = false;
  uint64_t chunk_offset = 0, chunk_end_pos = 0;
  const uint8_t* records = nullptr;
  uint64_t records_size = 0, rpos = 0;

  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  Attachment attachment;
  Metadata metadata;

  Impl(const Reader::Impl& reader, bool crcs) : r(reader), check_crcs(crcs) {
    pos = sizeof kMagic;
    uint64_t hlen;
    std::memcpy(&hlen, r.map + pos + 1, 8);
    pos += kRecordPrefix + hlen;
    good = pos;
  }

  bool fail(uint64_t offset, const std::string& what) {
    error = Result::Error(r.at(offset) + ": " + what);
    done = true;
    in_chunk = false;
    return false;
  }

  void advance_crc(uint64_t to) {
    if (check_crcs && to > crc_pos)
      data_crc = crc32_update(data_crc, r.map + crc_pos, to - crc_pos);
    crc_pos = std::max(crc_pos, to);
  }

  /// A record inside the open chunk; false when the chunk is exhausted.
  bool next_in_chunk(ScanEvent* ev, bool* produced) {
    *produced = false;
    if (rpos >= records_size) {
      in_chunk = false;
      good = chunk_end_pos;
      ev->kind = ScanEvent::Kind::kChunkEnd;
      ev->offset = chunk_offset;
      ev->in_chunk = true;
      *produced = true;
      return true;
    }
    const std::string where = "Chunk (record at chunk offset " + std::to_string(rpos) + ")";
    if (records_size - rpos < kRecordPrefix) return fail(chunk_offset, where + " is cut short");
    const uint8_t op = records[rpos];
    uint64_t len;
    std::memcpy(&len, records + rpos + 1, 8);
    if (len > records_size - rpos - kRecordPrefix)
      return fail(chunk_offset, where + ": " + opcode_name(op) + " runs past the chunk's end");
    In in(records + rpos + kRecordPrefix, len);
    const uint64_t record_at = rpos;
    rpos += kRecordPrefix + len;
    ev->offset = chunk_offset;
    ev->in_chunk = true;
    switch (static_cast<Opcode>(op)) {
      case Opcode::kSchema: {
        Schema s;
        if (!parse_schema(in, &s)) return fail(chunk_offset, where + ": malformed Schema");
        if (s.id == 0) return true;
        auto& slot = schemas[s.id];
        slot = std::move(s);
        ev->kind = ScanEvent::Kind::kSchema;
        ev->schema = &slot;
        *produced = true;
        return true;
      }
      case Opcode::kChannel: {
        Channel c;
        if (!parse_channel(in, &c)) return fail(chunk_offset, where + ": malformed Channel");
        auto& slot = channels[c.id];
        slot = std::move(c);
        ev->kind = ScanEvent::Kind::kChannel;
        ev->channel = &slot;
        *produced = true;
        return true;
      }
      case Opcode::kMessage: {
        if (len < 22) return fail(chunk_offset, where + ": Message shorter than its fields");
        MessageView& m = ev->message;
        m.channel_id = in.u16();
        m.sequence = in.u32();
        m.log_time = in.u64();
        m.publish_time = in.u64();
        m.data = records + record_at + kRecordPrefix + 22;
        m.size = len - 22;
        if (!channels.count(m.channel_id))
          return fail(chunk_offset, where + ": Message on channel " + std::to_string(m.channel_id) +
                                        " before its Channel record");
        ev->kind = ScanEvent::Kind::kMessage;
        *produced = true;
        return true;
      }
      default:
        return true;  // unknown records are skipped
    }
  }

  bool next(ScanEvent* ev) {
    while (!done) {
      if (in_chunk) {
        bool produced = false;
        if (!next_in_chunk(ev, &produced)) return false;
        if (produced) return true;
        continue;
      }
      const uint64_t at = pos;
      if (at == r.size) {
        done = true;
        return fail(at, "the file ends without a Data End record (truncated)");
      }
      if (r.size - at < kRecordPrefix)
        return fail(at, "record header cut short by the end of the file (truncated)");
      const uint8_t op = r.map[at];
      uint64_t len;
      std::memcpy(&len, r.map + at + 1, 8);
      if (op == 0) return fail(at, "opcode 0 is not a record (zeroes where a record should start)");
      if (len > r.size - at - kRecordPrefix)
        return fail(at, std::string(opcode_name(op)) + " record of " + std::to_string(len) +
                            " bytes runs past the end of the file (size " + std::to_string(r.size) +
                            "): truncated");
      const uint8_t* body = r.map + at + kRecordPrefix;
      In in(body, len);
      const uint64_t end = at + kRecordPrefix + len;
      switch (static_cast<Opcode>(op)) {
        case Opcode::kDataEnd: {
          const uint32_t stored = in.u32();
          if (!in.ok()) return fail(at, "Data End record is malformed");
          advance_crc(at);
          if (check_crcs && stored != 0 && stored != data_crc)
            return fail(at, "data section CRC mismatch (Data End states " + hex32(stored) +
                                ", computed " + hex32(data_crc) + ")");
          good = end;
          done = true;
          data_end = true;
          return false;
        }
        case Opcode::kFooter:
        case Opcode::kChunkIndex:
        case Opcode::kAttachmentIndex:
        case Opcode::kStatistics:
        case Opcode::kMetadataIndex:
        case Opcode::kSummaryOffset:
          // A summary record without Data End: the data section ended before it.
          done = true;
          return false;
        case Opcode::kChunk: {
          if (!current) current = std::make_unique<DecodedChunk>();
          current->offset = at;
          current->decode(r.map, check_crcs);
          DecodedChunk* d = current.get();
          if (!d->error.empty()) return fail(at, d->error);
          if (check_crcs) {
            advance_crc(at);
            data_crc = static_cast<uint32_t>(
                ::crc32_combine(data_crc, d->record_crc, static_cast<z_off_t>(end - at)));
            crc_pos = end;
          }
          records = d->records;
          records_size = d->records_size;
          in_chunk = true;
          chunk_offset = at;
          chunk_end_pos = end;
          rpos = 0;
          pos = end;
          continue;
        }
        case Opcode::kSchema: {
          Schema s;
          if (!parse_schema(in, &s)) return fail(at, "malformed Schema record");
          advance_crc(end);
          pos = good = end;
          if (s.id == 0) continue;
          auto& slot = schemas[s.id];
          slot = std::move(s);
          ev->kind = ScanEvent::Kind::kSchema;
          ev->schema = &slot;
          ev->offset = at;
          ev->in_chunk = false;
          return true;
        }
        case Opcode::kChannel: {
          Channel c;
          if (!parse_channel(in, &c)) return fail(at, "malformed Channel record");
          advance_crc(end);
          pos = good = end;
          auto& slot = channels[c.id];
          slot = std::move(c);
          ev->kind = ScanEvent::Kind::kChannel;
          ev->channel = &slot;
          ev->offset = at;
          ev->in_chunk = false;
          return true;
        }
        case Opcode::kMessage: {
          if (len < 22) return fail(at, "Message record shorter than its fields");
          MessageView& m = ev->message;
          m.channel_id = in.u16();
          m.sequence = in.u32();
          m.log_time = in.u64();
          m.publish_time = in.u64();
          m.data = body + 22;
          m.size = len - 22;
          if (!channels.count(m.channel_id))
            return fail(at, "Message on channel " + std::to_string(m.channel_id) +
                                " before its Channel record");
          advance_crc(end);
          pos = good = end;
          ev->kind = ScanEvent::Kind::kMessage;
          ev->offset = at;
          ev->in_chunk = false;
          return true;
        }
        case Opcode::kAttachment: {
          attachment.log_time = in.u64();
          attachment.create_time = in.u64();
          attachment.name = in.str();
          attachment.media_type = in.str();
          const uint64_t n = in.u64();
          const uint8_t* d = in.bytes(n);
          const uint64_t crc_at = in.pos();
          const uint32_t stored = in.u32();
          if (!in.ok() || !d) return fail(at, "Attachment record is malformed");
          if (check_crcs && stored != 0) {
            const uint32_t crc = crc32(body, crc_at);
            if (crc != stored)
              return fail(at, "Attachment '" + attachment.name + "': CRC mismatch (stored " +
                                  hex32(stored) + ", computed " + hex32(crc) + ")");
          }
          attachment.data.assign(reinterpret_cast<const char*>(d), n);
          advance_crc(end);
          pos = good = end;
          ev->kind = ScanEvent::Kind::kAttachment;
          ev->attachment = &attachment;
          ev->offset = at;
          ev->in_chunk = false;
          return true;
        }
        case Opcode::kMetadata: {
          if (!parse_metadata(in, &metadata)) return fail(at, "Metadata record is malformed");
          advance_crc(end);
          pos = good = end;
          ev->kind = ScanEvent::Kind::kMetadata;
          ev->metadata = &metadata;
          ev->offset = at;
          ev->in_chunk = false;
          return true;
        }
        default:
          // Message Index and unknown records: skipped.
          advance_crc(end);
          pos = good = end;
          continue;
      }
    }
    return false;
  }
};

RecordCursor::RecordCursor(const Reader& reader, bool check_crcs)
    : impl_(std::make_unique<Impl>(*reader.impl_, check_crcs)) {}
RecordCursor::~RecordCursor() = default;

bool RecordCursor::next(ScanEvent* event) {
  return impl_->next(event);
}

bool RecordCursor::next_message(MessageView* message) {
  ScanEvent ev;
  while (impl_->next(&ev)) {
    if (ev.kind == ScanEvent::Kind::kMessage) {
      *message = ev.message;
      return true;
    }
  }
  return false;
}

const Result& RecordCursor::error() const {
  return impl_->error;
}
uint64_t RecordCursor::good_offset() const {
  return impl_->good;
}
bool RecordCursor::reached_data_end() const {
  return impl_->data_end;
}
const std::map<uint16_t, Schema>& RecordCursor::schemas() const {
  return impl_->schemas;
}
const std::map<uint16_t, Channel>& RecordCursor::channels() const {
  return impl_->channels;
}

}  // namespace affordflow::mcap
