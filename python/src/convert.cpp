#include "convert.h"

#include <pybind11/stl.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "affordflow/engine/port_types.h"

namespace affordflow::python {

namespace {

std::string py_type_name(py::handle obj) {
  return py::str(py::type::handle_of(obj).attr("__name__")).cast<std::string>();
}

std::string shape_text(const py::array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i);
  if (a.ndim() == 1) s << ",";
  s << ")";
  return s.str();
}

void make_read_only(py::array& a) {
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
}

/// A C-contiguous array of T converted from `obj` (a copy only when it has another dtype or
/// layout), or a type_error naming `what`.
template <class T>
py::array_t<T, py::array::c_style | py::array::forcecast> numbers(py::handle obj,
                                                                  const std::string& what) {
  auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) throw py::type_error(what + " must be an array of numbers, not " + py_type_name(obj));
  return a;
}

std::vector<Eigen::Vector3f> vec3_from(py::handle obj, const std::string& what) {
  auto a = numbers<float>(obj, what);
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error(what + " must have shape (N, 3), not " + shape_text(a));
  std::vector<Eigen::Vector3f> out(static_cast<size_t>(a.shape(0)));
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "Vector3f is three packed floats");
  if (!out.empty())
    std::memcpy(static_cast<void*>(out.data()), a.data(), out.size() * sizeof(Eigen::Vector3f));
  return out;
}

std::vector<uint32_t> rgb_from(py::handle obj, size_t n, const std::string& what) {
  py::array any = py::array::ensure(obj);
  if (!any) throw py::type_error(what + " must be an array, not " + py_type_name(obj));
  std::vector<uint32_t> out;
  if (any.ndim() == 2 && any.shape(1) == 3) {
    auto a = numbers<uint8_t>(obj, what);
    out.resize(static_cast<size_t>(a.shape(0)));
    const uint8_t* p = a.data();
    for (size_t i = 0; i < out.size(); ++i)
      out[i] = (uint32_t{p[3 * i]} << 16) | (uint32_t{p[3 * i + 1]} << 8) | p[3 * i + 2];
  } else if (any.ndim() == 1) {
    auto a = numbers<uint32_t>(obj, what);
    out.assign(a.data(), a.data() + a.shape(0));
    for (uint32_t c : out)
      if (c > 0xFFFFFFu) throw py::value_error(what + ": colours are 0xRRGGBB (at most 0xFFFFFF)");
  } else {
    throw py::value_error(what + " must have shape (N,) of 0xRRGGBB or (N, 3) of uint8, not " +
                          shape_text(any));
  }
  if (out.size() != n)
    throw py::value_error(what + " has " + std::to_string(out.size()) + " colours for " +
                          std::to_string(n) + " points");
  return out;
}

PointCloud make_cloud(py::handle points, py::handle normals, py::handle rgb, std::string frame,
                      const std::string& where) {
  PointCloud c;
  c.frame = std::move(frame);
  c.points = vec3_from(points, where + ": points");
  if (!normals.is_none()) {
    c.normals = vec3_from(normals, where + ": normals");
    if (c.normals.size() != c.points.size())
      throw py::value_error(where + ": " + std::to_string(c.normals.size()) + " normals for " +
                            std::to_string(c.points.size()) + " points");
  }
  if (!rgb.is_none()) c.rgb = rgb_from(rgb, c.points.size(), where + ": rgb");
  return c;
}

bool parse_encoding(const std::string& name, PixelFormat* out) {
  static const std::pair<const char*, PixelFormat> kNames[] = {
      {"mono8", PixelFormat::kGray8},     {"rgb8", PixelFormat::kRgb8},
      {"16UC1", PixelFormat::kDepth16Mm}, {"32FC1", PixelFormat::kDepth32F},
      {"label16", PixelFormat::kLabel16},
  };
  for (const auto& [n, f] : kNames) {
    if (name == n) {
      *out = f;
      return true;
    }
  }
  return false;
}

template <class T>
Image image_from(py::handle obj, PixelFormat f, int channels, const std::string& where) {
  auto a = numbers<T>(obj, where + ": the image");
  const bool ok = channels == 1 ? a.ndim() == 2 : (a.ndim() == 3 && a.shape(2) == channels);
  if (!ok)
    throw py::value_error(where + ": a " + encoding_name(f) + " image has shape " +
                          (channels == 1 ? "(H, W)" : "(H, W, " + std::to_string(channels) + ")") +
                          ", not " + shape_text(a));
  if (a.shape(0) > std::numeric_limits<int>::max() || a.shape(1) > std::numeric_limits<int>::max())
    throw py::value_error(where + ": the image is too large");
  Image img(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)), f);
  if (!img.data.empty()) std::memcpy(img.data.data(), a.data(), img.data.size());
  return img;
}

