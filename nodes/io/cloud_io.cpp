// PCD/PLY reading and writing through pcl::PCLPointCloud2, so that any field layout is accepted.
#include "io/cloud_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

// PCL's headers trip -Wshadow; they are not ours to fix.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wshadow"
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#pragma GCC diagnostic pop

namespace affordflow {
namespace {

namespace fs = std::filesystem;

enum class CloudFormat { kUnknown, kPcd, kPly };

CloudFormat format_of(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".pcd") return CloudFormat::kPcd;
  if (ext == ".ply") return CloudFormat::kPly;
  return CloudFormat::kUnknown;
}

size_t field_size(uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::BOOL:
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8:
      return 1;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16:
      return 2;
    case pcl::PCLPointField::INT32:
    case pcl::PCLPointField::UINT32:
    case pcl::PCLPointField::FLOAT32:
      return 4;
    case pcl::PCLPointField::INT64:
    case pcl::PCLPointField::UINT64:
    case pcl::PCLPointField::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

std::string field_list(const pcl::PCLPointCloud2& blob) {
  std::string names;
  for (const auto& f : blob.fields) names += (names.empty() ? "" : " ") + f.name;
  return names.empty() ? "none" : names;
}

/// Checks that every field lies inside a point and that the data holds width*height points.
std::string check_layout(const pcl::PCLPointCloud2& blob) {
  const uint64_t n = static_cast<uint64_t>(blob.width) * blob.height;
  if (n == 0) return "file contains no points";
  const uint64_t step = blob.point_step;
  if (step == 0) return "corrupt header: point size is 0";
  for (const auto& f : blob.fields) {
    const uint64_t count = f.count == 0 ? 1 : f.count;
    const uint64_t size = field_size(f.datatype);
    if (size == 0) continue;  // unknown type: never read
    if (count > step || static_cast<uint64_t>(f.offset) + size * count > step) {
      return "corrupt header: field '" + f.name + "' extends past the " + std::to_string(step) +
             "-byte point";
    }
  }
  if (n > std::numeric_limits<uint64_t>::max() / step || blob.data.size() / step < n) {
    return "corrupt or truncated: header declares " + std::to_string(n) + " points of " +
           std::to_string(step) + " bytes, data holds " + std::to_string(blob.data.size()) +
           " bytes";
  }
  return "";
}

/// A float field located in a point record (float32 or float64 on disk).
struct FloatField {
  size_t offset = 0;
  bool is_double = false;

  float read(const uint8_t* point) const {
    if (is_double) {
      double v;
      std::memcpy(&v, point + offset, sizeof v);
      return static_cast<float>(v);
    }
    float v;
    std::memcpy(&v, point + offset, sizeof v);
    return v;
  }
};

const pcl::PCLPointField* find_field(const pcl::PCLPointCloud2& blob, const std::string& name) {
  for (const auto& f : blob.fields)
    if (f.name == name) return &f;
  return nullptr;
}

/// Locates a float field; returns "" and fills `out`, or an error.
std::string float_field(const pcl::PCLPointField& f, FloatField& out) {
  if (f.datatype != pcl::PCLPointField::FLOAT32 && f.datatype != pcl::PCLPointField::FLOAT64) {
    return "field '" + f.name + "' has datatype " + std::to_string(f.datatype) +
           "; expected float32 or float64";
  }
  out.offset = f.offset;
  out.is_double = f.datatype == pcl::PCLPointField::FLOAT64;
  return "";
}

std::string point_text(float x, float y, float z) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", static_cast<double>(x), static_cast<double>(y),
                static_cast<double>(z));
  return buf;
}

