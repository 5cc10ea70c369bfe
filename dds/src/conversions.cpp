#include "affordflow/dds/conversions.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>

#include <Eigen/Geometry>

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

// --- CameraView ---------------------------------------------------------------------------

namespace {

void to_transform(const Eigen::Isometry3d& T, geometry_msgs::msg::Transform& t) {
  t.translation().x(T.translation().x());
  t.translation().y(T.translation().y());
  t.translation().z(T.translation().z());
  const Eigen::Quaterniond q(T.rotation());
  t.rotation().x(q.x());
  t.rotation().y(q.y());
  t.rotation().z(q.z());
  t.rotation().w(q.w());
}

Eigen::Isometry3d from_transform(const geometry_msgs::msg::Transform& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Quaterniond q(t.rotation().w(), t.rotation().x(), t.rotation().y(), t.rotation().z());
  if (q.norm() > 0) q.normalize();
  T.linear() = q.toRotationMatrix();
  T.translation() = Eigen::Vector3d(t.translation().x(), t.translation().y(), t.translation().z());
  return T;
}

void to_matrix(const Eigen::Isometry3d& T, std::array<double, 12>& m) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m[static_cast<size_t>(r * 4 + c)] = T.matrix()(r, c);
}

/// The exact matrix when the message has one (not all zero), else the Transform.
Eigen::Isometry3d from_matrix(const std::array<double, 12>& m,
                              const geometry_msgs::msg::Transform& t) {
  bool any = false;
  for (double v : m) any = any || v != 0.0;
  if (!any) return from_transform(t);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = m[static_cast<size_t>(r * 4 + c)];
  return T;
}

}  // namespace

void to_msg(const CameraView& v, int64_t stamp_ns, affordflow_msgs::msg::CameraView& msg) {
  set_header(msg.header(), stamp_ns, "camera");
  to_msg(v.depth, stamp_ns, msg.depth());
  to_msg(v.label, stamp_ns, msg.label());
  to_msg(v.color, stamp_ns, msg.color());
  msg.width(static_cast<uint32_t>(v.intrinsics.width));
  msg.height(static_cast<uint32_t>(v.intrinsics.height));
  msg.fx(v.intrinsics.fx);
  msg.fy(v.intrinsics.fy);
  msg.cx(v.intrinsics.cx);
  msg.cy(v.intrinsics.cy);
  to_transform(v.T_robot_camera, msg.robot_camera());
  to_transform(v.T_robot_hand, msg.robot_hand());
  to_matrix(v.T_robot_camera, msg.robot_camera_matrix());
  to_matrix(v.T_robot_hand, msg.robot_hand_matrix());
}

Status from_msg(const affordflow_msgs::msg::CameraView& msg, CameraView& v, int64_t* stamp_ns) {
  if (stamp_ns) *stamp_ns = from_time(msg.header().stamp());
  for (auto [img, m] : {std::pair{&v.depth, &msg.depth()}, std::pair{&v.label, &msg.label()},
                        std::pair{&v.color, &msg.color()}}) {
    if (m->width() == 0 && m->height() == 0) continue;
    Status s = from_msg(*m, *img, nullptr);
    if (!s.ok()) return Status::Error("CameraView: " + s.message());
  }
  constexpr uint32_t kMaxSide = 1u << 16;
  if (msg.width() > kMaxSide || msg.height() > kMaxSide)
    return Status::Error("CameraView: intrinsics of " + std::to_string(msg.width()) + "x" +
                         std::to_string(msg.height()) + " pixels");
  v.intrinsics.width = static_cast<int>(msg.width());
  v.intrinsics.height = static_cast<int>(msg.height());
  v.intrinsics.fx = msg.fx();
  v.intrinsics.fy = msg.fy();
  v.intrinsics.cx = msg.cx();
  v.intrinsics.cy = msg.cy();
  v.T_robot_camera = from_matrix(msg.robot_camera_matrix(), msg.robot_camera());
  v.T_robot_hand = from_matrix(msg.robot_hand_matrix(), msg.robot_hand());
  return Status::Ok();
}

// --- CameraInfo ---------------------------------------------------------------------------

void to_msg(const CameraInfo& info, int64_t stamp_ns, sensor_msgs::msg::CameraInfo& msg) {
  set_header(msg.header(), stamp_ns, info.frame);
  msg.height(static_cast<uint32_t>(std::max(info.height, 0)));
  msg.width(static_cast<uint32_t>(std::max(info.width, 0)));
  msg.distortion_model(info.distortion_model);
  msg.d(info.D);
  msg.k(info.K);
  msg.r(info.R);
  msg.p(info.P);
  msg.binning_x(info.binning_x);
  msg.binning_y(info.binning_y);
  msg.roi().x_offset(info.roi_x_offset);
  msg.roi().y_offset(info.roi_y_offset);
  msg.roi().width(info.roi_width);
  msg.roi().height(info.roi_height);
  msg.roi().do_rectify(info.roi_do_rectify);
}