Image make_image(py::handle array, const std::string& encoding, std::string frame,
                 const std::string& where) {
  PixelFormat f = PixelFormat::kGray8;
  if (!encoding.empty()) {
    if (!parse_encoding(encoding, &f))
      throw py::value_error(where + ": unknown encoding '" + encoding +
                            "' (mono8, rgb8, 16UC1 (depth, mm), 32FC1 (depth, m), label16)");
  } else {
    py::array a = py::array::ensure(array);
    if (!a)
      throw py::type_error(where + ": the image must be an array, not " + py_type_name(array));
    const char kind = a.dtype().kind();
    const auto size = a.dtype().itemsize();
    if (kind == 'u' && size == 1) {
      f = a.ndim() == 3 ? PixelFormat::kRgb8 : PixelFormat::kGray8;
    } else if (kind == 'u' && size == 2) {
      f = PixelFormat::kDepth16Mm;
    } else if (kind == 'f') {
      f = PixelFormat::kDepth32F;
    } else {
      throw py::type_error(where + ": cannot tell the encoding of a " +
                           py::str(a.dtype()).cast<std::string>() +
                           " array: give encoding= (mono8, rgb8, 16UC1, 32FC1, label16)");
    }
  }
  Image img;
  switch (f) {
    case PixelFormat::kGray8:
      img = image_from<uint8_t>(array, f, 1, where);
      break;
    case PixelFormat::kRgb8:
      img = image_from<uint8_t>(array, f, 3, where);
      break;
    case PixelFormat::kDepth16Mm:
    case PixelFormat::kLabel16:
      img = image_from<uint16_t>(array, f, 1, where);
      break;
    case PixelFormat::kDepth32F:
      img = image_from<float>(array, f, 1, where);
      break;
  }
  img.frame = std::move(frame);
  return img;
}

py::array image_view(const Image& img, py::handle owner) {
  std::vector<py::ssize_t> shape{img.height, img.width};
  py::dtype dt = py::dtype::of<uint8_t>();
  switch (img.format) {
    case PixelFormat::kGray8:
      break;
    case PixelFormat::kRgb8:
      shape.push_back(3);
      break;
    case PixelFormat::kDepth16Mm:
    case PixelFormat::kLabel16:
      dt = py::dtype::of<uint16_t>();
      break;
    case PixelFormat::kDepth32F:
      dt = py::dtype::of<float>();
      break;
  }
  if (img.data.empty()) return py::array(dt, shape);
  py::array a(dt, shape, img.data.data(), owner);
  make_read_only(a);
  return a;
}

py::object record_to_python(const Record& r) {
  py::dict d;
  const size_t n = r.columns ? r.columns->size() : 0;
  for (size_t i = 0; i < n && i < r.values.size(); ++i) {
    py::str key((*r.columns)[i]);
    const RecordValue& v = r.values[i];
    if (const double* x = std::get_if<double>(&v)) {
      d[key] = py::float_(*x);
    } else if (const int64_t* k = std::get_if<int64_t>(&v)) {
      d[key] = py::int_(*k);
    } else {
      d[key] = py::str(std::get<std::string>(v));
    }
  }
  return d;
}

Record record_from_python(py::handle obj, const std::string& where, ColumnsCache* cache) {
  if (!py::isinstance<py::dict>(obj))
    throw py::type_error(where + ": a Record is a dict of column: value, not " + py_type_name(obj));
  py::dict d = py::reinterpret_borrow<py::dict>(obj);
  std::vector<std::string> columns;
  Record r;
  for (auto [k, v] : d) {
    if (!py::isinstance<py::str>(k))
      throw py::type_error(where + ": Record column names are str, not " + py_type_name(k));
    std::string name = k.cast<std::string>();
    columns.push_back(name);
    if (py::isinstance<py::str>(v)) {
      r.values.emplace_back(v.cast<std::string>());
    } else if (py::isinstance<py::float_>(v)) {
      r.values.emplace_back(v.cast<double>());
    } else if (py::hasattr(v, "__index__")) {  // int, bool, numpy integers
      try {
        r.values.emplace_back(py::reinterpret_borrow<py::object>(v).cast<int64_t>());
      } catch (const py::cast_error&) {
        throw py::value_error(where + ": column '" + name + "': the integer is outside int64");
      }
    } else if (py::hasattr(v, "__float__")) {  // numpy floats
      r.values.emplace_back(py::reinterpret_borrow<py::object>(v).cast<double>());
    } else {
      throw py::type_error(where + ": column '" + name +
                           "': a Record holds int, float or str, not " + py_type_name(v));
    }
  }
  if (cache && cache->columns && *cache->columns == columns) {
    r.columns = cache->columns;
  } else {
    r.columns = std::make_shared<const std::vector<std::string>>(std::move(columns));
    if (cache) cache->columns = r.columns;
  }
  return r;
}