/// Copies a checked PCLPointCloud2 into a PointCloud. Errors are without the path prefix.
std::string convert(const pcl::PCLPointCloud2& blob, bool drop_non_finite, CloudReadResult& r) {
  if (std::string e = check_layout(blob); !e.empty()) return e;

  FloatField xyz[3];
  const char* xyz_names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    const pcl::PCLPointField* f = find_field(blob, xyz_names[k]);
    if (!f)
      return std::string("no '") + xyz_names[k] + "' field (fields: " + field_list(blob) + ")";
    if (std::string e = float_field(*f, xyz[k]); !e.empty()) return e;
  }

  FloatField normal[3];
  const char* normal_names[3] = {"normal_x", "normal_y", "normal_z"};
  int normal_fields = 0;
  for (int k = 0; k < 3; ++k) {
    const pcl::PCLPointField* f = find_field(blob, normal_names[k]);
    if (!f) continue;
    if (std::string e = float_field(*f, normal[k]); !e.empty()) return e;
    ++normal_fields;
  }
  if (normal_fields != 0 && normal_fields != 3) {
    return "incomplete normals: need normal_x, normal_y and normal_z (fields: " + field_list(blob) +
           ")";
  }
  const bool has_normals = normal_fields == 3;

  const pcl::PCLPointField* color = find_field(blob, "rgb");
  if (!color) color = find_field(blob, "rgba");
  if (color && field_size(color->datatype) != 4) {
    return "field '" + color->name + "' has datatype " + std::to_string(color->datatype) +
           "; expected a packed 4-byte colour";
  }

  const size_t n = static_cast<size_t>(blob.width) * blob.height;
  PointCloud& cloud = r.cloud;
  cloud.points.reserve(n);
  if (has_normals) cloud.normals.reserve(n);
  if (color) cloud.rgb.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* point = blob.data.data() + i * blob.point_step;
    const Eigen::Vector3f p(xyz[0].read(point), xyz[1].read(point), xyz[2].read(point));
    if (!p.allFinite()) {
      if (!drop_non_finite) {
        return "point " + std::to_string(i) + " has a non-finite coordinate " +
               point_text(p.x(), p.y(), p.z());
      }
      ++r.dropped_non_finite;
      continue;
    }
    cloud.points.push_back(p);
    if (has_normals) {
      cloud.normals.emplace_back(normal[0].read(point), normal[1].read(point),
                                 normal[2].read(point));
    }
    if (color) {
      uint32_t packed;
      std::memcpy(&packed, point + color->offset, sizeof packed);
      cloud.rgb.push_back(packed & 0x00FFFFFFu);
    }
  }
  if (cloud.points.empty()) {
    return "all " + std::to_string(n) + " points have non-finite coordinates";
  }
  return "";
}

/// The POINTS count of a PCD header, when the header states one (to explain a failed read).
std::optional<long long> pcd_declared_points(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  for (int lines = 0; lines < 64 && std::getline(in, line); ++lines) {
    if (line.rfind("DATA", 0) == 0) break;
    if (line.rfind("POINTS", 0) == 0) {
      long long n = -1;
      if (std::sscanf(line.c_str() + 6, "%lld", &n) == 1) return n;
      return std::nullopt;
    }
  }
  return std::nullopt;
}

/// The file's size and the bytes that follow a header read up to `in`'s position; nullopt when
/// either cannot be told (the header checks then leave the file to PCL).
std::optional<std::pair<uintmax_t, long double>> size_after_header(std::ifstream& in,
                                                                   const std::string& path) {
  std::error_code ec;
  const uintmax_t size = fs::file_size(path, ec);
  const auto pos = in.tellg();
  if (ec || pos < 0 || static_cast<uintmax_t>(pos) > size) return std::nullopt;
  return std::make_pair(size, static_cast<long double>(size - static_cast<uintmax_t>(pos)));
}

/// A count from a header as text: an integer, or in exponent form past what 64 bits hold.
std::string count_text(long double n) {
  if (n >= 0 && n < 1e18L) return std::to_string(static_cast<unsigned long long>(n));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3Lg", n);
  return buf;
}

