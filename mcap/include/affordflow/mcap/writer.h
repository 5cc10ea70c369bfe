// MCAP writer: streamed, chunked, indexed files with a summary section.
//
// Memory is bounded by the chunk size: messages collect in one uncompressed chunk buffer, which
// is compressed and written (with its message indexes) once it holds `chunk_size` bytes. Schemas
// and channels are written into the chunk that first needs them, so every chunk on disk can be
// decoded with what precedes it (see recover.h).
//
// Disk full: the writer keeps `tail_reserve` bytes of disk allocated past the end of the data
// (fallocate, file size unchanged). When the next chunk cannot get its space, the chunk is
// dropped, the write returns an error naming the file and offset, and the file is finished in
// the reserved space: a valid MCAP file holding every message up to the last complete chunk.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "affordflow/mcap/format.h"

namespace affordflow::mcap {

/// The file a writer appends to (an interface so tests can simulate a full disk).
class OutputFile {
 public:
  virtual ~OutputFile() = default;
  /// Appends all `size` bytes; false with `error` (e.g. "No space left on device") otherwise.
  virtual bool write(const uint8_t* data, size_t size, std::string& error) = 0;
  /// Allocates disk blocks for [offset, offset + length) without changing the file size.
  /// 0 on success, else an errno value (ENOSPC: the disk is full; EOPNOTSUPP: not supported).
  virtual int reserve(uint64_t offset, uint64_t length) = 0;
  /// Sets the file size (drops a partial write, releases reserved blocks past the end).
  virtual bool truncate(uint64_t size, std::string& error) = 0;
  virtual bool close(std::string& error) = 0;
};

/// A POSIX file created (or truncated) at `path`; nullptr with `error` when it cannot be opened.
std::unique_ptr<OutputFile> open_output_file(const std::string& path, std::string& error);

struct WriterOptions {
  std::string profile = "ros2";
  std::string library = "affordflow";
  std::string compression = "zstd";  ///< "zstd", "lz4" or "" (none)
  int compression_level = 1;         ///< zstd level (1 fast ... 19); lz4: 0 fast, 3+ HC
  uint64_t chunk_size = 4 << 20;     ///< uncompressed bytes of records per chunk
  uint64_t tail_reserve = 1 << 20;   ///< disk kept allocated for the summary (see above)
};

class Writer {
 public:
  Writer();
  ~Writer();  ///< closes the file if still open (errors are lost: call close())
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  Result open(const std::string& path, const WriterOptions& options = {});
  /// Writes to an already opened file; `name` is used in messages.
  Result open(std::unique_ptr<OutputFile> file, const std::string& name,
              const WriterOptions& options = {});

  /// A schema id (>= 1); the same (name, encoding, data) gives the same id.
  uint16_t add_schema(const std::string& name, const std::string& encoding,
                      const std::string& data);
  /// A channel id; the same (schema, topic, encoding, metadata) gives the same id.
  uint16_t add_channel(uint16_t schema_id, const std::string& topic,
                       const std::string& message_encoding, const KeyValues& metadata = {});
  /// Copies the message into the current chunk. Errors are sticky: after a failure every call
  /// returns it and the file already holds a valid recording up to the failure.
  Result write(const MessageView& message);
  Result write(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
               const void* data, size_t size);
  Result attach(const Attachment& attachment);
  Result add_metadata(const Metadata& metadata);
  /// Flushes the last chunk, writes the summary and footer. Idempotent.
  Result close();

  bool is_open() const;
  const std::string& name() const;
  uint64_t message_count() const;  ///< messages on disk or in the open chunk
  uint64_t file_size() const;      ///< bytes written so far

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace affordflow::mcap