FeatureVector feature_vector_from(py::handle values, py::handle names, std::string descriptor,
                                  const std::string& where) {
  auto a = numbers<float>(values, where + ": values");
  if (a.ndim() != 1) throw py::value_error(where + ": values must be 1-D, not " + shape_text(a));
  FeatureVector fv;
  fv.descriptor = std::move(descriptor);
  fv.values.assign(a.data(), a.data() + a.shape(0));
  if (!names.is_none()) {
    auto list = names.cast<std::vector<std::string>>();
    if (list.size() != fv.values.size())
      throw py::value_error(where + ": " + std::to_string(list.size()) + " names for " +
                            std::to_string(fv.values.size()) + " values");
    fv.names = std::make_shared<const std::vector<std::string>>(std::move(list));
  }
  return fv;
}

CameraIntrinsics intrinsics_from(py::handle obj, const std::string& where) {
  CameraIntrinsics k;
  if (obj.is_none()) return k;
  if (!py::isinstance<py::dict>(obj))
    throw py::type_error(where + ": intrinsics are a dict (width, height, fx, fy, cx, cy)");
  py::dict d = py::reinterpret_borrow<py::dict>(obj);
  for (auto [key, v] : d) {
    const std::string name = py::str(key).cast<std::string>();
    if (name == "width") {
      k.width = v.cast<int>();
    } else if (name == "height") {
      k.height = v.cast<int>();
    } else if (name == "fx") {
      k.fx = v.cast<double>();
    } else if (name == "fy") {
      k.fy = v.cast<double>();
    } else if (name == "cx") {
      k.cx = v.cast<double>();
    } else if (name == "cy") {
      k.cy = v.cast<double>();
    } else {
      throw py::value_error(where + ": unknown intrinsic '" + name +
                            "' (width, height, fx, fy, cx, cy)");
    }
  }
  return k;
}

py::dict intrinsics_dict(const CameraIntrinsics& k) {
  py::dict d;
  d["width"] = k.width;
  d["height"] = k.height;
  d["fx"] = k.fx;
  d["fy"] = k.fy;
  d["cx"] = k.cx;
  d["cy"] = k.cy;
  return d;
}

/// An image member of a shared view, sharing the view's ownership (None when empty).
py::object member_image(const std::shared_ptr<const CameraView>& view, const Image& member) {
  if (member.empty()) return py::none();
  return py::cast(PyImage{std::shared_ptr<const Image>(view, &member)});
}

/// A CameraInfo as a dict: frame, width, height, distortion_model, D (list), K (3, 3), R (3, 3),
/// P (3, 4) float64 arrays, binning_x, binning_y, roi {x_offset, y_offset, width, height,
/// do_rectify}.
py::dict camera_info_dict(const CameraInfo& c) {
  auto matrix = [](const double* v, py::ssize_t rows, py::ssize_t cols) {
    py::array_t<double> a({rows, cols});
    std::memcpy(a.mutable_data(), v, static_cast<size_t>(rows * cols) * sizeof(double));
    return a;
  };
  py::dict d;
  d["frame"] = c.frame;
  d["width"] = c.width;
  d["height"] = c.height;
  d["distortion_model"] = c.distortion_model;
  d["D"] = c.D;
  d["K"] = matrix(c.K.data(), 3, 3);
  d["R"] = matrix(c.R.data(), 3, 3);
  d["P"] = matrix(c.P.data(), 3, 4);
  d["binning_x"] = c.binning_x;
  d["binning_y"] = c.binning_y;
  py::dict roi;
  roi["x_offset"] = c.roi_x_offset;
  roi["y_offset"] = c.roi_y_offset;
  roi["width"] = c.roi_width;
  roi["height"] = c.roi_height;
  roi["do_rectify"] = c.roi_do_rectify;
  d["roi"] = roi;
  return d;
}

template <size_t N>
void fixed_from(py::handle obj, std::array<double, N>& out, const std::string& what) {
  auto a = numbers<double>(obj, what);
  if (static_cast<size_t>(a.size()) != N)
    throw py::value_error(what + " has " + std::to_string(a.size()) + " values, not " +
                          std::to_string(N));
  std::memcpy(out.data(), a.data(), N * sizeof(double));
}