/// Bytes of one value of a PLY scalar type; 0 for an unknown type.
int ply_type_bytes(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32")
    return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

/// A PLY header's promises against the file's size, before PCL allocates what they say: every
/// element needs at least a byte per property in ASCII (a digit or a separator; two, less the
/// last) and its properties' sizes in binary (a list at least its count). "" when the file can
/// hold what the header promises, or when there is no readable header (PCL reports that).
std::string check_ply_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) return "";
  bool ascii = true;
  struct Element {
    std::string name;
    unsigned long long count = 0;
    unsigned long long min_bytes = 0;  // per element
  };
  std::vector<Element> elements;
  for (int lines = 0; lines < 10000 && std::getline(in, line); ++lines) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "end_header") {
      const auto left = size_after_header(in, path);
      if (!left) return "";
      const long double have = left->second;
      long double need = 0;
      // An element without properties holds no bytes, yet PCL walks its count: a byte each.
      for (const auto& e : elements)
        need += static_cast<long double>(e.count) *
                static_cast<long double>(std::max<unsigned long long>(e.min_bytes, 1));
      if (need > have) {
        std::string what;
        for (const auto& e : elements)
          what += (what.empty() ? "" : ", ") + std::to_string(e.count) + " " + e.name;
        return "the PLY header promises " + what + " (at least " + count_text(need) +
               " bytes of data), the file holds " +
               std::to_string(static_cast<unsigned long long>(have));
      }
      return "";
    }
    if (key == "format") {
      std::string f;
      words >> f;
      ascii = f == "ascii";
    } else if (key == "element") {
      Element e;
      words >> e.name >> e.count;
      if (!words) return "";
      elements.push_back(e);
    } else if (key == "property" && !elements.empty()) {
      std::string type;
      words >> type;
      int bytes = 0;
      if (type == "list") {
        // PCL's reader asserts (aborting the process) on a list among a vertex's properties.
        if (elements.back().name == "vertex")
          return "the PLY header has a list property in the vertex element (not a cloud or mesh "
                 "PCL reads)";
        std::string count_type;
        words >> count_type;
        bytes = ply_type_bytes(count_type);
      } else {
        bytes = ply_type_bytes(type);
      }
      elements.back().min_bytes += ascii ? 1 : static_cast<unsigned long long>(bytes);
    }
  }
  // PCL's parser walks the elements of a header that never ends.
  if (!elements.empty()) return "the PLY header has no end_header line";
  return "";
}

/// A PCD header's point count against the file's size, before PCL allocates it. Keys are
/// matched as PCL's readHeader matches them (by prefix: "FIELDSX" is FIELDS), and PCL sizes the
/// cloud at each POINTS line (points x the SIZE x COUNT bytes so far), so every POINTS line is
/// checked: no more than 100 times the file (LZF data expands about that much at most). At DATA,
/// ASCII data needs at least a digit per value and a separator between two; binary the points'
/// bytes; compressed data a hundredth. "" when the file can hold them, or when the header cannot
/// be read (PCL reports that).
std::string check_pcd_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  const uintmax_t file_size = fs::file_size(path, ec);
  if (ec) return "";
  const long double most = 100.0L * file_size + (1 << 20);
  std::string line;
  long double width = -1, height = 1, points = -1;
  std::vector<long double> sizes, counts;
  bool pcd_keys = false;
  auto starts = [](const std::string& key, const char* what) { return key.rfind(what, 0) == 0; };
  size_t fields = 0;
  auto layout =
      [&] {  // values and bytes of one point, as PCL sums them (a field: 4 bytes, 1 value)
        long double values = 0, bytes = 0;
        for (size_t i = 0; i < std::max(fields, sizes.size()); ++i) {
          const long double c = i < counts.size() ? counts[i] : 1;
          values += c;
          bytes += c * (i < sizes.size() ? sizes[i] : 4);
        }
        return std::make_pair(values, bytes);
      };
  // PCL does not stop at DATA: the key lines after it still count (a POINTS line there sizes the
  // cloud, a later DATA line is the one used), up to the first line that is no key.
  static const char* kKeys[] = {"VERSION", "FIELDS", "COLUMNS",   "SIZE",   "TYPE", "COUNT",
                                "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  bool data_seen = false;
  std::string data_type;
  std::optional<std::pair<uintmax_t, long double>> data_left;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string key;
    if (!(words >> key) || key[0] == '#') continue;
    bool known = false;
    for (const char* k : kKeys) known = known || starts(key, k);
    if (!known) {
      if (data_seen) break;
      continue;
    }
    if (starts(key, "VERSION") || starts(key, "FIELDS")) pcd_keys = true;
    if (starts(key, "FIELDS") || starts(key, "COLUMNS")) {
      fields = 0;
      for (std::string f; words >> f;) ++fields;
    }
    for (const char* k : {"WIDTH", "HEIGHT", "POINTS"}) {
      if (!starts(key, k)) continue;
      long double v = 0;
      if (!(words >> v)) break;
      if (v < 0)
        return "the PCD header's " + std::string(k) + " is negative (-" + count_text(-v) + ")";
      (starts(key, "WIDTH") ? width : starts(key, "HEIGHT") ? height : points) = v;
      if (starts(key, "POINTS") && v * layout().second > most)
        return "the PCD header promises " + count_text(v) + " points of " +
               count_text(layout().second) + " bytes, more than the file's " +
               std::to_string(file_size) +
               " bytes can hold: it is truncated or its header is wrong";
    }
    if (starts(key, "SIZE")) {
      sizes.clear();
      for (long double v; words >> v;) sizes.push_back(v);
    }
    if (starts(key, "COUNT")) {
      counts.clear();
      for (long double v; words >> v;) counts.push_back(v);
    }
    if (starts(key, "DATA")) {
      if (data_seen) return "the PCD header has more than one DATA line";
      data_seen = true;
      data_type.clear();
      words >> data_type;
      data_left = size_after_header(in, path);
    }
  }
  // PCL reads a header without DATA as an empty ASCII body and succeeds.
  if (!data_seen) {
    if (pcd_keys) return "the PCD header has no DATA line (ascii, binary or binary_compressed)";
    return "";
  }
  const long double n = points >= 0 ? points : width * height;
  if (!(n > 0)) return "";
  const auto [values, bytes] = layout();
  if (!(values > 0)) return "";
  if (!data_left) return "";
  const auto [size, have] = *data_left;
  if (data_type != "ascii" && data_type != "binary" && data_type != "binary_compressed")
    return "the PCD header's DATA is '" + data_type.substr(0, 40) +
           "' (expected ascii, binary or binary_compressed)";
  long double need = 0;
  if (data_type == "ascii") need = 2 * n * values - 1;
  if (data_type == "binary") need = n * bytes;
  if (data_type == "binary_compressed") need = n * bytes / 100;
  if (need <= have) return "";
  return "the PCD header promises " + count_text(n) + " points of " + count_text(values) +
         " values (" + data_type + "), more than the file's " + std::to_string(size) +
         " bytes can hold: it is truncated or its header is wrong";
}

