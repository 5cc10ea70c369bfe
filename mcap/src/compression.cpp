#include "compression.h"

#include <lz4frame.h>
#include <zstd.h>

#include <new>

namespace affordflow::mcap::detail {

bool known_compression(const std::string& name) {
  return name.empty() || name == "zstd" || name == "lz4";
}

struct Compressor::State {
  ZSTD_CCtx* zstd = nullptr;
  ~State() {
    if (zstd) ZSTD_freeCCtx(zstd);
  }
};

Compressor::Compressor(const std::string& name, int level)
    : name_(name), level_(level), state_(std::make_unique<State>()) {
  if (name_ == "zstd") state_->zstd = ZSTD_createCCtx();
}

Compressor::~Compressor() = default;

bool Compressor::compress(const uint8_t* data, size_t size, std::vector<uint8_t>& out,
                          std::string& error) {
  if (name_ == "zstd") {
    if (!state_->zstd) {
      error = "zstd: cannot create a compression context";
      return false;
    }
    out.resize(ZSTD_compressBound(size));
    const size_t n = ZSTD_compressCCtx(state_->zstd, out.data(), out.size(), data, size, level_);
    if (ZSTD_isError(n)) {
      error = std::string("zstd: ") + ZSTD_getErrorName(n);
      return false;
    }
    out.resize(n);
    return true;
  }
  if (name_ == "lz4") {
    LZ4F_preferences_t prefs = LZ4F_INIT_PREFERENCES;
    prefs.compressionLevel = level_;
    prefs.frameInfo.contentSize = size;
    out.resize(LZ4F_compressFrameBound(size, &prefs));
    const size_t n = LZ4F_compressFrame(out.data(), out.size(), data, size, &prefs);
    if (LZ4F_isError(n)) {
      error = std::string("lz4: ") + LZ4F_getErrorName(n);
      return false;
    }
    out.resize(n);
    return true;
  }
  out.assign(data, data + size);
  return true;
}

struct Decompressor::State {
  ZSTD_DCtx* zstd = nullptr;
  LZ4F_dctx* lz4 = nullptr;
  ~State() {
    if (zstd) ZSTD_freeDCtx(zstd);
    if (lz4) LZ4F_freeDecompressionContext(lz4);
  }
};

Decompressor::Decompressor() : state_(std::make_unique<State>()) {}
Decompressor::~Decompressor() = default;

bool Decompressor::decompress(const std::string& name, const uint8_t* data, size_t size,
                              uint64_t expected, std::vector<uint8_t>& out, std::string& error) {
  // The size comes from the file: refuse absurd values before allocating.
  constexpr uint64_t kMaxChunk = uint64_t{1} << 32;  // 4 GiB
  if (expected > kMaxChunk) {
    error = "uncompressed size " + std::to_string(expected) + " is implausible";
    return false;
  }
  // Nor more than the compressed bytes can expand to: zstd at most about 32768 times (a 128 KiB
  // RLE block in 4 bytes), LZ4 about 255 times, uncompressed not at all. A chunk that says more
  // lies, and allocating (and zeroing) what it says would take the memory first.
  const long double most = name == "zstd"  ? 32768.0L * size + (1 << 20)
                           : name == "lz4" ? 256.0L * size + (64 << 10)
                                           : static_cast<long double>(size);
  if (static_cast<long double>(expected) > most) {
    error = "uncompressed size " + std::to_string(expected) + " is more than " +
            std::to_string(size) + " bytes of " + (name.empty() ? "uncompressed data" : name) +
            " can hold";
    return false;
  }
  if (name == "zstd") {
    // A frame that states its size must state the chunk's (checked before allocating).
    const unsigned long long stated = ZSTD_getFrameContentSize(data, size);
    if (stated == ZSTD_CONTENTSIZE_ERROR) {
      error = "zstd: not a zstd frame";
      return false;
    }
    if (stated != ZSTD_CONTENTSIZE_UNKNOWN && stated != expected) {
      error = "zstd: the frame holds " + std::to_string(stated) + " bytes, the chunk states " +
              std::to_string(expected);
      return false;
    }
  }
  try {
    out.resize(expected);
  } catch (const std::bad_alloc&) {
    error = "cannot allocate " + std::to_string(expected) + " bytes for the chunk";
    return false;
  }
  if (name == "zstd") {
    if (!state_->zstd) state_->zstd = ZSTD_createDCtx();
    const size_t n = ZSTD_decompressDCtx(state_->zstd, out.data(), out.size(), data, size);
    if (ZSTD_isError(n)) {
      error = std::string("zstd: ") + ZSTD_getErrorName(n);
      return false;
    }
    if (n != expected) {
      error = "zstd: " + std::to_string(n) + " bytes decompressed, the chunk states " +
              std::to_string(expected);
      return false;
    }
    return true;
  }
  if (name == "lz4") {
    if (!state_->lz4 && LZ4F_isError(LZ4F_createDecompressionContext(&state_->lz4, LZ4F_VERSION))) {
      error = "lz4: cannot create a decompression context";
      return false;
    }
    LZ4F_resetDecompressionContext(state_->lz4);
    size_t in_pos = 0, out_pos = 0;
    while (true) {
      size_t in_n = size - in_pos, out_n = out.size() - out_pos;
      const size_t hint =
          LZ4F_decompress(state_->lz4, out.data() + out_pos, &out_n, data + in_pos, &in_n, nullptr);
      if (LZ4F_isError(hint)) {
        error = std::string("lz4: ") + LZ4F_getErrorName(hint);
        return false;
      }
      in_pos += in_n;
      out_pos += out_n;
      if (hint == 0) break;  // frame complete
      if (in_n == 0 && out_n == 0) {
        error = in_pos >= size ? "lz4: the frame is truncated"
                               : "lz4: more data than the chunk states (" +
                                     std::to_string(expected) + " bytes)";
        return false;
      }
    }
    if (out_pos != expected) {
      error = "lz4: " + std::to_string(out_pos) + " bytes decompressed, the chunk states " +
              std::to_string(expected);
      return false;
    }
    return true;
  }
  if (name.empty()) {
    if (size != expected) {
      error = "uncompressed chunk of " + std::to_string(size) + " bytes states " +
              std::to_string(expected);
      return false;
    }
    out.assign(data, data + size);
    return true;
  }
  error = "unsupported compression '" + name + "'";
  return false;
}

}  // namespace affordflow::mcap::detail