CameraInfo camera_info_from(py::handle obj, const std::string& where) {
  if (!py::isinstance<py::dict>(obj))
    throw py::type_error(where + ": a CameraInfo is a dict (width, height, K, D, ...), not " +
                         py_type_name(obj));
  py::dict d = py::reinterpret_borrow<py::dict>(obj);
  for (const char* required : {"width", "height", "K"})
    if (!d.contains(required))
      throw py::value_error(where + ": a CameraInfo needs '" + std::string(required) + "'");
  CameraInfo c;
  c.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  try {
    for (auto [k, v] : d) {
      const std::string key = py::str(k).cast<std::string>();
      if (key == "frame") {
        c.frame = v.cast<std::string>();
      } else if (key == "width") {
        c.width = v.cast<int>();
      } else if (key == "height") {
        c.height = v.cast<int>();
      } else if (key == "distortion_model") {
        c.distortion_model = v.cast<std::string>();
      } else if (key == "D") {
        c.D = v.cast<std::vector<double>>();
      } else if (key == "K") {
        fixed_from(v, c.K, where + ": K");
      } else if (key == "R") {
        fixed_from(v, c.R, where + ": R");
      } else if (key == "P") {
        fixed_from(v, c.P, where + ": P");
      } else if (key == "binning_x") {
        c.binning_x = v.cast<uint32_t>();
      } else if (key == "binning_y") {
        c.binning_y = v.cast<uint32_t>();
      } else if (key == "roi") {
        py::dict roi = v.cast<py::dict>();
        if (roi.contains("x_offset")) c.roi_x_offset = roi["x_offset"].cast<uint32_t>();
        if (roi.contains("y_offset")) c.roi_y_offset = roi["y_offset"].cast<uint32_t>();
        if (roi.contains("width")) c.roi_width = roi["width"].cast<uint32_t>();
        if (roi.contains("height")) c.roi_height = roi["height"].cast<uint32_t>();
        if (roi.contains("do_rectify")) c.roi_do_rectify = roi["do_rectify"].cast<bool>();
      } else {
        throw py::value_error(where + ": unknown CameraInfo field '" + key +
                              "' (frame, width, height, distortion_model, D, K, R, P, binning_x, "
                              "binning_y, roi)");
      }
    }
  } catch (const py::cast_error& e) {
    throw py::value_error(where + ": a CameraInfo field has a value of the wrong kind or range (" +
                          e.what() + ")");
  }
  if (c.width < 0 || c.height < 0 || c.width > 65536 || c.height > 65536)
    throw py::value_error(where + ": a CameraInfo of " + std::to_string(c.width) + "x" +
                          std::to_string(c.height) + " pixels (0 to 65536 a side)");
  if (!d.contains("P")) {  // the unrectified camera's own projection
    c.P = {c.K[0], c.K[1], c.K[2], 0, c.K[3], c.K[4], c.K[5], 0, c.K[6], c.K[7], c.K[8], 0};
  }
  return c;
}

std::string registered_name(const Packet& p) {
  const PortTypeInfo* info = PortTypeRegistry::instance().find(p.type);
  return info ? info->name : std::string(p.type.name());
}

}  // namespace

const char* encoding_name(PixelFormat f) {
  switch (f) {
    case PixelFormat::kGray8:
      return "mono8";
    case PixelFormat::kRgb8:
      return "rgb8";
    case PixelFormat::kDepth16Mm:
      return "16UC1";
    case PixelFormat::kDepth32F:
      return "32FC1";
    case PixelFormat::kLabel16:
      return "label16";
  }
  return "?";
}

const std::vector<std::string>& python_port_types() {
  static const std::vector<std::string> kTypes = {
      "PointCloud", "Image", "FeatureVector", "Record", "CameraView", "CameraInfo", "Dataset"};
  return kTypes;
}

py::array vec3_view(const std::vector<Eigen::Vector3f>& v, py::handle owner) {
  if (v.empty()) return py::array(py::dtype::of<float>(), std::vector<py::ssize_t>{0, 3});
  py::array a(py::dtype::of<float>(),
              std::vector<py::ssize_t>{static_cast<py::ssize_t>(v.size()), 3},
              std::vector<py::ssize_t>{static_cast<py::ssize_t>(sizeof(Eigen::Vector3f)),
                                       static_cast<py::ssize_t>(sizeof(float))},
              v.front().data(), owner);
  make_read_only(a);
  return a;
}

py::array floats_view(const std::vector<float>& v, py::handle owner) {
  if (v.empty()) return py::array(py::dtype::of<float>(), std::vector<py::ssize_t>{0});
  py::array a(py::dtype::of<float>(), std::vector<py::ssize_t>{static_cast<py::ssize_t>(v.size())},
              v.data(), owner);
  make_read_only(a);
  return a;
}

