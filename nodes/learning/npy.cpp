#include "learning/npy.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

namespace affordflow::learning {

static_assert(std::endian::native == std::endian::little, "npy files are written little-endian");

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[] = "\x93NUMPY";

/// The whole file's bytes: magic, version 1.0, header length, header padded to 64 bytes, data.
std::vector<char> npy_bytes(const Eigen::MatrixXd& m) {
  std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (" +
                       std::to_string(m.rows()) + ", " + std::to_string(m.cols()) + "), }";
  const size_t unpadded = 6 + 2 + 2 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header += '\n';
  std::vector<char> out(kMagic, kMagic + 6);
  out.reserve(16 + header.size() + sizeof(double) * static_cast<size_t>(m.size()));
  out.push_back(1);
  out.push_back(0);
  const auto len = static_cast<uint16_t>(header.size());
  out.push_back(static_cast<char>(len & 0xFF));
  out.push_back(static_cast<char>(len >> 8));
  out.insert(out.end(), header.begin(), header.end());
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm = m;
  const char* data = reinterpret_cast<const char*>(rm.data());
  out.insert(out.end(), data, data + sizeof(double) * static_cast<size_t>(rm.size()));
  return out;
}

uLong crc32_of_more(uLong crc, const char* data, uint64_t size) {
  while (size > 0) {
    const auto chunk = static_cast<uInt>(std::min<uint64_t>(size, 1u << 30));
    crc = crc32(crc, reinterpret_cast<const Bytef*>(data), chunk);
    data += chunk;
    size -= chunk;
  }
  return crc;
}

uint32_t crc_of(const char* data, size_t size) {
  return static_cast<uint32_t>(crc32_of_more(crc32(0L, Z_NULL, 0), data, size));
}

/// A Python tuple of non-negative integers as NumPy writes shapes: "()", "(5,)", "(3, 4)";
/// whitespace around elements, a trailing comma; no empty elements, no "(5)".
bool parse_shape(const std::string& text, std::vector<uint64_t>* dims) {
  if (text.size() < 2 || text.front() != '(' || text.back() != ')') return false;
  const std::string inner = text.substr(1, text.size() - 2);
  std::vector<std::string> parts;
  size_t start = 0;
  for (;;) {
    const size_t comma = inner.find(',', start);
    parts.push_back(
        inner.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  const auto trim = [](std::string s) {
    const size_t a = s.find_first_not_of(" \t");
    if (a == std::string::npos) return std::string();
    return s.substr(a, s.find_last_not_of(" \t") - a + 1);
  };
  for (auto& p : parts) p = trim(p);
  if (parts.size() == 1 && parts[0].empty()) return true;  // "()"
  // A trailing comma leaves one empty last part; "(5)" (no comma) is not a tuple.
  if (parts.size() >= 2 && parts.back().empty())
    parts.pop_back();
  else if (parts.size() == 1)
    return false;
  for (const auto& p : parts) {
    if (p.empty() || p.size() > 15 || p.find_first_not_of("0123456789") != std::string::npos)
      return false;
    dims->push_back(std::stoull(p));
  }
  return true;
}

/// The value text after `'key':` in a header dict, up to the next top-level comma or brace.
bool header_value(const std::string& h, const std::string& key, std::string* out) {
  const std::string k = "'" + key + "':";
  const size_t a = h.find(k);
  if (a == std::string::npos) return false;
  size_t i = a + k.size();
  while (i < h.size() && h[i] == ' ') ++i;
  size_t j = i;
  int depth = 0;
  for (; j < h.size(); ++j) {
    if (h[j] == '(') ++depth;
    if (h[j] == ')') --depth;
    if (depth == 0 && (h[j] == ',' || h[j] == '}')) break;
    if (depth < 0) return false;
  }
  if (j >= h.size()) return false;
  *out = h.substr(i, j - i);
  return true;
}

}  // namespace

std::string write_npy(const std::string& path, const Eigen::MatrixXd& m) {
  const std::vector<char> bytes = npy_bytes(m);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  f.close();
  if (!f) return path + ": cannot write";
  return "";
}

uint32_t npy_crc32(const Eigen::MatrixXd& m) {
  const std::vector<char> bytes = npy_bytes(m);
  return crc_of(bytes.data(), bytes.size());
}

NpyReadResult read_npy(const std::string& path) {
  NpyReadResult r;
  const auto fail = [&](const std::string& what) {
    r.error = path + ": " + what;
    r.matrix.resize(0, 0);
    return r;
  };
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    return fail(fs::exists(path, ec) ? "not a regular file" : "cannot open");
  const uint64_t file_size = fs::file_size(path, ec);
  if (ec) return fail("cannot read its size (" + ec.message() + ")");
  std::ifstream f(path, std::ios::binary);
  if (!f) return fail("cannot open");
  // The header first (bounded: format 1.0 headers are at most 64 KiB), the data only once the
  // header's shape accounts for every byte of the file.
  std::vector<char> bytes(static_cast<size_t>(std::min<uint64_t>(file_size, 12 + 65536)));
  f.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (f.gcount() != static_cast<std::streamsize>(bytes.size())) return fail("read failed");
  if (bytes.size() < 10 || std::memcmp(bytes.data(), kMagic, 6) != 0)
    return fail("not a .npy file (no \\x93NUMPY magic)");
  const int major = static_cast<unsigned char>(bytes[6]);
  size_t header_len = 0, header_start = 0;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) |
                 (static_cast<size_t>(static_cast<unsigned char>(bytes[9])) << 8);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) return fail("truncated header");
    for (int i = 0; i < 4; ++i)
      header_len |= static_cast<size_t>(static_cast<unsigned char>(bytes[8 + i])) << (8 * i);
    header_start = 12;
  } else {
    return fail("unsupported .npy version " + std::to_string(major));
  }
  if (header_len > bytes.size() - header_start) return fail("truncated or oversized header");
  const std::string h(bytes.data() + header_start, header_len);
  std::string descr, order, shape;
  if (!header_value(h, "descr", &descr) || !header_value(h, "fortran_order", &order) ||
      !header_value(h, "shape", &shape))
    return fail("malformed header '" + h + "'");
  if (descr != "'<f8'") return fail("dtype " + descr + ", expected '<f8' (little-endian float64)");
  if (order != "False") return fail("Fortran-ordered array, expected C order");
  std::vector<uint64_t> dims;
  if (!parse_shape(shape, &dims)) return fail("malformed shape " + shape);
  if (dims.size() > 2) return fail("shape " + shape + " is not 0-D, 1-D or 2-D");
  const uint64_t rows = dims.size() == 2 ? dims[0] : 1;
  const uint64_t cols = dims.empty() ? 1 : dims.back();
  const uint64_t data_start = header_start + header_len;
  const uint64_t available = file_size - data_start;
  // Divide before multiplying: a lying shape must not overflow into a plausible size.
  const bool fits = rows == 0 || cols == 0
                        ? available == 0
                        : rows <= available / 8 / cols && rows * cols * 8 == available;
  // An empty array's other dimension is not bounded by the data; Eigen would still walk it.
  if (fits && (rows == 0 || cols == 0) && std::max(rows, cols) > (uint64_t{1} << 16))
    return fail("shape " + shape + ": an empty array with a dimension over 65536");
  if (!fits)
    return fail("shape " + shape + " does not match the " + std::to_string(available) +
                " bytes of data the file holds");
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm(
      static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  uLong crc = crc32(0L, Z_NULL, 0);
  crc = crc32(crc, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(data_start));
  if (available > 0) {
    f.seekg(static_cast<std::streamoff>(data_start));
    f.read(reinterpret_cast<char*>(rm.data()), static_cast<std::streamsize>(available));
    if (f.gcount() != static_cast<std::streamsize>(available)) return fail("read failed");
    crc = crc32_of_more(crc, reinterpret_cast<const char*>(rm.data()), available);
  }
  r.matrix = std::move(rm);
  r.crc32 = static_cast<uint32_t>(crc);
  return r;
}

}  // namespace affordflow::learning
