// MCAP reader: the summary (from the summary section, else from a linear scan), attachments,
// metadata, and the records of the data section in file order.
//
// The file is memory-mapped. Every length is bounds-checked against the file; CRCs are checked
// where the file states them (chunks: uncompressed_crc; attachments: crc; summary: the footer's
// summary_crc; data section: the Data End record's data_section_crc, on a full linear pass).
// Errors name the file, the byte offset and the record: "f.mcap: offset 1234: Chunk: ...".
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "affordflow/mcap/format.h"

namespace affordflow::mcap {

class Reader {
 public:
  Reader();
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// Maps the file, checks the magic and header, then reads the footer and summary section.
  /// A file without a usable summary (truncated, killed writer) is scanned linearly instead:
  /// open() then succeeds with summary_from_scan() true and the problem in warnings().
  Result open(const std::string& path);

  const std::string& path() const;
  const Summary& summary() const;
  bool summary_from_scan() const;
  const std::vector<std::string>& warnings() const;
  /// How a valid file was read when its summary section is absent or leaves something out
  /// (counted by a scan instead); unlike warnings, not a sign of damage.
  const std::vector<std::string>& notes() const;
  const uint8_t* data() const;
  uint64_t size() const;

  /// Reads an attachment and checks its CRC.
  Result read_attachment(const AttachmentIndex& index, Attachment* out) const;
  Result read_metadata(const MetadataIndex& index, Metadata* out) const;
  /// A full pass over the data section: every record, every chunk CRC, the data section CRC.
  Result verify() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  friend class RecordCursor;
};

/// One record of the data section as a cursor hands it out. Pointers are valid until the next
/// call on the cursor.
struct ScanEvent {
  enum class Kind { kSchema, kChannel, kMessage, kAttachment, kMetadata, kChunkEnd };
  Kind kind = Kind::kMessage;
  uint64_t offset = 0;  ///< file offset of the top-level record (the chunk for records in one)
  bool in_chunk = false;
  const Schema* schema = nullptr;
  const Channel* channel = nullptr;
  MessageView message;
  const Attachment* attachment = nullptr;
  const Metadata* metadata = nullptr;
};

/// Walks the data section in file order, decompressing chunks one at a time (memory: one
/// chunk). Stops at Data End (checking the data section CRC) or at the first error.
class RecordCursor {
 public:
  explicit RecordCursor(const Reader& reader, bool check_crcs = true);
  ~RecordCursor();
  RecordCursor(const RecordCursor&) = delete;
  RecordCursor& operator=(const RecordCursor&) = delete;

  /// The next record; false at the end of the data (error().ok()) or on an error.
  bool next(ScanEvent* event);
  /// The next message (other records update channels()/schemas()).
  bool next_message(MessageView* message);
  const Result& error() const;
  /// File offset up to which every top-level record was complete and valid.
  uint64_t good_offset() const;
  /// True once Data End was reached.
  bool reached_data_end() const;
  const std::map<uint16_t, Schema>& schemas() const;
  const std::map<uint16_t, Channel>& channels() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace affordflow::mcap