py::array matrix_array(const Eigen::MatrixXd& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto w = a.mutable_unchecked<2>();
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) w(r, c) = m(r, c);
  return a;
}

py::array isometry_array(const Eigen::Isometry3d& T) {
  return matrix_array(Eigen::MatrixXd(T.matrix()));
}

Eigen::Isometry3d isometry_arg(py::handle obj, const std::string& where) {
  auto a = numbers<double>(obj, where);
  if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4)
    throw py::value_error(where + " must be a 4 x 4 homogeneous transform, not " + shape_text(a));
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = a.at(r, c);
  if (!m.allFinite() || m.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
    throw py::value_error(where + " must be finite with last row (0, 0, 0, 1)");
  Eigen::Isometry3d T;
  T.matrix() = m;
  return T;
}

py::object wrap(PointCloud cloud) {
  return py::cast(PyPointCloud{std::make_shared<const PointCloud>(std::move(cloud))});
}
py::object wrap(Image image) {
  return py::cast(PyImage{std::make_shared<const Image>(std::move(image))});
}
py::object wrap(FeatureVector vector) {
  return py::cast(PyFeatureVector{std::make_shared<const FeatureVector>(std::move(vector))});
}
py::object wrap(AffordanceDataset dataset) {
  return py::cast(PyDataset{std::make_shared<const AffordanceDataset>(std::move(dataset))});
}

std::shared_ptr<const PointCloud> cloud_arg(py::handle obj, const std::string& where,
                                            const std::string& frame) {
  if (py::isinstance<PyPointCloud>(obj)) return obj.cast<const PyPointCloud&>().value;
  return std::make_shared<const PointCloud>(make_cloud(obj, py::none(), py::none(), frame, where));
}

std::shared_ptr<const Image> image_arg(py::handle obj, const std::string& where,
                                       const std::string& encoding) {
  if (py::isinstance<PyImage>(obj)) return obj.cast<const PyImage&>().value;
  return std::make_shared<const Image>(make_image(obj, encoding, "", where));
}

std::string python_type_of(py::handle obj) {
  if (py::isinstance<PyPointCloud>(obj)) return "PointCloud";
  if (py::isinstance<PyImage>(obj)) return "Image";
  if (py::isinstance<PyFeatureVector>(obj)) return "FeatureVector";
  if (py::isinstance<PyDataset>(obj)) return "Dataset";
  if (py::isinstance<PyCameraView>(obj)) return "CameraView";
  if (py::isinstance<PyPacket>(obj)) return registered_name(obj.cast<const PyPacket&>().packet);
  if (py::isinstance<py::dict>(obj)) return "Record";
  if (py::isinstance<py::array>(obj)) {
    py::array a = py::reinterpret_borrow<py::array>(obj);
    if (a.ndim() == 2 && a.shape(1) == 3) return "PointCloud";
  }
  return "";
}

py::object to_python(const Packet& p) {
  if (p.empty()) return py::none();
  if (p.holds<PointCloud>()) return py::cast(PyPointCloud{p.share<PointCloud>()});
  if (p.holds<Image>()) return py::cast(PyImage{p.share<Image>()});
  if (p.holds<FeatureVector>()) return py::cast(PyFeatureVector{p.share<FeatureVector>()});
  if (p.holds<Record>()) return record_to_python(p.get<Record>());
  if (p.holds<AffordanceDataset>()) return py::cast(PyDataset{p.share<AffordanceDataset>()});
  if (p.holds<CameraView>()) return py::cast(PyCameraView{p.share<CameraView>()});
  if (p.holds<CameraInfo>()) return camera_info_dict(p.get<CameraInfo>());
  return py::cast(PyPacket{p});
}

