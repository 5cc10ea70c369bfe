#include "affordflow/dds/codecs.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>

#include "affordflow_msgsPubSubTypes.h"
#include "sensor_msgsPubSubTypes.h"

namespace affordflow::dds {

namespace pf = sensor_msgs::msg::PointField_Constants;
namespace rv = affordflow_msgs::msg::RecordValue_Constants;

static_assert(std::endian::native == std::endian::little,
              "affordflow's codecs assume a little-endian host");

// --- time ---------------------------------------------------------------------------------

void to_time(int64_t ns, builtin_interfaces::msg::Time& t) {
  int64_t sec = ns / 1'000'000'000;
  int64_t rem = ns % 1'000'000'000;
  if (rem < 0) {
    rem += 1'000'000'000;
    sec -= 1;
  }
  t.sec(static_cast<int32_t>(std::clamp<int64_t>(sec, std::numeric_limits<int32_t>::min(),
                                                 std::numeric_limits<int32_t>::max())));
  t.nanosec(static_cast<uint32_t>(rem));
}

int64_t from_time(const builtin_interfaces::msg::Time& t) {
  return static_cast<int64_t>(t.sec()) * 1'000'000'000 + static_cast<int64_t>(t.nanosec());
}

namespace {

void set_header(std_msgs::msg::Header& h, int64_t stamp_ns, const std::string& frame) {
  to_time(stamp_ns, h.stamp());
  h.frame_id(frame);
}

template <class T>
T read_scalar(const uint8_t* p, bool swap) {
  uint8_t bytes[sizeof(T)];
  std::memcpy(bytes, p, sizeof(T));
  if (swap) std::reverse(bytes, bytes + sizeof(T));
  T v;
  std::memcpy(&v, bytes, sizeof(T));
  return v;
}

size_t datatype_size(uint8_t datatype) {
  switch (datatype) {
    case pf::INT8:
    case pf::UINT8:
      return 1;
    case pf::INT16:
    case pf::UINT16:
      return 2;
    case pf::INT32:
    case pf::UINT32:
    case pf::FLOAT32:
      return 4;
    case pf::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

struct FieldRef {
  uint32_t offset = 0;
  uint8_t datatype = 0;
  bool present = false;
};

/// Finds a field usable as a real coordinate (float32/float64) or as packed colour (4 bytes).
Status find_field(const sensor_msgs::msg::PointCloud2& msg, const std::string& name, bool colour,
                  FieldRef* out) {
  for (const auto& f : msg.fields()) {
    if (f.name() != name) continue;
    const size_t size = datatype_size(f.datatype());
    const bool type_ok =
        colour ? size == 4 : (f.datatype() == pf::FLOAT32 || f.datatype() == pf::FLOAT64);
    if (!type_ok)
      return Status::Error("field '" + name + "' has datatype " + std::to_string(f.datatype()) +
                           (colour ? " (need a 4-byte type)" : " (need float32 or float64)"));
    if (f.count() < 1) return Status::Error("field '" + name + "' has count 0");
    if (static_cast<uint64_t>(f.offset()) + size > msg.point_step())
      return Status::Error("field '" + name + "' at offset " + std::to_string(f.offset()) +
                           " does not fit in point_step " + std::to_string(msg.point_step()));
    out->offset = f.offset();
    out->datatype = f.datatype();
    out->present = true;
    return Status::Ok();
  }
  return Status::Ok();
}

float read_real(const uint8_t* point, const FieldRef& f, bool swap) {
  if (f.datatype == pf::FLOAT64)
    return static_cast<float>(read_scalar<double>(point + f.offset, swap));
  return read_scalar<float>(point + f.offset, swap);
}

sensor_msgs::msg::PointField make_field(const char* name, uint32_t offset) {
  sensor_msgs::msg::PointField f;
  f.name(name);
  f.offset(offset);
  f.datatype(pf::FLOAT32);
  f.count(1);
  return f;
}

}  // namespace

// --- PointCloud ---------------------------------------------------------------------------

void to_msg(const PointCloud& cloud, int64_t stamp_ns, sensor_msgs::msg::PointCloud2& msg) {
  set_header(msg.header(), stamp_ns, cloud.frame);
  const bool normals = cloud.has_normals();
  const bool colours = cloud.has_colors();
  std::vector<sensor_msgs::msg::PointField> fields;
  uint32_t step = 0;
  for (const char* n : {"x", "y", "z"}) {
    fields.push_back(make_field(n, step));
    step += 4;
  }
  if (normals) {
    for (const char* n : {"normal_x", "normal_y", "normal_z"}) {
      fields.push_back(make_field(n, step));
      step += 4;
    }
  }
  if (colours) {
    fields.push_back(make_field("rgb", step));  // packed 0x00RRGGBB in a float32 (PCL, RViz)
    step += 4;
  }
  const size_t n = cloud.size();
  msg.fields(std::move(fields));
  msg.height(1);
  msg.width(static_cast<uint32_t>(n));
  msg.is_bigendian(false);
  msg.point_step(step);
  msg.row_step(static_cast<uint32_t>(step * n));
  std::vector<uint8_t>& data = msg.data();
  data.resize(step * n);
  bool dense = true;
  for (size_t i = 0; i < n; ++i) {
    uint8_t* p = data.data() + i * step;
    const Eigen::Vector3f& q = cloud.points[i];
    dense = dense && q.allFinite();
    std::memcpy(p, q.data(), 12);
    size_t off = 12;
    if (normals) {
      std::memcpy(p + off, cloud.normals[i].data(), 12);
      off += 12;
    }
    if (colours) std::memcpy(p + off, &cloud.rgb[i], 4);
  }
  msg.is_dense(dense);
}

Status from_msg(const sensor_msgs::msg::PointCloud2& msg, PointCloud& cloud, int64_t* stamp_ns) {
  cloud = PointCloud{};
  cloud.frame = msg.header().frame_id();
  if (stamp_ns) *stamp_ns = from_time(msg.header().stamp());
  const uint64_t width = msg.width(), height = msg.height(), step = msg.point_step();
  const uint64_t n = width * height;
  if (n == 0) return Status::Ok();
  if (step == 0) return Status::Error("point_step is 0 for " + std::to_string(n) + " points");
  if (msg.row_step() < width * step)
    return Status::Error("row_step " + std::to_string(msg.row_step()) + " < width * point_step (" +
                         std::to_string(width * step) + ")");
  const uint64_t needed = static_cast<uint64_t>(msg.row_step()) * (height - 1) + width * step;
  if (msg.data().size() < needed)
    return Status::Error("data holds " + std::to_string(msg.data().size()) + " bytes, " +
                         std::to_string(width) + "x" + std::to_string(height) + " points need " +
                         std::to_string(needed));
  FieldRef x, y, z, nx, ny, nz, rgb;
  for (auto [name, ref, colour] :
       {std::tuple{"x", &x, false}, std::tuple{"y", &y, false}, std::tuple{"z", &z, false},
        std::tuple{"normal_x", &nx, false}, std::tuple{"normal_y", &ny, false},
        std::tuple{"normal_z", &nz, false}, std::tuple{"rgb", &rgb, true}}) {
    Status s = find_field(msg, name, colour, ref);
    if (!s.ok()) return s;
  }
  if (!rgb.present) {
    Status s = find_field(msg, "rgba", true, &rgb);
    if (!s.ok()) return s;
  }
  if (!x.present || !y.present || !z.present)
    return Status::Error("the cloud has no float x, y and z fields");
  const bool normals = nx.present && ny.present && nz.present;
  const bool swap = msg.is_bigendian();
  // Fast path for the common layout (little-endian float32 x y z, optional float32 normals, each
  // triple contiguous): memcpy per point, non-finite points compacted out afterwards.
  const auto packed = [&](const FieldRef& a, const FieldRef& b, const FieldRef& c) {
    return a.datatype == pf::FLOAT32 && b.datatype == pf::FLOAT32 && c.datatype == pf::FLOAT32 &&
           b.offset == a.offset + 4 && c.offset == a.offset + 8;
  };
  if (!swap && !rgb.present && packed(x, y, z) && (!normals || packed(nx, ny, nz))) {
    cloud.points.resize(n);
    if (normals) cloud.normals.resize(n);
    size_t kept = 0;
    for (uint64_t r = 0; r < height; ++r) {
      const uint8_t* row = msg.data().data() + r * msg.row_step();
      for (uint64_t c = 0; c < width; ++c) {
        const uint8_t* p = row + c * step;
        std::memcpy(cloud.points[kept].data(), p + x.offset, 12);
        if (!cloud.points[kept].allFinite()) continue;
        if (normals) std::memcpy(cloud.normals[kept].data(), p + nx.offset, 12);
        ++kept;
      }
    }
    cloud.points.resize(kept);
    if (normals) cloud.normals.resize(kept);
    return Status::Ok();
  }
  cloud.points.reserve(n);
  if (normals) cloud.normals.reserve(n);
  if (rgb.present) cloud.rgb.reserve(n);
  for (uint64_t r = 0; r < height; ++r) {
    const uint8_t* row = msg.data().data() + r * msg.row_step();
    for (uint64_t c = 0; c < width; ++c) {
      const uint8_t* p = row + c * step;
      Eigen::Vector3f q(read_real(p, x, swap), read_real(p, y, swap), read_real(p, z, swap));
      if (!q.allFinite()) continue;
      cloud.points.push_back(q);
      if (normals)
        cloud.normals.emplace_back(read_real(p, nx, swap), read_real(p, ny, swap),
                                   read_real(p, nz, swap));
      if (rgb.present) cloud.rgb.push_back(read_scalar<uint32_t>(p + rgb.offset, swap) & 0xFFFFFFu);
    }
  }
  return Status::Ok();
}

// --- Image --------------------------------------------------------------------------------

const char* ros_encoding(PixelFormat format) {
  switch (format) {
    case PixelFormat::kGray8:
      return "mono8";
    case PixelFormat::kRgb8:
      return "rgb8";
    case PixelFormat::kDepth16Mm:
      return "16UC1";
    case PixelFormat::kDepth32F:
      return "32FC1";
    case PixelFormat::kLabel16:
      return "mono16";
  }
  return "mono8";
}

void to_msg(const Image& image, int64_t stamp_ns, sensor_msgs::msg::Image& msg) {
  set_header(msg.header(), stamp_ns, image.frame);
  msg.width(static_cast<uint32_t>(std::max(image.width, 0)));
  msg.height(static_cast<uint32_t>(std::max(image.height, 0)));
  msg.encoding(ros_encoding(image.format));
  msg.is_bigendian(0);
  msg.step(static_cast<uint32_t>(image.stride()));
  msg.data(image.data);
}

Status from_msg(const sensor_msgs::msg::Image& msg, Image& image, int64_t* stamp_ns) {
  static const std::map<std::string, PixelFormat> kFormats = {
      {"mono8", PixelFormat::kGray8},     {"8UC1", PixelFormat::kGray8},
      {"rgb8", PixelFormat::kRgb8},       {"bgr8", PixelFormat::kRgb8},
      {"16UC1", PixelFormat::kDepth16Mm}, {"mono16", PixelFormat::kLabel16},
      {"32FC1", PixelFormat::kDepth32F}};
  if (stamp_ns) *stamp_ns = from_time(msg.header().stamp());
  auto it = kFormats.find(msg.encoding());
  if (it == kFormats.end())
    return Status::Error("image encoding '" + msg.encoding() +
                         "' is not supported (mono8, rgb8, bgr8, 16UC1, mono16, 32FC1)");
  constexpr uint32_t kMaxSide = 1u << 16;
  if (msg.width() > kMaxSide || msg.height() > kMaxSide)
    return Status::Error("image of " + std::to_string(msg.width()) + "x" +
                         std::to_string(msg.height()) + " pixels is too large");
  const PixelFormat format = it->second;
  const size_t bpp = bytes_per_pixel(format);
  const uint64_t row_bytes = static_cast<uint64_t>(msg.width()) * bpp;
  if (msg.height() > 0 && msg.step() < row_bytes)
    return Status::Error("step " + std::to_string(msg.step()) + " < width * pixel size (" +
                         std::to_string(row_bytes) + ")");
  const uint64_t needed =
      msg.height() == 0 ? 0 : static_cast<uint64_t>(msg.step()) * (msg.height() - 1) + row_bytes;
  if (msg.data().size() < needed)
    return Status::Error("image data holds " + std::to_string(msg.data().size()) + " bytes, " +
                         std::to_string(needed) + " needed");
  image = Image(static_cast<int>(msg.width()), static_cast<int>(msg.height()), format);
  image.frame = msg.header().frame_id();
  for (uint32_t r = 0; r < msg.height(); ++r)
    std::memcpy(image.data.data() + r * row_bytes, msg.data().data() + uint64_t{r} * msg.step(),
                row_bytes);
  if (msg.is_bigendian() != 0 && bpp > 1) {
    for (size_t i = 0; i + bpp <= image.data.size(); i += bpp)
      std::reverse(image.data.begin() + static_cast<std::ptrdiff_t>(i),
                   image.data.begin() + static_cast<std::ptrdiff_t>(i + bpp));
  }
  if (msg.encoding() == "bgr8") {
    for (size_t i = 0; i + 3 <= image.data.size(); i += 3)
      std::swap(image.data[i], image.data[i + 2]);
  }
  return Status::Ok();
}

// --- Record -------------------------------------------------------------------------------

void to_msg(const Record& record, int64_t stamp_ns, affordflow_msgs::msg::Record& msg) {
  set_header(msg.header(), stamp_ns, "");
  msg.columns(record.columns ? *record.columns : std::vector<std::string>{});
  std::vector<affordflow_msgs::msg::RecordValue> values;
  values.reserve(record.values.size());
  for (const RecordValue& v : record.values) {
    affordflow_msgs::msg::RecordValue m;
    if (const auto* d = std::get_if<double>(&v)) {
      m.kind(rv::REAL);
      m.real(*d);
    } else if (const auto* i = std::get_if<int64_t>(&v)) {
      m.kind(rv::INTEGER);
      m.integer(*i);
    } else {
      m.kind(rv::TEXT);
      m.text(std::get<std::string>(v));
    }
    values.push_back(std::move(m));
  }
  msg.values(std::move(values));
}

Status from_msg(const affordflow_msgs::msg::Record& msg, Record& record, int64_t* stamp_ns) {
  if (stamp_ns) *stamp_ns = from_time(msg.header().stamp());
  if (msg.columns().size() != msg.values().size())
    return Status::Error("record has " + std::to_string(msg.columns().size()) + " columns but " +
                         std::to_string(msg.values().size()) + " values");
  record.columns = std::make_shared<const std::vector<std::string>>(msg.columns());
  record.values.clear();
  record.values.reserve(msg.values().size());
  for (size_t i = 0; i < msg.values().size(); ++i) {
    const auto& m = msg.values()[i];
    switch (m.kind()) {
      case rv::REAL:
        record.values.emplace_back(m.real());
        break;
      case rv::INTEGER:
        record.values.emplace_back(static_cast<int64_t>(m.integer()));
        break;
      case rv::TEXT:
        record.values.emplace_back(m.text());
        break;
      default:
        return Status::Error("record value " + std::to_string(i) + " has unknown kind " +
                             std::to_string(m.kind()));
    }
  }
  return Status::Ok();
}

// --- FeatureVector ------------------------------------------------------------------------

void to_msg(const FeatureVector& fv, int64_t stamp_ns, affordflow_msgs::msg::FeatureVector& msg) {
  set_header(msg.header(), stamp_ns, "");
  msg.descriptor(fv.descriptor);
  msg.values(fv.values);
  msg.names(fv.names ? *fv.names : std::vector<std::string>{});
}

Status from_msg(const affordflow_msgs::msg::FeatureVector& msg, FeatureVector& fv,
                int64_t* stamp_ns) {
  if (stamp_ns) *stamp_ns = from_time(msg.header().stamp());
  if (!msg.names().empty() && msg.names().size() != msg.values().size())
    return Status::Error("feature vector has " + std::to_string(msg.values().size()) +
                         " values but " + std::to_string(msg.names().size()) + " names");
  fv.descriptor = msg.descriptor();
  fv.values = msg.values();
  fv.names =
      msg.names().empty() ? nullptr : std::make_shared<const std::vector<std::string>>(msg.names());
  return Status::Ok();
}

// --- type-erased codecs -------------------------------------------------------------------

namespace {

/// A bounds pre-check of CDR payloads. fastcdr resizes a sequence of structs or strings to the
/// length the payload claims before it reads the elements, so a corrupt length of 0x7fffffff
/// would allocate and construct billions of elements. Every element takes at least one byte, so a
/// sequence longer than the bytes left is malformed: the scan rejects it before fastcdr runs.
class CdrScan {
 public:
  CdrScan(const uint8_t* data, uint32_t length) {
    if (length < 4 || data[0] != 0 || data[1] > 1) return;  // CDR_BE / CDR_LE encapsulation only
    little_ = data[1] == 1;
    base_ = data + 4;
    size_ = length - 4;
    ok_ = true;
  }
  bool ok() const { return ok_; }
  bool skip(uint64_t bytes, size_t alignment) {
    if (!ok_) return false;
    pos_ = (pos_ + alignment - 1) / alignment * alignment;
    if (pos_ > size_ || bytes > size_ - pos_) return ok_ = false;
    pos_ += bytes;
    return true;
  }
  bool u32(uint32_t* v) {
    if (!skip(4, 4)) return false;
    uint8_t b[4];
    std::memcpy(b, base_ + pos_ - 4, 4);
    if (!little_) std::reverse(b, b + 4);
    std::memcpy(v, b, 4);
    return true;
  }
  bool string() {
    uint32_t n = 0;
    return u32(&n) && skip(n, 1);
  }
  /// A sequence length no larger than the bytes left.
  bool count(uint32_t* n) {
    if (!u32(n)) return false;
    if (*n > size_ - pos_) return ok_ = false;
    return true;
  }

 private:
  const uint8_t* base_ = nullptr;
  uint64_t size_ = 0, pos_ = 0;
  bool little_ = true, ok_ = false;
};

bool scan_header(CdrScan& s) {
  return s.skip(4, 4) && s.skip(4, 4) && s.string();
}

bool scan_point_cloud2(CdrScan& s) {
  uint32_t n = 0;
  if (!scan_header(s) || !s.skip(8, 4) || !s.count(&n)) return false;
  for (uint32_t i = 0; i < n; ++i)
    if (!s.string() || !s.skip(4, 4) || !s.skip(1, 1) || !s.skip(4, 4)) return false;
  return s.skip(1, 1) && s.skip(8, 4) && s.count(&n);
}

bool scan_image(CdrScan& s) {
  return scan_header(s);
}

bool scan_record(CdrScan& s) {
  uint32_t n = 0;
  if (!scan_header(s) || !s.count(&n)) return false;
  for (uint32_t i = 0; i < n; ++i)
    if (!s.string()) return false;
  return s.count(&n);
}

bool scan_feature_vector(CdrScan& s) {
  uint32_t n = 0;
  if (!scan_header(s) || !s.string() || !s.count(&n) || !s.skip(uint64_t{n} * 4, 4)) return false;
  return s.count(&n);
}

/// The generated type support, with a deserialize() that never throws (fastcdr throws
/// BadParamException for e.g. a boolean byte other than 0/1, which the generated code lets
/// escape into Fast DDS), that bounds sequence lengths first (CdrScan) and that counts what it
/// drops.
template <class PubSub, bool (*Scan)(CdrScan&)>
class SafePubSubType : public PubSub {
 public:
  explicit SafePubSubType(FailureCounter failures) : failures_(std::move(failures)) {}
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    bool ok = false;
    try {
      CdrScan scan(payload->data, payload->length);
      ok = scan.ok() && Scan(scan) && PubSub::deserialize(payload, data);
    } catch (...) {
      ok = false;
    }
    if (!ok && failures_) failures_->fetch_add(1, std::memory_order_relaxed);
    return ok;
  }

 private:
  FailureCounter failures_;
};

nlohmann::json stamp_json(const builtin_interfaces::msg::Time& t) {
  return {{"sec", t.sec()}, {"nanosec", t.nanosec()}};
}

template <class T, class Msg, class PubSub, bool (*Scan)(CdrScan&)>
class TypedCodec : public TopicCodec {
 public:
  TypedCodec(std::string port_type, std::string dds_type)
      : port_type_(std::move(port_type)), dds_type_(std::move(dds_type)) {}
  const std::string& port_type() const override { return port_type_; }
  const std::string& dds_type() const override { return dds_type_; }
  eprosima::fastdds::dds::TypeSupport make_type_support(FailureCounter failures) const override {
    return eprosima::fastdds::dds::TypeSupport(
        new SafePubSubType<PubSub, Scan>(std::move(failures)));
  }
  std::shared_ptr<void> new_sample() const override { return std::make_shared<Msg>(); }
  Status encode(const Packet& packet, void* sample) const override {
    if (!packet.holds<T>() || packet.empty())
      return Status::Error("packet does not hold a " + port_type_);
    const T& value = packet.get<T>();
    if constexpr (std::is_same_v<T, Image>) {
      if (value.data.size() != static_cast<size_t>(std::max(value.height, 0)) * value.stride())
        return Status::Error("image of " + std::to_string(value.width) + "x" +
                             std::to_string(value.height) + " holds " +
                             std::to_string(value.data.size()) + " bytes");
    }
    if constexpr (std::is_same_v<T, Record>) {
      const size_t columns = value.columns ? value.columns->size() : 0;
      if (columns != value.values.size())
        return Status::Error("record has " + std::to_string(columns) + " columns but " +
                             std::to_string(value.values.size()) + " values");
    }
    to_msg(value, packet.timestamp_ns, *static_cast<Msg*>(sample));
    return Status::Ok();
  }
  Status decode(const void* sample, Packet* packet) override {
    auto value = std::make_shared<T>();
    int64_t stamp = 0;
    Status s = from_msg(*static_cast<const Msg*>(sample), *value, &stamp);
    if (!s.ok()) return s;
    if constexpr (std::is_same_v<T, Record>) {
      // Rows of one stream share their column list (sinks rely on it being one table).
      if (last_columns_ && *last_columns_ == *value->columns) value->columns = last_columns_;
      last_columns_ = value->columns;
    }
    *packet = make_packet<T>(std::shared_ptr<const T>(std::move(value)), stamp);
    return Status::Ok();
  }
  nlohmann::json describe(const void* sample, size_t max_items) const override;

 private:
  std::string port_type_, dds_type_;
  std::shared_ptr<const std::vector<std::string>> last_columns_;
};

template <>
nlohmann::json
TypedCodec<PointCloud, sensor_msgs::msg::PointCloud2, sensor_msgs::msg::PointCloud2PubSubType,
           scan_point_cloud2>::describe(const void* sample, size_t max_items) const {
  const auto& m = *static_cast<const sensor_msgs::msg::PointCloud2*>(sample);
  nlohmann::json j = {{"type", dds_type_},
                      {"stamp", stamp_json(m.header().stamp())},
                      {"frame", m.header().frame_id()},
                      {"height", m.height()},
                      {"width", m.width()},
                      {"point_step", m.point_step()},
                      {"bytes", m.data().size()},
                      {"is_dense", m.is_dense()}};
  nlohmann::json fields = nlohmann::json::array();
  for (const auto& f : m.fields())
    fields.push_back({{"name", f.name()},
                      {"offset", f.offset()},
                      {"datatype", f.datatype()},
                      {"count", f.count()}});
  j["fields"] = fields;
  PointCloud cloud;
  Status s = from_msg(m, cloud, nullptr);
  if (!s.ok()) {
    j["error"] = s.message();
    return j;
  }
  nlohmann::json points = nlohmann::json::array();
  for (size_t i = 0; i < std::min(max_items, cloud.size()); ++i)
    points.push_back({cloud.points[i].x(), cloud.points[i].y(), cloud.points[i].z()});
  j["first_points"] = points;
  return j;
}

template <>
nlohmann::json TypedCodec<Image, sensor_msgs::msg::Image, sensor_msgs::msg::ImagePubSubType,
                          scan_image>::describe(const void* sample, size_t) const {
  const auto& m = *static_cast<const sensor_msgs::msg::Image*>(sample);
  return {{"type", dds_type_},
          {"stamp", stamp_json(m.header().stamp())},
          {"frame", m.header().frame_id()},
          {"width", m.width()},
          {"height", m.height()},
          {"encoding", m.encoding()},
          {"step", m.step()},
          {"bytes", m.data().size()}};
}

template <>
nlohmann::json
TypedCodec<Record, affordflow_msgs::msg::Record, affordflow_msgs::msg::RecordPubSubType,
           scan_record>::describe(const void* sample, size_t) const {
  const auto& m = *static_cast<const affordflow_msgs::msg::Record*>(sample);
  nlohmann::json values = nlohmann::json::object();
  for (size_t i = 0; i < m.values().size(); ++i) {
    const std::string name = i < m.columns().size() ? m.columns()[i] : "#" + std::to_string(i);
    const auto& v = m.values()[i];
    if (v.kind() == rv::REAL)
      values[name] = v.real();
    else if (v.kind() == rv::INTEGER)
      values[name] = v.integer();
    else
      values[name] = v.text();
  }
  return {{"type", dds_type_}, {"stamp", stamp_json(m.header().stamp())}, {"values", values}};
}

template <>
nlohmann::json TypedCodec<FeatureVector, affordflow_msgs::msg::FeatureVector,
                          affordflow_msgs::msg::FeatureVectorPubSubType,
                          scan_feature_vector>::describe(const void* sample,
                                                         size_t max_items) const {
  const auto& m = *static_cast<const affordflow_msgs::msg::FeatureVector*>(sample);
  std::vector<float> first(
      m.values().begin(),
      m.values().begin() + static_cast<std::ptrdiff_t>(std::min(max_items, m.values().size())));
  return {{"type", dds_type_},
          {"stamp", stamp_json(m.header().stamp())},
          {"descriptor", m.descriptor()},
          {"size", m.values().size()},
          {"first_values", first}};
}

using CloudCodec = TypedCodec<PointCloud, sensor_msgs::msg::PointCloud2,
                              sensor_msgs::msg::PointCloud2PubSubType, scan_point_cloud2>;
using ImageCodec =
    TypedCodec<Image, sensor_msgs::msg::Image, sensor_msgs::msg::ImagePubSubType, scan_image>;
using RecordCodec = TypedCodec<Record, affordflow_msgs::msg::Record,
                               affordflow_msgs::msg::RecordPubSubType, scan_record>;
using FeatureCodec = TypedCodec<FeatureVector, affordflow_msgs::msg::FeatureVector,
                                affordflow_msgs::msg::FeatureVectorPubSubType, scan_feature_vector>;

struct CodecEntry {
  const char* port_type;
  const char* dds_type;
  std::unique_ptr<TopicCodec> (*make)();
};

const std::vector<CodecEntry>& codec_table() {
  static const std::vector<CodecEntry> table = {
      {"FeatureVector", "affordflow_msgs::msg::dds_::FeatureVector_",
       [] {
         return std::unique_ptr<TopicCodec>(
             new FeatureCodec("FeatureVector", "affordflow_msgs::msg::dds_::FeatureVector_"));
       }},
      {"Image", "sensor_msgs::msg::dds_::Image_",
       [] {
         return std::unique_ptr<TopicCodec>(
             new ImageCodec("Image", "sensor_msgs::msg::dds_::Image_"));
       }},
      {"PointCloud", "sensor_msgs::msg::dds_::PointCloud2_",
       [] {
         return std::unique_ptr<TopicCodec>(
             new CloudCodec("PointCloud", "sensor_msgs::msg::dds_::PointCloud2_"));
       }},
      {"Record", "affordflow_msgs::msg::dds_::Record_",
       [] {
         return std::unique_ptr<TopicCodec>(
             new RecordCodec("Record", "affordflow_msgs::msg::dds_::Record_"));
       }},
  };
  return table;
}

}  // namespace

std::unique_ptr<TopicCodec> make_codec_for_port_type(const std::string& port_type) {
  for (const auto& e : codec_table())
    if (port_type == e.port_type) return e.make();
  return nullptr;
}

std::unique_ptr<TopicCodec> make_codec_for_dds_type(const std::string& dds_type) {
  for (const auto& e : codec_table())
    if (dds_type == e.dds_type) return e.make();
  return nullptr;
}

std::vector<std::string> codec_port_types() {
  std::vector<std::string> names;
  for (const auto& e : codec_table()) names.emplace_back(e.port_type);
  return names;
}

}  // namespace affordflow::dds