/// Reads into `blob`; "" or an error without the path prefix. PCL reports failures both by
/// negative return codes (after printing to stderr) and by exceptions.
std::string read_blob(const std::string& path, CloudFormat format, pcl::PCLPointCloud2& blob) {
  try {
    if (format == CloudFormat::kPcd) {
      // PCL's readHeader already sizes the cloud by the header's point count.
      if (std::string e = check_pcd_header(path); !e.empty()) return e;
      pcl::PCDReader reader;
      Eigen::Vector4f origin;
      Eigen::Quaternionf orientation;
      int version = 0;
      int data_type = 0;
      unsigned int data_idx = 0;
      int rc = reader.readHeader(path, blob, origin, orientation, version, data_type, data_idx);
      if (rc < 0) {
        if (pcd_declared_points(path) == 0) return "file contains no points";
        return "not a valid PCD file: cannot parse the header (PCL error " + std::to_string(rc) +
               ")";
      }
      if (std::string e = check_layout(blob); !e.empty()) return e;
      if (data_type == 1) {  // binary: PCL maps the file and trusts the header's point count
        std::error_code ec;
        const uintmax_t size = fs::file_size(path, ec);
        const uintmax_t need = static_cast<uintmax_t>(data_idx) +
                               static_cast<uintmax_t>(blob.width) * blob.height * blob.point_step;
        if (!ec && size < need)
          return "truncated binary PCD: the header promises " + std::to_string(need) +
                 " bytes, the file has " + std::to_string(size);
      }
      blob = pcl::PCLPointCloud2();
      rc = reader.read(path, blob);
      if (rc < 0) return "corrupt PCD data (PCL error " + std::to_string(rc) + ")";
    } else {
      if (std::string e = check_ply_header(path); !e.empty()) return e;
      pcl::PLYReader reader;
      const int rc = reader.read(path, blob);
      if (rc < 0) return "not a valid PLY file (PCL error " + std::to_string(rc) + ")";
    }
  } catch (const std::exception& e) {
    return std::string("cannot read the file: ") + e.what();
  } catch (...) {
    return "cannot read the file: unknown error in PCL";
  }
  return "";
}

}  // namespace

bool has_cloud_extension(const std::string& path) {
  return format_of(path) != CloudFormat::kUnknown;
}