Packet from_python(py::handle obj, const std::string& type_in, int64_t ts, const std::string& where,
                   ColumnsCache* columns) {
  std::string type = type_in;
  if (type.empty() || type == kAnyType) {
    type = python_type_of(obj);
    if (type.empty())
      throw py::type_error(where + ": cannot send a " + py_type_name(obj) +
                           " (affordflow.PointCloud, Image, FeatureVector, CameraView, Dataset, "
                           "Packet, a dict (Record) or an (N, 3) array (PointCloud))");
  }
  if (py::isinstance<PyPacket>(obj)) {
    Packet p = obj.cast<const PyPacket&>().packet;
    const std::string has = registered_name(p);
    if (has != type)
      throw py::type_error(where + ": expects a " + type + ", got an affordflow.Packet of " + has);
    p.timestamp_ns = ts;
    p.sequence = 0;
    return p;
  }
  if (type == "PointCloud") return make_packet<PointCloud>(cloud_arg(obj, where), ts);
  if (type == "Image") {
    if (!py::isinstance<PyImage>(obj) && !py::isinstance<py::array>(obj))
      throw py::type_error(where + ": expects an Image (affordflow.Image or an array), not " +
                           py_type_name(obj));
    return make_packet<Image>(image_arg(obj, where), ts);
  }
  if (type == "FeatureVector") {
    if (py::isinstance<PyFeatureVector>(obj))
      return make_packet<FeatureVector>(obj.cast<const PyFeatureVector&>().value, ts);
    return make_packet<FeatureVector>(feature_vector_from(obj, py::none(), "", where), ts);
  }
  if (type == "Record") return make_packet<Record>(record_from_python(obj, where, columns), ts);
  if (type == "Dataset") {
    if (!py::isinstance<PyDataset>(obj))
      throw py::type_error(where + ": expects an affordflow.Dataset, not " + py_type_name(obj));
    return make_packet<AffordanceDataset>(obj.cast<const PyDataset&>().value, ts);
  }
  if (type == "CameraInfo") return make_packet<CameraInfo>(camera_info_from(obj, where), ts);
  if (type == "CameraView") {
    if (!py::isinstance<PyCameraView>(obj))
      throw py::type_error(where + ": expects an affordflow.CameraView, not " + py_type_name(obj));
    return make_packet<CameraView>(obj.cast<const PyCameraView&>().value, ts);
  }
  throw py::type_error(where + ": port type " + type +
                       " has no Python class; only a value the engine gave (an affordflow.Packet "
                       "of that type) can be sent");
}