Status from_msg(const sensor_msgs::msg::CameraInfo& msg, CameraInfo& info, int64_t* stamp_ns) {
  info = CameraInfo{};
  if (stamp_ns) *stamp_ns = from_time(msg.header().stamp());
  constexpr uint32_t kMaxSide = 1u << 16;
  if (msg.width() > kMaxSide || msg.height() > kMaxSide)
    return Status::Error("camera info of " + std::to_string(msg.width()) + "x" +
                         std::to_string(msg.height()) + " pixels (at most 65536 a side)");
  if (msg.d().size() > 64)
    return Status::Error("camera info with " + std::to_string(msg.d().size()) +
                         " distortion coefficients (at most 64)");
  info.frame = msg.header().frame_id();
  info.width = static_cast<int>(msg.width());
  info.height = static_cast<int>(msg.height());
  info.distortion_model = msg.distortion_model();
  info.D = msg.d();
  info.K = msg.k();
  info.R = msg.r();
  info.P = msg.p();
  info.binning_x = msg.binning_x();
  info.binning_y = msg.binning_y();
  info.roi_x_offset = msg.roi().x_offset();
  info.roi_y_offset = msg.roi().y_offset();
  info.roi_width = msg.roi().width();
  info.roi_height = msg.roi().height();
  info.roi_do_rectify = msg.roi().do_rectify();
  return Status::Ok();
}

// --- MarkerArray ----------------------------------------------------------------------------

void to_msg(const MarkerArray& markers, int64_t stamp_ns,
            visualization_msgs::msg::MarkerArray& msg) {
  msg.markers().resize(markers.markers.size());
  for (size_t i = 0; i < markers.markers.size(); ++i) {
    const Marker& m = markers.markers[i];
    visualization_msgs::msg::Marker& o = msg.markers()[i];
    set_header(o.header(), stamp_ns, markers.frame);
    o.ns(m.ns);
    o.id(m.id);
    o.type(m.type);
    o.action(m.action);
    o.pose().position().x(m.position.x());
    o.pose().position().y(m.position.y());
    o.pose().position().z(m.position.z());
    o.pose().orientation().x(m.orientation.x());
    o.pose().orientation().y(m.orientation.y());
    o.pose().orientation().z(m.orientation.z());
    o.pose().orientation().w(m.orientation.w());
    o.scale().x(m.scale.x());
    o.scale().y(m.scale.y());
    o.scale().z(m.scale.z());
    o.color().r(m.color[0]);
    o.color().g(m.color[1]);
    o.color().b(m.color[2]);
    o.color().a(m.color[3]);
    builtin_interfaces::msg::Time life;
    to_time(m.lifetime_ns, life);
    o.lifetime().sec(life.sec());
    o.lifetime().nanosec(life.nanosec());
    o.frame_locked(m.frame_locked);
    o.points().resize(m.points.size());
    for (size_t k = 0; k < m.points.size(); ++k) {
      o.points()[k].x(m.points[k].x());
      o.points()[k].y(m.points[k].y());
      o.points()[k].z(m.points[k].z());
    }
    o.text(m.text);
  }
}

Status from_msg(const visualization_msgs::msg::MarkerArray& msg, MarkerArray& markers,
                int64_t* stamp_ns) {
  markers.markers.clear();
  markers.markers.reserve(msg.markers().size());
  if (stamp_ns) *stamp_ns = 0;
  for (size_t i = 0; i < msg.markers().size(); ++i) {
    const visualization_msgs::msg::Marker& o = msg.markers()[i];
    if (i == 0) {
      markers.frame = o.header().frame_id();
      if (stamp_ns) *stamp_ns = from_time(o.header().stamp());
    } else if (o.header().frame_id() != markers.frame) {
      return Status::Error("marker " + std::to_string(i) + " is in frame '" +
                           o.header().frame_id() + "', the first in '" + markers.frame +
                           "': one array, one frame");
    }
    Marker m;
    m.ns = o.ns();
    m.id = o.id();
    m.type = o.type();
    m.action = o.action();
    m.position = {o.pose().position().x(), o.pose().position().y(), o.pose().position().z()};
    m.orientation = Eigen::Quaterniond(o.pose().orientation().w(), o.pose().orientation().x(),
                                       o.pose().orientation().y(), o.pose().orientation().z());
    m.scale = {o.scale().x(), o.scale().y(), o.scale().z()};
    m.color = {o.color().r(), o.color().g(), o.color().b(), o.color().a()};
    builtin_interfaces::msg::Time life;
    life.sec(o.lifetime().sec());
    life.nanosec(o.lifetime().nanosec());
    m.lifetime_ns = from_time(life);
    m.frame_locked = o.frame_locked();
    m.points.reserve(o.points().size());
    for (const auto& p : o.points()) m.points.emplace_back(p.x(), p.y(), p.z());
    m.text = o.text();
    if (!m.position.allFinite() || !m.scale.allFinite() || !m.orientation.coeffs().allFinite())
      return Status::Error("marker " + std::to_string(i) + " ('" + m.ns + "' " +
                           std::to_string(m.id) + "): non-finite pose or scale");
    markers.markers.push_back(std::move(m));
  }
  return Status::Ok();
}

}  // namespace affordflow::dds
