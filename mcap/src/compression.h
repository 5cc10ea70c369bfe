// Chunk compression (internal): "zstd" (libzstd), "lz4" (LZ4 frame format, liblz4), "" (none).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace affordflow::mcap::detail {

/// True for "", "zstd" and "lz4".
bool known_compression(const std::string& name);

/// Reusable compression state for one codec (one per writer; not thread-safe).
class Compressor {
 public:
  Compressor(const std::string& name, int level);
  ~Compressor();
  Compressor(const Compressor&) = delete;
  Compressor& operator=(const Compressor&) = delete;
  /// Compresses `size` bytes into `out` (resized); false with `error` set on failure.
  bool compress(const uint8_t* data, size_t size, std::vector<uint8_t>& out, std::string& error);

 private:
  struct State;
  std::string name_;
  int level_;
  std::unique_ptr<State> state_;
};

/// Reusable decompression state (one per reader cursor).
class Decompressor {
 public:
  Decompressor();
  ~Decompressor();
  Decompressor(const Decompressor&) = delete;
  Decompressor& operator=(const Decompressor&) = delete;
  /// Decompresses exactly `expected` bytes; an error when the stream is corrupt or of another
  /// size.
  bool decompress(const std::string& name, const uint8_t* data, size_t size, uint64_t expected,
                  std::vector<uint8_t>& out, std::string& error);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace affordflow::mcap::detail