void register_types(py::module_& m) {
  py::class_<PyPointCloud>(m, "PointCloud",
                           "Points (metres) in a named frame, with optional unit normals and "
                           "0xRRGGBB colours. The arrays are read-only views of the engine's "
                           "buffer: no copy leaves the engine.")
      .def(py::init([](py::handle points, py::handle normals, py::handle rgb, std::string frame) {
             return PyPointCloud{std::make_shared<const PointCloud>(
                 make_cloud(points, normals, rgb, std::move(frame), "PointCloud"))};
           }),
           py::arg("points"), py::arg("normals") = py::none(), py::arg("rgb") = py::none(),
           py::arg("frame") = "",
           "points: (N, 3) metres (copied to float32); normals: (N, 3) or None; rgb: (N,) "
           "0xRRGGBB or (N, 3) uint8, or None; frame: e.g. 'hand', 'camera', 'tool'.")
      .def_property_readonly(
          "points",
          [](py::object self) {
            return vec3_view(self.cast<const PyPointCloud&>().value->points, self);
          },
          "(N, 3) float32, metres, read-only")
      .def_property_readonly(
          "normals",
          [](py::object self) -> py::object {
            const auto& c = *self.cast<const PyPointCloud&>().value;
            if (!c.has_normals()) return py::none();
            return vec3_view(c.normals, self);
          },
          "(N, 3) float32 unit normals, or None")
      .def_property_readonly(
          "rgb",
          [](py::object self) -> py::object {
            const auto& c = *self.cast<const PyPointCloud&>().value;
            if (!c.has_colors()) return py::none();
            py::array a(py::dtype::of<uint32_t>(),
                        std::vector<py::ssize_t>{static_cast<py::ssize_t>(c.rgb.size())},
                        c.rgb.data(), self);
            make_read_only(a);
            return a;
          },
          "(N,) uint32 0xRRGGBB, or None")
      .def_property_readonly("frame", [](const PyPointCloud& c) { return c.value->frame; })
      .def_property_readonly(
          "fields", [](const PyPointCloud& c) { return c.value->fields(); },
          "'normals', 'rgb' when present (what port contracts name)")
      .def("__len__", [](const PyPointCloud& c) { return c.value->size(); })
      .def("__repr__", [](const PyPointCloud& c) {
        std::string f;
        for (const auto& x : c.value->fields()) f += ", " + x;
        return "<affordflow.PointCloud " + std::to_string(c.value->size()) + " points, frame '" +
               c.value->frame + "'" + f + ">";
      });

  py::class_<PyImage>(m, "Image",
                      "Pixels with an encoding: mono8 (H, W) uint8, rgb8 (H, W, 3) uint8, 16UC1 "
                      "(H, W) uint16 depth in mm, 32FC1 (H, W) float32 depth in m, label16 (H, W) "
                      "uint16 labels. `array` is a read-only view of the engine's buffer.")
      .def(py::init([](py::handle array, std::string encoding, std::string frame) {
             return PyImage{std::make_shared<const Image>(
                 make_image(array, encoding, std::move(frame), "Image"))};
           }),
           py::arg("array"), py::arg("encoding") = "", py::arg("frame") = "",
           "encoding: '' infers it from the dtype (uint8: mono8 or rgb8, uint16: 16UC1, float: "
           "32FC1); label16 must be named.")
      .def_property_readonly(
          "array",
          [](py::object self) { return image_view(*self.cast<const PyImage&>().value, self); })
      .def_property_readonly("encoding",
                             [](const PyImage& i) { return encoding_name(i.value->format); })
      .def_property_readonly("frame", [](const PyImage& i) { return i.value->frame; })
      .def_property_readonly("width", [](const PyImage& i) { return i.value->width; })
      .def_property_readonly("height", [](const PyImage& i) { return i.value->height; })
      .def("__repr__", [](const PyImage& i) {
        return "<affordflow.Image " + std::to_string(i.value->width) + "x" +
               std::to_string(i.value->height) + " " + encoding_name(i.value->format) + ">";
      });

  py::class_<PyFeatureVector>(m, "FeatureVector",
                              "A named descriptor of one tool-pose (e.g. 'omsegi:BALAN', 296 "
                              "values), with optional per-value names.")
      .def(py::init([](py::handle values, py::handle names, std::string descriptor) {
             return PyFeatureVector{std::make_shared<const FeatureVector>(
                 feature_vector_from(values, names, std::move(descriptor), "FeatureVector"))};
           }),
           py::arg("values"), py::arg("names") = py::none(), py::arg("descriptor") = "")
      .def_property_readonly(
          "values",
          [](py::object self) {
            return floats_view(self.cast<const PyFeatureVector&>().value->values, self);
          },
          "(D,) float32, read-only")
      .def_property_readonly("names",
                             [](const PyFeatureVector& f) -> py::object {
                               if (!f.value->names) return py::none();
                               return py::cast(*f.value->names);
                             })
      .def_property_readonly("descriptor",
                             [](const PyFeatureVector& f) { return f.value->descriptor; })
      .def("__len__", [](const PyFeatureVector& f) { return f.value->values.size(); })
      .def("__repr__", [](const PyFeatureVector& f) {
        return "<affordflow.FeatureVector '" + f.value->descriptor + "', " +
               std::to_string(f.value->values.size()) + " values>";
      });

  py::class_<PyCameraView>(m, "CameraView",
                           "One depth camera frame of a held tool: depth (32FC1 m or 16UC1 mm), "
                           "optional label and colour images, pinhole intrinsics (pixels) and "
                           "the camera's and hand's poses in the robot frame (4 x 4, metres).")
      .def(py::init([](py::handle depth, py::handle intrinsics, py::handle T_robot_camera,
                       py::handle T_robot_hand, py::handle label, py::handle color) {
             CameraView v;
             v.depth = *image_arg(depth, "CameraView: depth");
             if (v.depth.format != PixelFormat::kDepth32F &&
                 v.depth.format != PixelFormat::kDepth16Mm)
               throw py::value_error("CameraView: depth must be 32FC1 (m) or 16UC1 (mm)");
             v.intrinsics = intrinsics_from(intrinsics, "CameraView");
             if (!T_robot_camera.is_none())
               v.T_robot_camera = isometry_arg(T_robot_camera, "CameraView: T_robot_camera");
             if (!T_robot_hand.is_none())
               v.T_robot_hand = isometry_arg(T_robot_hand, "CameraView: T_robot_hand");
             if (!label.is_none()) v.label = *image_arg(label, "CameraView: label", "label16");
             if (!color.is_none()) v.color = *image_arg(color, "CameraView: color", "rgb8");
             return PyCameraView{std::make_shared<const CameraView>(std::move(v))};
           }),
           py::arg("depth"), py::arg("intrinsics") = py::none(),
           py::arg("T_robot_camera") = py::none(), py::arg("T_robot_hand") = py::none(),
           py::arg("label") = py::none(), py::arg("color") = py::none())
      .def_property_readonly(
          "depth", [](const PyCameraView& v) { return member_image(v.value, v.value->depth); })
      .def_property_readonly(
          "label", [](const PyCameraView& v) { return member_image(v.value, v.value->label); })
      .def_property_readonly(
          "color", [](const PyCameraView& v) { return member_image(v.value, v.value->color); })
      .def_property_readonly(
          "intrinsics", [](const PyCameraView& v) { return intrinsics_dict(v.value->intrinsics); })
      .def_property_readonly(
          "T_robot_camera",
          [](const PyCameraView& v) { return isometry_array(v.value->T_robot_camera); })
      .def_property_readonly(
          "T_robot_hand",
          [](const PyCameraView& v) { return isometry_array(v.value->T_robot_hand); })
      .def_property_readonly("tool_pose", [](const PyCameraView& v) { return v.value->tool_pose; })
      .def_property_readonly("view", [](const PyCameraView& v) { return v.value->view; })
      .def("__repr__", [](const PyCameraView& v) {
        return "<affordflow.CameraView " + std::to_string(v.value->depth.width) + "x" +
               std::to_string(v.value->depth.height) + ", tool-pose " +
               std::to_string(v.value->tool_pose) + ", view " + std::to_string(v.value->view) + ">";
      });

  py::class_<PyDataset>(m, "Dataset",
                        "The trials of a tool-use experiment: one row per tool-pose trial, its "
                        "effect (m) under each action and its feature vectors by preset.")
      .def_property_readonly("action", [](const PyDataset& d) { return d.value->action; })
      .def_property_readonly(
          "action_values", [](const PyDataset& d) { return d.value->action_values; },
          "one per effect column (drag: direction, degrees)")
      .def_property_readonly(
          "effects", [](const PyDataset& d) { return matrix_array(d.value->effects); },
          "(trials, actions) float64, metres")
      .def_property_readonly(
          "features",
          [](const PyDataset& d) {
            py::dict out;
            for (const auto& [name, f] : d.value->features) out[py::str(name)] = matrix_array(f);
            return out;
          },
          "preset name -> (trials, D) float64")
      .def(
          "columns",
          [](const PyDataset& d) {
            // The columns of trials.csv, each a list or an array.
            const auto& ds = *d.value;
            py::dict out;
            std::vector<std::string> tool, family;
            std::vector<double> phi, delta;
            std::vector<int64_t> trial;
            for (const auto& t : ds.trials) {
              tool.push_back(t.tool);
              family.push_back(t.family);
              phi.push_back(t.phi_deg);
              delta.push_back(t.delta_cm);
              trial.push_back(t.trial);
            }
            out["tool"] = tool;
            out["family"] = family;
            out["phi"] = py::array_t<double>(static_cast<py::ssize_t>(phi.size()), phi.data());
            out["delta"] =
                py::array_t<double>(static_cast<py::ssize_t>(delta.size()), delta.data());
            out["trial"] =
                py::array_t<int64_t>(static_cast<py::ssize_t>(trial.size()), trial.data());
            for (Eigen::Index k = 0; k < ds.effects.cols(); ++k) {
              std::vector<double> col(ds.effects.col(k).data(),
                                      ds.effects.col(k).data() + ds.effects.rows());
              out[py::str("eff_" + std::to_string(k))] =
                  py::array_t<double>(static_cast<py::ssize_t>(col.size()), col.data());
            }
            for (const auto& [name, f] : ds.features) {
              for (Eigen::Index k = 0; k < f.cols(); ++k) {
                std::vector<double> col(f.col(k).data(), f.col(k).data() + f.rows());
                out[py::str(name + "_" + std::to_string(k))] =
                    py::array_t<double>(static_cast<py::ssize_t>(col.size()), col.data());
              }
            }
            return out;
          },
          "the columns of trials.csv (tool, family, phi, delta, trial, eff_K, PRESET_K) as a "
          "dict of lists and arrays: pandas.DataFrame(dataset.columns()) is the table")
      .def_property_readonly("tools",
                             [](const PyDataset& d) {
                               std::vector<std::string> out;
                               for (const auto& t : d.value->trials) out.push_back(t.tool);
                               return out;
                             })
      .def("__len__", [](const PyDataset& d) { return d.value->size(); })
      .def("__repr__", [](const PyDataset& d) {
        std::string presets;
        for (const auto& [name, f] : d.value->features)
          presets += (presets.empty() ? "" : ", ") + name;
        return "<affordflow.Dataset " + std::to_string(d.value->size()) + " trials, " +
               std::to_string(d.value->actions()) + " actions, features " + presets + ">";
      });

  py::class_<PyPacket>(m, "Packet",
                       "A value of a port type Python has no class for: it can be forwarded "
                       "(emitted or fed) but not looked into.")
      .def_property_readonly("type", [](const PyPacket& p) { return registered_name(p.packet); })
      .def_property_readonly("timestamp", [](const PyPacket& p) { return p.packet.timestamp_ns; })
      .def("__repr__", [](const PyPacket& p) {
        return "<affordflow.Packet of " + registered_name(p.packet) + ">";
      });
}

}  // namespace affordflow::python