CloudReadResult read_cloud_file(const std::string& path, bool drop_non_finite) {
  CloudReadResult result;
  auto fail = [&](const std::string& message) {
    result.cloud = PointCloud();
    result.dropped_non_finite = 0;
    result.error = path + ": " + message;
    return result;
  };

  const CloudFormat format = format_of(path);
  if (format == CloudFormat::kUnknown) return fail("unsupported extension (expected .pcd or .ply)");
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) return fail("no such file");
  if (fs::is_directory(status)) return fail("is a directory, not a cloud file");
  if (!fs::is_regular_file(status)) return fail("not a regular file");
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) return fail("cannot get the file size: " + ec.message());
  if (size == 0) return fail("file is empty (0 bytes)");
  if (!std::ifstream(path, std::ios::binary)) return fail("cannot open the file for reading");

  pcl::PCLPointCloud2 blob;
  if (std::string e = read_blob(path, format, blob); !e.empty()) return fail(e);
  if (std::string e = convert(blob, drop_non_finite, result); !e.empty()) return fail(e);
  return result;
}

std::string write_cloud_file(const PointCloud& cloud, const std::string& path, bool binary) {
  const CloudFormat format = format_of(path);
  if (format == CloudFormat::kUnknown) {
    return path + ": unsupported extension (expected .pcd or .ply)";
  }
  if (cloud.empty()) return path + ": cannot write an empty cloud (readers reject zero points)";
  if (!cloud.normals.empty() && !cloud.has_normals()) {
    return path + ": cloud has " + std::to_string(cloud.normals.size()) + " normals for " +
           std::to_string(cloud.size()) + " points";
  }
  if (!cloud.rgb.empty() && !cloud.has_colors()) {
    return path + ": cloud has " + std::to_string(cloud.rgb.size()) + " colours for " +
           std::to_string(cloud.size()) + " points";
  }
  if (cloud.size() > std::numeric_limits<uint32_t>::max() / 64) {
    return path + ": cloud too large to write (" + std::to_string(cloud.size()) + " points)";
  }
  const fs::path parent = fs::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    return path + ": directory " + parent.string() + " does not exist";
  }

  pcl::PCLPointCloud2 blob;
  auto add_field = [&](const char* name) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = blob.point_step;
    f.datatype = pcl::PCLPointField::FLOAT32;
    f.count = 1;
    blob.fields.push_back(f);
    blob.point_step += 4;
  };
  add_field("x");
  add_field("y");
  add_field("z");
  if (cloud.has_normals()) {
    add_field("normal_x");
    add_field("normal_y");
    add_field("normal_z");
  }
  if (cloud.has_colors()) add_field("rgb");  // packed in a float32, as PCL expects

  const size_t n = cloud.size();
  blob.width = static_cast<uint32_t>(n);
  blob.height = 1;
  blob.row_step = blob.point_step * blob.width;
  blob.data.resize(n * blob.point_step);
  bool dense = true;
  for (size_t i = 0; i < n; ++i) {
    uint8_t* point = blob.data.data() + i * blob.point_step;
    const Eigen::Vector3f& p = cloud.points[i];
    dense = dense && p.allFinite();
    std::memcpy(point, p.data(), 3 * sizeof(float));
    size_t offset = 3 * sizeof(float);
    if (cloud.has_normals()) {
      std::memcpy(point + offset, cloud.normals[i].data(), 3 * sizeof(float));
      offset += 3 * sizeof(float);
    }
    if (cloud.has_colors()) std::memcpy(point + offset, &cloud.rgb[i], sizeof(uint32_t));
  }
  blob.is_dense = dense ? 1 : 0;

  // 9 significant digits make ASCII floats round-trip exactly.
  constexpr int kPrecision = 9;
  const Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  const Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  int rc = 0;
  try {
    if (format == CloudFormat::kPcd) {
      pcl::PCDWriter writer;
      rc = binary ? writer.writeBinary(path, blob, origin, orientation)
                  : writer.writeASCII(path, blob, origin, orientation, kPrecision);
    } else {
      pcl::PLYWriter writer;
      rc = binary ? writer.writeBinary(path, blob, origin, orientation, true)
                  : writer.writeASCII(path, blob, origin, orientation, kPrecision, true);
    }
  } catch (const std::exception& e) {
    return path + ": cannot write the file: " + e.what();
  } catch (...) {
    return path + ": cannot write the file: unknown error in PCL";
  }
  if (rc < 0) return path + ": cannot write the file (PCL error " + std::to_string(rc) + ")";
  return "";
}

}  // namespace affordflow
