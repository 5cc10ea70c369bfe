// Little-endian serialisation helpers of the MCAP records (internal).
#pragma once

#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace affordflow::mcap::detail {

/// Appends MCAP primitives to a byte vector.
class Out {
 public:
  explicit Out(std::vector<uint8_t>& buf) : b_(buf) {}
  void u8(uint8_t v) { b_.push_back(v); }
  void u16(uint16_t v) { raw(&v, 2); }
  void u32(uint32_t v) { raw(&v, 4); }
  void u64(uint64_t v) { raw(&v, 8); }
  void raw(const void* p, size_t n) {
    const auto* c = static_cast<const uint8_t*>(p);
    b_.insert(b_.end(), c, c + n);
  }
  void str(std::string_view s) {
    u32(static_cast<uint32_t>(s.size()));
    raw(s.data(), s.size());
  }
  void string_map(const std::map<std::string, std::string>& m) {
    const size_t at = begin_length32();
    for (const auto& [k, v] : m) {
      str(k);
      str(v);
    }
    end_length32(at);
  }
  void u16_u64_map(const std::map<uint16_t, uint64_t>& m) {
    u32(static_cast<uint32_t>(m.size() * 10));
    for (const auto& [k, v] : m) {
      u16(k);
      u64(v);
    }
  }
  /// Starts a record: opcode + a length patched by end_record().
  size_t begin_record(uint8_t opcode) {
    u8(opcode);
    const size_t at = b_.size();
    u64(0);
    return at;
  }
  void end_record(size_t at) {
    const uint64_t len = b_.size() - at - 8;
    std::memcpy(b_.data() + at, &len, 8);
  }
  size_t begin_length32() {
    const size_t at = b_.size();
    u32(0);
    return at;
  }
  void end_length32(size_t at) {
    const uint32_t len = static_cast<uint32_t>(b_.size() - at - 4);
    std::memcpy(b_.data() + at, &len, 4);
  }
  size_t size() const { return b_.size(); }

 private:
  std::vector<uint8_t>& b_;
};

/// Reads MCAP primitives from a bounded span; every read checks the bounds, and a failed read
/// leaves the parser failed (ok() false) so a caller checks once at the end.
class In {
 public:
  In(const uint8_t* p, uint64_t n) : p_(p), n_(n) {}
  bool ok() const { return ok_; }
  uint64_t pos() const { return pos_; }
  uint64_t left() const { return ok_ ? n_ - pos_ : 0; }
  bool need(uint64_t k) {
    if (!ok_ || k > n_ - pos_) return ok_ = false;
    return true;
  }
  uint8_t u8() { return need(1) ? p_[pos_++] : 0; }
  uint16_t u16() { return fixed<uint16_t>(); }
  uint32_t u32() { return fixed<uint32_t>(); }
  uint64_t u64() { return fixed<uint64_t>(); }
  std::string str() {
    const uint32_t len = u32();
    if (!need(len)) return {};
    std::string s(reinterpret_cast<const char*>(p_ + pos_), len);
    pos_ += len;
    return s;
  }
  /// A span of `len` bytes (nullptr when it does not fit).
  const uint8_t* bytes(uint64_t len) {
    if (!need(len)) return nullptr;
    const uint8_t* at = p_ + pos_;
    pos_ += len;
    return at;
  }
  std::map<std::string, std::string> string_map() {
    std::map<std::string, std::string> m;
    const uint32_t len = u32();
    if (!need(len)) return m;
    In sub(p_ + pos_, len);
    pos_ += len;
    while (sub.ok() && sub.left() > 0) {
      std::string k = sub.str();
      std::string v = sub.str();
      if (sub.ok()) m[std::move(k)] = std::move(v);
    }
    if (!sub.ok()) ok_ = false;
    return m;
  }
  std::map<uint16_t, uint64_t> u16_u64_map() {
    std::map<uint16_t, uint64_t> m;
    const uint32_t len = u32();
    if (!need(len) || len % 10 != 0) {
      ok_ = false;
      return m;
    }
    In sub(p_ + pos_, len);
    pos_ += len;
    while (sub.left() > 0) {
      const uint16_t k = sub.u16();
      m[k] = sub.u64();
    }
    return m;
  }

 private:
  template <class T>
  T fixed() {
    T v{};
    if (need(sizeof(T))) {
      std::memcpy(&v, p_ + pos_, sizeof(T));
      pos_ += sizeof(T);
    }
    return v;
  }
  const uint8_t* p_;
  uint64_t n_;
  uint64_t pos_ = 0;
  bool ok_ = true;
};

inline std::string hex32(uint32_t v) {
  static const char* digits = "0123456789abcdef";
  std::string s = "0x00000000";
  for (int i = 0; i < 8; ++i) s[9 - i] = digits[(v >> (4 * i)) & 0xF];
  return s;
}

}  // namespace affordflow::mcap::detail
