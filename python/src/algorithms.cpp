// affordflow.algorithms: the project's algorithms called directly from Python, without a graph:
// files, normals, OMS-EGI, 2D shape features, tool incorporation (tool frame, canonization, pose
// estimation), the simulator (tools, drag and pull, depth camera views) and learning (SOM, GRNN,
// datasets, saved models). Each function converts its Python arguments to C++ values first, then
// releases the GIL for the C++ work (no Python object is touched without it), then wraps the
// result. Bad arguments raise TypeError (wrong kind of object) or ValueError (wrong shape, value
// or frame), with a message that starts with the function's name; a missing file raises
// FileNotFoundError.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "affordflow/sim/camera.h"
#include "affordflow/sim/grasp.h"
#include "affordflow/sim/tool_model.h"
#include "affordflow/sim/world.h"
#include "convert.h"
#include "features/normals.h"
#include "features/omsegi.h"
#include "features/shape2d.h"
#include "io/cloud_io.h"
#include "io/image_io.h"
#include "learning/dataset_io.h"
#include "learning/grnn.h"
#include "learning/model.h"
#include "learning/som.h"
#include "module.h"
#include "perception/cloud_filters.h"
#include "perception/incorporation.h"
#include "perception/tool_frame.h"

namespace affordflow::python {

namespace {

namespace fs = std::filesystem;
using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// ---- argument and result helpers ----------------------------------------------------------------

std::string type_name(py::handle obj) {
  return py::str(py::type::handle_of(obj).attr("__name__")).cast<std::string>();
}

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

[[noreturn]] void raise_python(PyObject* type, const std::string& message) {
  PyErr_SetString(type, message.c_str());
  throw py::error_already_set();
}

/// FileNotFoundError when nothing is at `path`.
void require_path(const std::string& path, const std::string& where) {
  std::error_code ec;
  if (!fs::exists(path, ec))
    raise_python(PyExc_FileNotFoundError, where + ": " + path + ": no such file");
}

/// Runs f() without the GIL (f must not touch Python objects). An exception it throws (other
/// than bad_alloc) becomes a ValueError naming `where`, raised once the GIL is held again.
template <class F>
auto without_gil(const std::string& where, F&& f) -> decltype(f()) {
  std::optional<decltype(f())> out;
  std::string error;
  {
    py::gil_scoped_release release;
    try {
      out.emplace(f());
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  if (!out) throw py::value_error(where + ": " + error);
  return std::move(*out);
}

/// A float64 matrix from an array-like: 2-D (rows, columns), or, when `one_row` is given, also
/// 1-D as one row (*one_row tells which). NaN or infinite values are a ValueError.
Eigen::MatrixXd matrix_arg(py::handle obj, const std::string& what, bool* one_row = nullptr) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a) throw py::type_error(what + " must be an array of numbers, not " + type_name(obj));
  if (one_row) *one_row = a.ndim() == 1;
  if (!(a.ndim() == 2 || (one_row && a.ndim() == 1)))
    throw py::value_error(what + " must be " + (one_row ? "1-D or 2-D" : "2-D (rows, columns)") +
                          ", not of shape " + shape_of(a));
  const Eigen::Index rows = a.ndim() == 2 ? a.shape(0) : 1;
  const Eigen::Index cols = a.ndim() == 2 ? a.shape(1) : a.shape(0);
  Eigen::MatrixXd m = Eigen::Map<const RowMatrixXd>(a.data(), rows, cols);
  if (!m.allFinite()) throw py::value_error(what + " has NaN or infinite values");
  return m;
}

/// A vector of `n` finite numbers from a sequence or array.
Eigen::VectorXd vector_arg(py::handle obj, Eigen::Index n, const std::string& what) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a)
    throw py::type_error(what + " must be " + std::to_string(n) + " numbers, not " +
                         type_name(obj));
  if (a.ndim() != 1 || a.shape(0) != n)
    throw py::value_error(what + " must be " + std::to_string(n) + " numbers, not of shape " +
                          shape_of(a));
  Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(a.data(), n);
  if (!v.allFinite()) throw py::value_error(what + " has NaN or infinite values");
  return v;
}

Eigen::Vector3d vec3_arg(py::handle obj, const std::string& what) {
  return vector_arg(obj, 3, what);
}

py::array vector_array(const Eigen::VectorXd& v) {
  return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
}

py::array row_array(const Eigen::MatrixXd& m, Eigen::Index row) {
  return vector_array(m.row(row).transpose());
}

/// A cloud: an affordflow.PointCloud (shared), or an (N, 3) array taken to be in `array_frame`
/// when given, else in `frame`. `array_frame` given with a PointCloud must be its frame.
std::shared_ptr<const PointCloud> cloud_in(py::handle obj, const std::string& where,
                                           const std::string& frame,
                                           const std::optional<std::string>& array_frame) {
  if (array_frame && py::isinstance<PyPointCloud>(obj)) {
    const std::string& has = obj.cast<const PyPointCloud&>().value->frame;
    if (has != *array_frame)
      throw py::value_error(where + ": frame='" + *array_frame +
                            "' names the frame of an (N, 3) array, but this PointCloud is in " +
                            (has.empty() ? std::string("no frame") : "frame '" + has + "'"));
  }
  return cloud_arg(obj, where, array_frame.value_or(frame));
}

/// A cloud (as cloud_in) that must be in `frame` when it is not empty, as the node adapters
/// require.
std::shared_ptr<const PointCloud> framed_cloud(
    py::handle obj, const std::string& where, const std::string& frame,
    const std::optional<std::string>& array_frame = std::nullopt) {
  std::shared_ptr<const PointCloud> c = cloud_in(obj, where, frame, array_frame);
  if (!frame.empty() && c->frame != frame)
    throw py::value_error(
        where + ": expected a cloud in frame '" + frame + "', got " +
        (c->frame.empty() ? std::string("a cloud without a frame") : "frame '" + c->frame + "'") +
        " (an (N, 3) array is taken to be in frame '" + frame +
        "'; a PointCloud states its own: PointCloud(points, frame='" + frame +
        "') or read_cloud(path, frame='" + frame + "'))");
  return c;
}

/// Normal estimation options as the estimate_normals node's parameters (k nearest, or radius).
NormalOptions normal_options(int k, std::optional<double> radius, py::handle viewpoint,
                             const std::string& search, const std::string& where) {
  NormalOptions o;
  if (k < 1 || k > 100000)
    throw py::value_error(where + ": k must be in 1 .. 100000, not " + std::to_string(k));
  if (radius) {
    if (k != o.neighbours.k)
      throw py::value_error(where +
                            ": give k (the k nearest neighbours) or radius (every point within "
                            "it), not both");
    if (!(*radius >= 1e-6 && *radius <= 100.0))
      throw py::value_error(where + ": radius must be in [1e-6, 100] metres, not " + num(*radius));
    o.neighbours.kind = NeighbourQuery::Kind::kRadius;
    o.neighbours.radius = static_cast<float>(*radius);
  } else {
    o.neighbours.kind = NeighbourQuery::Kind::kNearest;
    o.neighbours.k = k;
  }
  o.viewpoint = vec3_arg(viewpoint, where + ": viewpoint").cast<float>();
  if (!parse_neighbour_backend(search, &o.backend))
    throw py::value_error(where + ": search must be 'grid' or 'kdtree', not '" + search + "'");
  return o;
}

// ---- features -----------------------------------------------------------------------------------

/// preset None = BALAN, or custom when depth and bins are given.
OmsEgiSpec omsegi_spec_arg(const std::optional<std::string>& preset, std::optional<int> depth,
                           std::optional<int> bins, const std::string& where) {
  OmsEgiSpec spec;
  const bool custom_preset = preset && lower(*preset) == "custom";
  if (depth || bins || custom_preset) {
    if (preset && !custom_preset)
      throw py::value_error(where + ": depth and bins are set by preset " + *preset +
                            ": leave them out, or give preset='custom' (or no preset)");
    if (!depth || !bins)
      throw py::value_error(where +
                            ": a custom OMS-EGI needs both depth (D >= 0) and bins (N >= 1)");
    spec.depth = *depth;
    spec.bins = *bins;
    if (std::string e = check_omsegi_spec(spec); !e.empty())
      throw py::value_error(where + ": " + e);
    return spec;
  }
  const std::string name = preset.value_or("BALAN");
  if (!omsegi_preset(name, &spec))
    throw py::value_error(where + ": unknown preset '" + name +
                          "' (BALAN, OCCUP, EGI, or custom with depth and bins)");
  return spec;
}

OmsEgiVariant variant_arg(const std::string& variant, const std::string& where) {
  if (variant == "oriented") return OmsEgiVariant::kOriented;
  if (variant == "canonical") return OmsEgiVariant::kCanonical;
  throw py::value_error(where +
                        ": variant must be 'oriented' (a cloud in frame 'hand') or "
                        "'canonical' (frame 'tool'), not '" +
                        variant + "'");
}

/// The value names of a spec, made once per spec and shared by every vector of it (making the
/// 296 names of BALAN took longer than OMS-EGI itself on a cloud with normals).
std::shared_ptr<const std::vector<std::string>> shared_omsegi_names(const OmsEgiSpec& spec) {
  static std::mutex mu;
  static std::map<std::pair<int, int>, std::shared_ptr<const std::vector<std::string>>> cache;
  std::lock_guard lock(mu);
  auto& names = cache[{spec.depth, spec.bins}];
  if (!names) names = std::make_shared<const std::vector<std::string>>(omsegi_value_names(spec));
  return names;
}

py::object omsegi_vector(const OmsEgiSpec& spec, OmsEgiVariant variant, std::vector<float> values) {
  FeatureVector fv;
  fv.descriptor = omsegi_descriptor(spec, variant);
  fv.values = std::move(values);
  fv.names = shared_omsegi_names(spec);
  return wrap(std::move(fv));
}

/// A gray 8-bit mask: an affordflow.Image (mono8) or a uint8 (0 / 255) or bool (H, W) array.
std::shared_ptr<const Image> mask_arg(py::handle obj, const std::string& where) {
  if (py::isinstance<PyImage>(obj)) {
    std::shared_ptr<const Image> img = obj.cast<const PyImage&>().value;
    if (img->format != PixelFormat::kGray8)
      throw py::value_error(where + ": a mask is a mono8 image, not " + encoding_name(img->format));
    return img;
  }
  if (!py::isinstance<py::array>(obj))
    throw py::type_error(where +
                         " must be an affordflow.Image (mono8) or a uint8 or bool numpy "
                         "array, not " +
                         type_name(obj));
  const py::dtype dt = py::reinterpret_borrow<py::array>(obj).dtype();
  if (dt.kind() == 'b') {
    auto b = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(obj);
    if (!b || b.ndim() != 2)
      throw py::value_error(where + ": a mask has shape (H, W), not " +
                            shape_of(py::reinterpret_borrow<py::array>(obj)));
    if (b.shape(0) > (1 << 20) || b.shape(1) > (1 << 20))
      throw py::value_error(where + ": the mask is too large");
    Image img(static_cast<int>(b.shape(1)), static_cast<int>(b.shape(0)), PixelFormat::kGray8);
    const bool* p = b.data();
    for (size_t i = 0; i < img.data.size(); ++i) img.data[i] = p[i] ? 255 : 0;
    return std::make_shared<const Image>(std::move(img));
  }
  if (dt.kind() != 'u' || dt.itemsize() != 1)
    throw py::type_error(where + ": a mask array must be uint8 (0 / 255) or bool, not " +
                         py::str(py::handle(dt)).cast<std::string>());
  return image_arg(obj, where, "mono8");
}

Eigen::Vector2d pixel_arg(py::handle obj, const std::string& what) {
  return vector_arg(obj, 2, what);
}

// ---- perception ---------------------------------------------------------------------------------

py::dict grasp_dict(const GraspAngles& g, py::dict d = py::dict()) {
  d["phi_deg"] = g.phi_deg;
  d["delta_cm"] = g.delta_cm;
  d["tilt_deg"] = g.tilt_deg;
  d["roll_deg"] = g.roll_deg;
  return d;
}

py::dict frame_dict(const ToolFrame& f, size_t points) {
  py::dict d;
  d["points"] = points;
  d["stick"] = f.stick;
  d["centroid"] = vector_array(f.centroid);
  d["axes"] = matrix_array(f.axes);
  d["eigenvalues"] = vector_array(f.eigenvalues);
  d["base"] = isometry_array(f.base);
  d["tooltip"] = vector_array(f.tooltip);
  d["symmetry_mirror_m"] = f.symmetry_mirror_m;
  d["other_mirror_m"] = f.other_mirror_m;
  return grasp_dict(grasp_angles(f.base), d);
}

/// The hand-frame filters of depth_to_hand_cloud / reconstruct_tool / estimate_pose.
ViewCloudParams view_params(ViewCloudParams p, py::handle crop_min, py::handle crop_max,
                            double hand_radius, double near_range, const std::string& where) {
  const Eigen::Vector3d lo = vec3_arg(crop_min, where + ": crop_min");
  const Eigen::Vector3d hi = vec3_arg(crop_max, where + ": crop_max");
  if (!(lo.array() < hi.array()).all())
    throw py::value_error(where + ": crop_min must be below crop_max on every axis");
  if (!(hand_radius >= 0 && hand_radius <= 0.3))
    throw py::value_error(where + ": hand_radius must be in [0, 0.3] metres, not " +
                          num(hand_radius));
  if (!(near_range >= 0.01 && near_range <= 2.0))
    throw py::value_error(where + ": near_range must be in [0.01, 2] metres, not " +
                          num(near_range));
  p.crop_min = lo.cast<float>();
  p.crop_max = hi.cast<float>();
  p.hand_radius_m = static_cast<float>(hand_radius);
  p.segment.near_range_m = near_range;
  return p;
}

/// One affordflow.CameraView or a list / tuple of them.
std::vector<std::shared_ptr<const CameraView>> views_arg(py::handle obj, const std::string& where) {
  std::vector<std::shared_ptr<const CameraView>> views;
  if (py::isinstance<PyCameraView>(obj)) {
    views.push_back(obj.cast<const PyCameraView&>().value);
    return views;
  }
  if (!py::isinstance<py::list>(obj) && !py::isinstance<py::tuple>(obj))
    throw py::type_error(where + " must be an affordflow.CameraView or a list of them, not " +
                         type_name(obj));
  for (py::handle v : obj) {
    if (!py::isinstance<PyCameraView>(v))
      throw py::type_error(where + " must hold affordflow.CameraView objects, not " + type_name(v));
    views.push_back(v.cast<const PyCameraView&>().value);
  }
  if (views.empty()) throw py::value_error(where + ": no views");
  return views;
}

std::vector<const CameraView*> pointers(const std::vector<std::shared_ptr<const CameraView>>& v) {
  std::vector<const CameraView*> out;
  for (const auto& p : v) out.push_back(p.get());
  return out;
}

// ---- simulator ----------------------------------------------------------------------------------

struct PyTool {
  std::shared_ptr<const sim::ToolModel> value;
};

/// An algorithms.Tool, or the name of a built-in tool.
std::shared_ptr<const sim::ToolModel> tool_arg(py::handle obj, const std::string& where) {
  if (py::isinstance<PyTool>(obj)) return obj.cast<const PyTool&>().value;
  if (!py::isinstance<py::str>(obj))
    throw py::type_error(where + " must be an algorithms.Tool or a built-in tool's name, not " +
                         type_name(obj));
  const std::string name = obj.cast<std::string>();
  return without_gil(
      where, [&] { return std::make_shared<const sim::ToolModel>(sim::tool_by_name(name)); });
}

sim::Grasp grasp_arg(double phi, double delta, double tilt, const std::string& where) {
  if (!std::isfinite(phi) || !std::isfinite(delta) || !std::isfinite(tilt))
    throw py::value_error(where + ": phi, delta and tilt must be finite");
  return sim::Grasp{phi, delta, tilt};
}

/// WorldConfig with the fields a dict names replaced.
sim::WorldConfig world_arg(py::handle world, py::handle aim_tooltip, const std::string& where) {
  using W = sim::WorldConfig;
  static const std::pair<const char*, double W::*> kFields[] = {
      {"table_z", &W::table_z},
      {"cube_size", &W::cube_size},
      {"cube_mass", &W::cube_mass},
      {"friction_table", &W::friction_table},
      {"friction_tool", &W::friction_tool},
      {"object_jitter", &W::object_jitter},
      {"placement_noise", &W::placement_noise},
      {"direction_noise_deg", &W::direction_noise_deg},
      {"clearance", &W::clearance},
      {"lift", &W::lift},
      {"dt", &W::dt},
      {"reach", &W::reach},
  };
  W cfg;
  if (!aim_tooltip.is_none()) cfg.aim_tooltip_hand = vec3_arg(aim_tooltip, where + ": aim_tooltip");
  if (world.is_none()) return cfg;
  if (!py::isinstance<py::dict>(world))
    throw py::type_error(where + ": world must be a dict of WorldConfig fields, not " +
                         type_name(world));
  for (auto [key, value] : py::reinterpret_borrow<py::dict>(world)) {
    const std::string name = py::str(key).cast<std::string>();
    if (name == "object_mean") {
      cfg.object_mean = vector_arg(value, 2, where + ": world['object_mean']");
      continue;
    }
    double W::*field = nullptr;
    for (const auto& [n, f] : kFields)
      if (name == n) field = f;
    if (!field) {
      std::string known = "object_mean";
      for (const auto& [n, f] : kFields) known += std::string(", ") + n;
      throw py::value_error(where + ": world has no field '" + name + "' (" + known + ")");
    }
    if (!py::isinstance<py::float_>(value) && !py::isinstance<py::int_>(value) &&
        !py::hasattr(value, "__float__"))
      throw py::type_error(where + ": world['" + name + "'] must be a number, not " +
                           type_name(value));
    const double v = py::float_(py::reinterpret_borrow<py::object>(value)).cast<double>();
    if (!std::isfinite(v)) throw py::value_error(where + ": world['" + name + "'] is not finite");
    cfg.*field = v;
  }
  return cfg;
}

py::dict action_dict(const sim::ActionResult& r) {
  py::dict d;
  d["feasible"] = r.feasible;
  d["reason"] = r.reason;
  d["effect_m"] = r.effect_m;
  d["dx_m"] = r.dx_m;
  d["dy_m"] = r.dy_m;
  d["direction_deg"] = r.direction_deg;
  d["rotation_deg"] = r.rotation_deg;
  d["object_start_m"] = vector_array(r.object_start);
  d["object_end_m"] = vector_array(r.object_end);
  d["min_object_z_m"] = r.min_object_z;
  d["max_object_speed_m_s"] = r.max_object_speed;
  d["touched"] = r.touched;
  d["sim_time_s"] = r.sim_time_s;
  d["steps"] = r.steps;
  return d;
}

int view_index_arg(int view, const std::string& where) {
  const int n = static_cast<int>(sim::exploration_views().size());
  if (view < 0 || view >= n)
    throw py::value_error(where + ": view must be an exploration view 0 .. " +
                          std::to_string(n - 1) + ", not " + std::to_string(view));
  return view;
}

// ---- learning -----------------------------------------------------------------------------------

struct PySom {
  std::shared_ptr<const learning::Som> som;
  std::vector<double> quantization_errors;  ///< from training (epochs + 1), else empty
};

struct PyGrnn {
  std::shared_ptr<const learning::Grnn> grnn;
  bool scalar_targets = false;  ///< targets given 1-D: one number per query
  std::optional<double> cv_error;
};

struct PyModel {
  std::shared_ptr<const learning::AffordanceModel> model;
  std::string path;
};

/// A lattice of rows x cols units, each side at least 1 and the product at most 10^7 (the SOM's
/// unit count is an int and every unit has a prototype row: larger is an allocation, not a map).
learning::SomShape som_shape_arg(int rows, int cols, learning::Lattice lattice,
                                 const std::string& where) {
  if (rows < 1 || cols < 1) throw py::value_error(where + ": the lattice must be at least 1 x 1");
  if (static_cast<int64_t>(rows) * cols > 10'000'000)
    throw py::value_error(where + ": a lattice of " + std::to_string(rows) + " x " +
                          std::to_string(cols) + " units is more than 10^7");
  return learning::SomShape{rows, cols, lattice};
}

learning::Lattice lattice_arg(const std::string& name, const std::string& where) {
  learning::Lattice l{};
  if (!learning::parse_lattice(name, l))
    throw py::value_error(where + ": lattice must be 'hexagonal' or 'rectangular', not '" + name +
                          "'");
  return l;
}

learning::Decay decay_arg(const std::string& name, const std::string& what) {
  if (name == "linear") return learning::Decay::kLinear;
  if (name == "exponential") return learning::Decay::kExponential;
  if (name == "inverse_time") return learning::Decay::kInverseTime;
  throw py::value_error(what + " must be 'linear', 'exponential' or 'inverse_time', not '" + name +
                        "'");
}

/// Samples for a map of `dim` values per sample: (n, dim), or one (dim,) sample.
Eigen::MatrixXd samples_arg(py::handle obj, int dim, const std::string& where, bool* one) {
  Eigen::MatrixXd x = matrix_arg(obj, where + ": samples", one);
  if (x.cols() != dim)
    throw py::value_error(where + ": samples have " + std::to_string(x.cols()) +
                          " values, the map's prototypes " + std::to_string(dim));
  return x;
}

py::array int_array(const std::vector<int>& v) {
  py::array_t<int64_t> a(static_cast<py::ssize_t>(v.size()));
  auto w = a.mutable_unchecked<1>();
  for (size_t i = 0; i < v.size(); ++i) w(static_cast<py::ssize_t>(i)) = v[i];
  return a;
}

bool needs_grasp(const learning::AffordanceModel& m) {
  const learning::MultiModel* mm = m.multi_model();
  return mm && mm->variant() == learning::MultiModelVariant::kCanonical;
}

/// Per-row grasp values: a number for every row, or one per row.
std::vector<double> per_row(py::handle obj, Eigen::Index rows, const std::string& what) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a)
    throw py::type_error(what + " must be a number or an array of numbers, not " + type_name(obj));
  std::vector<double> out;
  if (a.ndim() == 0) {
    out.assign(static_cast<size_t>(rows), *a.data());
  } else if (a.ndim() == 1 && a.shape(0) == rows) {
    out.assign(a.data(), a.data() + rows);
  } else {
    throw py::value_error(what + " must be a number or one per row (" + std::to_string(rows) +
                          "), not of shape " + shape_of(a));
  }
  for (double v : out)
    if (!std::isfinite(v)) throw py::value_error(what + " is not finite");
  return out;
}

Eigen::MatrixXd to_matrix(const std::vector<float>& values) {
  Eigen::MatrixXd x(1, static_cast<Eigen::Index>(values.size()));
  for (size_t i = 0; i < values.size(); ++i) x(0, static_cast<Eigen::Index>(i)) = values[i];
  return x;
}

/// The features a saved model predicts from: a FeatureVector (its descriptor checked), a
/// PointCloud (its OMS-EGI in the model's preset and variant, as `affordflow predict --cloud`),
/// or an array (D,) / (n, D).
Eigen::MatrixXd model_features(const learning::AffordanceModel& m, py::handle features,
                               const std::string& where, bool* one) {
  const learning::ModelInfo& info = m.info();
  if (py::isinstance<PyFeatureVector>(features)) {
    std::shared_ptr<const FeatureVector> fv = features.cast<const PyFeatureVector&>().value;
    if (std::string e = m.check_input(fv->descriptor, fv->values.size()); !e.empty())
      throw py::value_error(where + ": " + e);
    *one = true;
    Eigen::MatrixXd x = to_matrix(fv->values);
    if (!x.allFinite()) throw py::value_error(where + ": the feature vector has non-finite values");
    return x;
  }
  if (py::isinstance<PyPointCloud>(features)) {
    OmsEgiSpec spec;
    OmsEgiVariant variant = OmsEgiVariant::kOriented;
    if (!omsegi_dataset_preset(info.preset, &spec, &variant))
      throw py::value_error(where + ": the model reads " + info.preset +
                            " features, which are not OMS-EGI: give feature vectors, not a cloud");
    const std::string frame = omsegi_frame(variant);
    std::shared_ptr<const PointCloud> cloud = framed_cloud(features, where + ": cloud", frame);
    const OmsEgiResult r =
        without_gil(where, [&] { return compute_omsegi(*cloud, spec, frame, NormalOptions{}); });
    if (!r.error.empty()) throw py::value_error(where + ": cloud: " + r.error);
    if (std::string e = m.check_input(omsegi_descriptor(spec, variant), r.values.size());
        !e.empty())
      throw py::value_error(where + ": " + e);
    *one = true;
    return to_matrix(r.values);
  }
  Eigen::MatrixXd x = matrix_arg(features, where + ": features", one);
  if (x.cols() != info.feature_dim)
    throw py::value_error(where + ": the model reads " + m.descriptor() + " vectors of " +
                          std::to_string(info.feature_dim) + " values, the features have " +
                          std::to_string(x.cols()));
  return x;
}

// ---- the bindings -------------------------------------------------------------------------------

void register_io(py::module_& a) {
  a.def(
      "read_cloud",
      [](const std::string& path, const std::string& frame) {
        const std::string where = "algorithms.read_cloud";
        require_path(path, where);
        CloudReadResult r = without_gil(where, [&] { return read_cloud_file(path, true); });
        if (!r.error.empty()) throw py::value_error(where + ": " + r.error);
        r.cloud.frame = frame;
        return wrap(std::move(r.cloud));
      },
      py::arg("path"), py::arg("frame") = "",
      "Reads a .pcd or .ply cloud file (x, y, z in metres; normal_x/y/z and rgb when present) "
      "as an affordflow.PointCloud. Files store no frame: `frame` names it (e.g. 'hand' for a "
      "held tool, 'tool' for a canonical model). Points with NaN/inf coordinates are dropped. "
      "FileNotFoundError for a missing file, ValueError for a corrupt or empty one.");
  a.def(
      "write_cloud",
      [](py::handle cloud, const std::string& path, bool binary) {
        const std::string where = "algorithms.write_cloud";
        std::shared_ptr<const PointCloud> c = cloud_arg(cloud, where + ": cloud");
        if (!has_cloud_extension(path))
          throw py::value_error(where + ": " + path + ": the extension must be .pcd or .ply");
        const std::string e =
            without_gil(where, [&] { return write_cloud_file(*c, path, binary); });
        if (!e.empty()) raise_python(PyExc_OSError, where + ": " + e);
      },
      py::arg("cloud"), py::arg("path"), py::arg("binary") = true,
      "Writes a cloud (affordflow.PointCloud or (N, 3) array, metres) as .pcd or .ply (by "
      "extension), binary or ASCII, with its normals and colours; the frame is not stored. "
      "Binary files read back bit for bit.");
  a.def(
      "read_image",
      [](const std::string& path) {
        const std::string where = "algorithms.read_image";
        require_path(path, where);
        Image img;
        const std::string e = without_gil(where, [&] { return read_image_file(path, img); });
        if (!e.empty()) throw py::value_error(where + ": " + e);
        return wrap(std::move(img));
      },
      py::arg("path"),
      "Reads a PNG, JPEG, TIFF or PGM/PPM file as an affordflow.Image: 8-bit gray as mono8, "
      "8-bit colour as rgb8, 16-bit as 16UC1 (depth in millimetres; also a 16-bit label image).");
  a.def(
      "read_mask",
      [](const std::string& path) {
        const std::string where = "algorithms.read_mask";
        require_path(path, where);
        MaskReadResult r = without_gil(where, [&] { return read_mask_file(path); });
        if (!r.error.empty()) throw py::value_error(where + ": " + r.error);
        return wrap(std::move(r.image));
      },
      py::arg("path"),
      "Reads an image file as a mono8 mask (colour files are converted to gray), as `affordflow "
      "features shape2d` reads its MASK.");
}

void register_features(py::module_& a) {
  a.def(
      "normals",
      [](py::handle cloud, int k, std::optional<double> radius, py::handle viewpoint,
         const std::string& search, std::optional<std::string> frame, bool stats) -> py::object {
        const std::string where = "algorithms.normals";
        const NormalOptions o = normal_options(k, radius, viewpoint, search, where);
        std::shared_ptr<const PointCloud> c = cloud_in(cloud, where + ": cloud", "", frame);
        NormalEstimate e = without_gil(where, [&] { return estimate_cloud_normals(*c, o); });
        if (e.cloud.empty())
          throw py::value_error(where + ": " +
                                (c->empty() ? std::string("cloud has no points")
                                            : "all " + std::to_string(c->size()) +
                                                  " points have non-finite coordinates"));
        py::dict s;
        s["points"] = e.cloud.size();
        s["dropped_non_finite"] = e.dropped_non_finite;
        s["degenerate"] = e.degenerate;
        py::object out = wrap(std::move(e.cloud));
        if (!stats) return out;
        return py::make_tuple(out, s);
      },
      py::arg("cloud"), py::kw_only(), py::arg("k") = 20, py::arg("radius") = py::none(),
      py::arg("viewpoint") = py::make_tuple(0.0, 0.0, 0.0), py::arg("search") = "grid",
      py::arg("frame") = py::none(), py::arg("stats") = false,
      "Unit surface normals of a cloud (affordflow.PointCloud, any frame, or an (N, 3) array, "
      "metres, in frame `frame`: default none), as the estimate_normals node computes them "
      "(features/normals.h): per point the smallest-eigenvalue eigenvector of the covariance "
      "of its k nearest neighbours (default "
      "20, the point itself included) or, with radius (metres; then leave k alone), of every "
      "point within that distance (the thesis's code: 0.05); flipped to point towards viewpoint "
      "(metres, in the cloud's frame; default the frame origin: the hand for hand-frame clouds): "
      "n . (viewpoint - p) >= 0. A point with fewer than 3 neighbours gets the unit vector "
      "towards the viewpoint. search: 'grid' or 'kdtree' (same result). Normals the cloud has "
      "are replaced.\n\n"
      "Returns an affordflow.PointCloud of the finite points (NaN/inf ones dropped), in the "
      "input's frame, with normals (and its colours); with stats=True a tuple (cloud, {points, "
      "dropped_non_finite, degenerate}).");

  a.def(
      "omsegi",
      [](py::handle cloud, std::optional<std::string> preset, std::optional<int> depth,
         std::optional<int> bins, const std::string& variant, int k, std::optional<double> radius,
         py::handle viewpoint, const std::string& search, std::optional<std::string> frame,
         bool stats) -> py::object {
        const std::string where = "algorithms.omsegi";
        const OmsEgiSpec spec = omsegi_spec_arg(preset, depth, bins, where);
        const OmsEgiVariant v = variant_arg(variant, where);
        const NormalOptions o = normal_options(k, radius, viewpoint, search, where);
        const std::string required = omsegi_frame(v);
        std::shared_ptr<const PointCloud> c =
            framed_cloud(cloud, where + ": cloud", required, frame);
        OmsEgiResult r = without_gil(where, [&] { return compute_omsegi(*c, spec, required, o); });
        if (!r.error.empty()) throw py::value_error(where + ": " + r.error);
        py::object out = omsegi_vector(spec, v, std::move(r.values));
        if (!stats) return out;
        py::dict s;
        s["points"] = r.points;
        s["dropped_non_finite"] = r.dropped_non_finite;
        s["normals_estimated"] = r.normals_estimated;
        s["degenerate_normals"] = r.degenerate_normals;
        return py::make_tuple(out, s);
      },
      py::arg("cloud"), py::arg("preset") = py::none(), py::kw_only(),
      py::arg("depth") = py::none(), py::arg("bins") = py::none(), py::arg("variant") = "oriented",
      py::arg("k") = 20, py::arg("radius") = py::none(),
      py::arg("viewpoint") = py::make_tuple(0.0, 0.0, 0.0), py::arg("search") = "grid",
      py::arg("frame") = py::none(), py::arg("stats") = false,
      "OMS-EGI(D, N) of a tool cloud (thesis 5.3; the exact definition is features/omsegi.h), "
      "as the omsegi and omsegi_canonical nodes compute it: per octree level l = 0..D of the "
      "tight bounding box (levels >= 1: the half away from the hand), per voxel an N^3-bin "
      "histogram of the normals (summing to 1; zeros for an empty voxel).\n\n"
      "cloud: metres; variant 'oriented' (the model as held) needs frame 'hand', 'canonical' "
      "(the model in its own base frame, pose I) frame 'tool': an affordflow.PointCloud in "
      "another frame (or without one) is a ValueError, an (N, 3) array is taken to be in the "
      "variant's frame (or in `frame`, when given). The cloud's normals are used as given; "
      "without normals they are estimated with k / radius / viewpoint / search as normals() "
      "does.\n"
      "preset: 'BALAN' (D=2, N=2: 296 values; the default), 'OCCUP' (D=3, N=1: 293, an "
      "occupancy grid), 'EGI' (D=0, N=6: 216), or 'custom' / None with depth (0..7) and bins "
      "(1..64).\n\n"
      "Returns an affordflow.FeatureVector: descriptor 'omsegi:BALAN' ('omsegi:D3N4' for a "
      "custom spec, '...:canonical' for the canonical variant), float32 values, names "
      "'l<l>_x<ix>_y<iy>_z<iz>_b<bx>_<by>_<bz>'; with stats=True a tuple (vector, {points, "
      "dropped_non_finite, normals_estimated, degenerate_normals}). An empty cloud or one in the "
      "wrong frame is a ValueError.");
  a.def(
      "omsegi_length",
      [](const std::string& preset) {
        return omsegi_length(
            omsegi_spec_arg(preset, std::nullopt, std::nullopt, "algorithms.omsegi_length"));
      },
      py::arg("preset"), "Values of an OMS-EGI preset: BALAN 296, OCCUP 293, EGI 216.");
  a.def(
      "omsegi_length",
      [](int depth, int bins) {
        return omsegi_length(
            omsegi_spec_arg(std::nullopt, depth, bins, "algorithms.omsegi_length"));
      },
      py::arg("depth"), py::arg("bins"),
      "Values of OMS-EGI(D, N): (1 + 1/2 * sum_{l=1..D} 8^l) * N^3 (ValueError outside D 0..7, "
      "N 1..64, length <= 2^22).");
  a.def(
      "omsegi_names",
      [](std::optional<std::string> preset, std::optional<int> depth, std::optional<int> bins) {
        return omsegi_value_names(omsegi_spec_arg(preset, depth, bins, "algorithms.omsegi_names"));
      },
      py::arg("preset") = py::none(), py::kw_only(), py::arg("depth") = py::none(),
      py::arg("bins") = py::none(),
      "The value names of an OMS-EGI spec (as omsegi's preset / depth / bins), in value order.");

  a.def(
      "shape2d",
      [](py::handle mask, int threshold, double min_defect_depth_px, int signature_samples,
         double perimeter_tolerance_px, double signature_smoothing_px, py::handle tip,
         py::handle hand, double crop_fraction) {
        const std::string where = "algorithms.shape2d";
        Shape2dOptions o;
        o.threshold = threshold;
        o.min_defect_depth_px = min_defect_depth_px;
        o.signature_samples = signature_samples;
        o.perimeter_tolerance_px = perimeter_tolerance_px;
        o.signature_smoothing_px = signature_smoothing_px;
        if (std::string e = check_shape2d_options(o); !e.empty())
          throw py::value_error(where + ": " + e);
        if (tip.is_none() != hand.is_none())
          throw py::value_error(where + ": give both tip and hand (pixels), or neither");
        std::optional<std::pair<Eigen::Vector2d, Eigen::Vector2d>> anchors;
        if (!tip.is_none()) {
          anchors.emplace(pixel_arg(tip, where + ": tip"), pixel_arg(hand, where + ": hand"));
          if (!(crop_fraction > 0.0 && crop_fraction <= 1.0))
            throw py::value_error(where + ": crop_fraction must be in (0, 1], not " +
                                  num(crop_fraction));
        }
        std::shared_ptr<const Image> m = mask_arg(mask, where + ": mask");
        Shape2dResult r = without_gil(where, [&] {
          if (!anchors) return compute_shape2d(*m, o);
          NormalisedMask n =
              normalise_mask_to_hand(*m, anchors->first, anchors->second, crop_fraction);
          if (!n.error.empty()) {
            Shape2dResult bad;
            bad.error = n.error;
            return bad;
          }
          return compute_shape2d(n.mask, o);
        });
        if (!r.error.empty()) throw py::value_error(where + ": " + r.error);
        FeatureVector fv;
        fv.descriptor = "shape2d";
        fv.values = std::move(r.values);
        fv.names = std::make_shared<const std::vector<std::string>>(shape2d_names());
        return wrap(std::move(fv));
      },
      py::arg("mask"), py::kw_only(), py::arg("threshold") = 128,
      py::arg("min_defect_depth_px") = 1.0, py::arg("signature_samples") = 128,
      py::arg("perimeter_tolerance_px") = 1.0, py::arg("signature_smoothing_px") = 2.0,
      py::arg("tip") = py::none(), py::arg("hand") = py::none(), py::arg("crop_fraction") = 0.75,
      "The thesis's 75 2D shape features (5.2; features/shape2d.h) of the largest blob of a tool "
      "mask, as the shape2d node computes them: hull, convexity defects, skeleton, moments, "
      "shape descriptors, angle and centroid-distance signatures. Pixel units, image coordinates "
      "(u right, v down), angles in degrees in the y-up frame.\n\n"
      "mask: an affordflow.Image (mono8) or an (H, W) uint8 or bool array; foreground = gray "
      ">= threshold (1..255). tip, hand: the tooltip's and the hand's image positions (u, v), "
      "pixels: the mask is first rotated so the tooltip is straight above the hand and cropped "
      "crop_fraction of the way from the tooltip to the hand (normalise_mask). signature_samples: "
      "a power of two in 16..4096.\n\n"
      "Returns an affordflow.FeatureVector 'shape2d' of 75 named values (shape2d_names()). A "
      "mask without foreground is a ValueError.");
  a.def(
      "shape2d_names", []() { return shape2d_names(); },
      "The 75 names of shape2d's values, in order.");
  a.def(
      "normalise_mask",
      [](py::handle mask, py::handle tip, py::handle hand, double crop_fraction) {
        const std::string where = "algorithms.normalise_mask";
        const Eigen::Vector2d t = pixel_arg(tip, where + ": tip");
        const Eigen::Vector2d h = pixel_arg(hand, where + ": hand");
        if (!(crop_fraction > 0.0 && crop_fraction <= 1.0))
          throw py::value_error(where + ": crop_fraction must be in (0, 1], not " +
                                num(crop_fraction));
        std::shared_ptr<const Image> m = mask_arg(mask, where + ": mask");
        NormalisedMask n =
            without_gil(where, [&] { return normalise_mask_to_hand(*m, t, h, crop_fraction); });
        if (!n.error.empty()) throw py::value_error(where + ": " + n.error);
        const Eigen::Vector2d nt = n.tip, nh = n.hand;
        return py::make_tuple(wrap(std::move(n.mask)), vector_array(nt), vector_array(nh));
      },
      py::arg("mask"), py::arg("tip"), py::arg("hand"), py::arg("crop_fraction") = 0.75,
      "The thesis's normalisation of a tool mask relative to the hand: rotated about the hand's "
      "image position so the tooltip lies straight above it, then the rows from the top down "
      "to crop_fraction of the tip-hand distance below the tooltip kept (removing the hand). "
      "tip, hand: (u, v) pixels. Returns (mask: affordflow.Image mono8 0/255, tip (2,), hand "
      "(2,): their pixel positions in the new mask).");
}

void register_perception(py::module_& a) {
  a.def(
      "tool_frame",
      [](py::handle cloud) {
        const std::string where = "algorithms.tool_frame";
        std::shared_ptr<const PointCloud> c = framed_cloud(cloud, where + ": cloud", "hand");
        const ToolFrame f = without_gil(where, [&] { return estimate_tool_frame(*c); });
        if (!f.ok) throw py::value_error(where + ": " + f.error);
        return frame_dict(f, c->size());
      },
      py::arg("cloud"),
      "The tool frame of an oriented tool model (thesis 4.4; perception/tool_frame.h), as the "
      "tool_frame node finds it: PCA axes, the symmetry plane by mirrored distances, the "
      "handle/effector sign rules (the hand origin decides the handle side), the base frame b "
      "and the tooltip.\n\n"
      "cloud: at least 50 points, metres, frame 'hand' (an (N, 3) array is taken to be in it).\n"
      "Returns a dict, every vector in the hand frame, metres: centroid (3,), axes (3, 3) whose "
      "columns are f_eff (effector forward), f_han (towards the handle), f_sym (normal of the "
      "symmetry plane), eigenvalues (3,) along them, base (4, 4): b, the tool's base frame "
      "(origin at the handle's top) in the hand frame, tooltip (3,), points, stick (True when "
      "no effector was found: the tooltip is the handle's end), symmetry_mirror_m, "
      "other_mirror_m, and the grasp of b: phi_deg, delta_cm, tilt_deg, roll_deg. ValueError "
      "when no frame is found (too few points).");
  a.def(
      "canonize",
      [](py::handle cloud) {
        const std::string where = "algorithms.canonize";
        std::shared_ptr<const PointCloud> c = framed_cloud(cloud, where + ": cloud", "hand");
        std::optional<PointCloud> out;
        std::string error;
        without_gil(where, [&] {
          const ToolFrame f = estimate_tool_frame(*c);
          if (f.ok)
            out = canonize(*c, f);
          else
            error = f.error;
          return 0;
        });
        if (!out) throw py::value_error(where + ": " + error);
        return wrap(std::move(*out));
      },
      py::arg("cloud"),
      "Canonization (thesis 4.5.1): an oriented model (frame 'hand', metres) expressed in its "
      "tool frame's base frame b (tool_frame()['base']): handle along -Y from the origin, "
      "effector towards +X, Z = X x Y. Returns an affordflow.PointCloud in frame 'tool' (normals "
      "rotated too), as the tool_frame node's canonical output.");
  a.def(
      "canonize_model",
      [](py::handle model, double min_end_ratio, double min_end_difference_m) {
        const std::string where = "algorithms.canonize_model";
        if (!(min_end_ratio >= 1.0 && min_end_ratio <= 100.0))
          throw py::value_error(where + ": min_end_ratio must be in [1, 100], not " +
                                num(min_end_ratio));
        if (!(min_end_difference_m >= 0.0))
          throw py::value_error(where + ": min_end_difference_m must be >= 0 metres");
        std::shared_ptr<const PointCloud> c = cloud_arg(model, where + ": model");
        std::optional<PointCloud> canonical;
        const Canonization k = without_gil(where, [&] {
          Canonization r = canonize_model(*c, {}, min_end_ratio, min_end_difference_m);
          if (r.ok) canonical = transform_cloud(*c, r.to_canonical, "tool");
          return r;
        });
        if (!k.ok) throw py::value_error(where + ": " + k.error);
        py::dict d;
        d["canonical"] = wrap(std::move(*canonical));
        d["to_canonical"] = isometry_array(k.to_canonical);
        d["tooltip"] = vector_array(k.tooltip);
        d["handle_side"] = k.handle_side == HandleSide::Shape ? "shape" : "origin";
        d["end_spread_ratio"] = k.end_spread_ratio;
        d["handle_end_spread_m"] = k.handle_end_spread_m;
        d["effector_end_spread_m"] = k.effector_end_spread_m;
        d["stick"] = k.frame.stick;
        d["frame"] = frame_dict(k.frame, c->size());
        return d;
      },
      py::arg("model"), py::kw_only(), py::arg("min_end_ratio") = 1.3,
      py::arg("min_end_difference_m") = 0.01,
      "A tool model given in any frame (a mesh's, a scan's, a reconstruction's; metres) put in "
      "the canonical hand frame, as the canonize_tool node and `affordflow incorporate canonize` "
      "do: the tool frame with the handle's end found from the shape (the end of the long axis "
      "whose cross-section spreads min_end_ratio times and min_end_difference_m metres less "
      "than the other; else, a stick, the end nearer the model's origin), where the tool is "
      "assumed held.\n\n"
      "Returns a dict: canonical (affordflow.PointCloud, frame 'tool'), to_canonical (4, 4: "
      "model frame -> canonical frame), tooltip (3,) in the canonical frame, handle_side "
      "('shape' or 'origin'), end_spread_ratio, handle_end_spread_m, effector_end_spread_m, "
      "stick, frame (tool_frame()'s dict, in the model's frame).");
  a.def(
      "grasp_angles",
      [](py::handle P) {
        return grasp_dict(grasp_angles(isometry_arg(P, "algorithms.grasp_angles: P")));
      },
      py::arg("P"),
      "The grasp parameters of a pose P = T_hand_tool (4 x 4, canonical tool frame -> hand "
      "frame, metres): a dict of phi_deg (the effector's azimuth about hand Y: 0 front, +90 "
      "left; the grasp's phi when the tilt is 0), delta_cm (along the handle, from P's "
      "translation along -Y), tilt_deg (about hand Z) and roll_deg (about the effector axis).");

  const auto crop_min = py::make_tuple(-0.20, -0.45, -0.20);
  const auto crop_max = py::make_tuple(0.20, -0.008, 0.20);
  const char* filters_doc =
      "crop_min, crop_max: the hand-frame crop box corners, metres; hand_radius: points this "
      "near the hand origin are removed (metres, 0 = off); near_range: segmentation keeps the "
      "depths within this of the closest one (metres).";
  a.def(
      "view_to_cloud",
      [](py::handle view, py::handle crop_min_, py::handle crop_max_, double hand_radius,
         double near_range) {
        const std::string where = "algorithms.view_to_cloud";
        if (!py::isinstance<PyCameraView>(view))
          throw py::type_error(where + ": view must be an affordflow.CameraView, not " +
                               type_name(view));
        std::shared_ptr<const CameraView> v = view.cast<const PyCameraView&>().value;
        const ViewCloudParams p =
            view_params(ViewCloudParams{}, crop_min_, crop_max_, hand_radius, near_range, where);
        ViewCloud vc = without_gil(where, [&] { return view_to_cloud(*v, p); });
        if (!vc.error.empty()) throw py::value_error(where + ": " + vc.error);
        return wrap(std::move(vc.cloud));
      },
      py::arg("view"), py::kw_only(), py::arg("crop_min") = crop_min,
      py::arg("crop_max") = crop_max, py::arg("hand_radius") = 0.0, py::arg("near_range") = 0.20,
      (std::string("The tool's points in one depth view (affordflow.CameraView), as the "
                   "depth_to_hand_cloud node finds them: the closest blob segmented, "
                   "back-projected through the intrinsics (seg2cloud), mapped into the hand frame "
                   "with the view's camera and hand poses, cropped and filtered (2 mm voxel grid, "
                   "statistical outliers). ") +
       filters_doc +
       "\n\nReturns an affordflow.PointCloud in frame 'hand', metres. ValueError naming the "
       "cause when the view shows no usable tool.")
          .c_str());
  a.def(
      "reconstruct",
      [](py::handle views, py::handle crop_min_, py::handle crop_max_, double hand_radius,
         double near_range) {
        const std::string where = "algorithms.reconstruct";
        const auto v = views_arg(views, where + ": views");
        ReconstructParams p;
        p.view = view_params(p.view, crop_min_, crop_max_, hand_radius, near_range, where);
        Reconstruction r = without_gil(where, [&] { return reconstruct(pointers(v), p); });
        if (!r.error.empty()) throw py::value_error(where + ": " + r.error);
        py::list reports;
        for (const ViewReport& vr : r.views) {
          py::dict d;
          d["accepted"] = vr.accepted;
          d["reason"] = vr.reason;
          d["points"] = vr.points;
          d["tries"] = vr.tries;
          d["kinematic"] = vr.kinematic;
          d["scale"] = vr.scale;
          d["rmse_m"] = vr.rmse_m;
          d["correction"] = isometry_array(vr.correction);
          reports.append(d);
        }
        py::dict d;
        d["model"] = wrap(std::move(r.model));
        d["accepted"] = r.accepted;
        d["rejected"] = r.rejected;
        d["views"] = reports;
        return d;
      },
      py::arg("views"), py::kw_only(), py::arg("crop_min") = crop_min,
      py::arg("crop_max") = crop_max, py::arg("hand_radius") = 0.0, py::arg("near_range") = 0.20,
      (std::string("Merges the exploration views of one held tool (a list of "
                   "affordflow.CameraView) into an oriented model, as the reconstruct_tool node "
                   "does: per view the hand-frame cloud of view_to_cloud with normals, the "
                   "largest first, then ICP of each to the model so far within the plausibility "
                   "limits (10 cm, 30 deg), 2 mm voxel grid, final outlier filters. ") +
       filters_doc +
       "\n\nReturns a dict: model (affordflow.PointCloud, frame 'hand', metres, with normals), "
       "accepted, rejected (views), views (one dict per view: accepted, reason, points, tries, "
       "kinematic, scale, rmse_m, correction 4 x 4). ValueError when no view is accepted.")
          .c_str());
  a.def(
      "estimate_pose",
      [](py::handle view, py::handle model, py::handle crop_min_, py::handle crop_max_,
         double hand_radius, double near_range, int max_views, int starts, int refine) {
        const std::string where = "algorithms.estimate_pose";
        if (max_views < 1 || starts < 1 || refine < 1)
          throw py::value_error(where + ": max_views, starts and refine must be >= 1");
        std::shared_ptr<const PointCloud> canonical;
        if (py::isinstance<PyTool>(model)) {
          auto t = model.cast<const PyTool&>().value;
          canonical = std::shared_ptr<const PointCloud>(t, &t->cloud);
        } else {
          canonical = framed_cloud(model, where + ": model", "tool");
        }
        PoseParams p;
        p.view = view_params(p.view, crop_min_, crop_max_, hand_radius, near_range, where);
        p.max_views = max_views;
        p.starts = starts;
        p.refine = refine;
        std::vector<std::shared_ptr<const CameraView>> views;
        std::shared_ptr<const PointCloud> cloud;
        if (py::isinstance<PyCameraView>(view) || py::isinstance<py::list>(view) ||
            py::isinstance<py::tuple>(view))
          views = views_arg(view, where + ": view");
        else
          cloud = framed_cloud(view, where + ": view", "hand");
        PoseEstimate e = without_gil(where, [&] {
          const PoseEstimator est(*canonical, p);
          return cloud ? est.estimate_cloud(*cloud, nullptr) : est.estimate(pointers(views));
        });
        py::dict d;
        d["ok"] = e.ok;
        d["error"] = e.error;
        d["P"] = isometry_array(e.P);
        grasp_dict(e.grasp, d);
        d["tooltip"] = vector_array(e.tooltip);
        d["rmse_m"] = e.rmse_m;
        d["inlier_fraction"] = e.inlier_fraction;
        d["free_space_fraction"] = e.free_space_fraction;
        d["scale"] = e.scale;
        d["score"] = e.score;
        d["views_tried"] = e.views_tried;
        d["alignments"] = e.alignments;
        d["oriented"] = e.ok ? wrap(std::move(e.oriented)) : py::none();
        return d;
      },
      py::arg("view"), py::arg("model"), py::kw_only(), py::arg("crop_min") = crop_min,
      py::arg("crop_max") = crop_max, py::arg("hand_radius") = 0.0, py::arg("near_range") = 0.20,
      py::arg("max_views") = 10, py::arg("starts") = 8, py::arg("refine") = 2,
      (std::string(
           "The pose of a known tool in the hand (thesis 4.5; perception/incorporation.h), as the "
           "estimate_pose node and `affordflow incorporate pose` find it: the canonical model "
           "aligned to a view by multi-start ICP (starts initial phi guesses, the refine best "
           "refined) with the feasibility checks (translation, tilt, roll, fit, and with camera "
           "views the free space the camera sees) and scale retries.\n\n"
           "view: a hand-frame view cloud (affordflow.PointCloud in frame 'hand' or an (N, 3) "
           "array, metres), or an affordflow.CameraView or a list of them (tried in turn, up to "
           "max_views, filtered as view_to_cloud with: ") +
       filters_doc +
       "). model: the canonical model (an algorithms.Tool, or a cloud in frame 'tool': handle "
       "along -Y from the origin).\n\n"
       "Returns a dict: ok (False when no feasible alignment was found; error says why), P (4, "
       "4: canonical tool frame -> hand frame, metres), phi_deg, delta_cm, tilt_deg, roll_deg "
       "(of P), tooltip (3,, hand frame, metres), rmse_m, inlier_fraction, free_space_fraction, "
       "scale, score (metres, lower is better), views_tried, alignments, oriented (the model as "
       "held: affordflow.PointCloud in frame 'hand', or None). ValueError for a model that is "
       "not canonical.")
          .c_str());
}

void register_sim(py::module_& a) {
  py::class_<PyTool>(a, "Tool",
                     "A simulator tool: procedural (algorithms.tool(name)) or loaded from a file "
                     "(algorithms.load_tool(path)), in the canonical hand frame: handle base at "
                     "the origin, handle along -Y, effector towards +X, Z = X x Y (metres).")
      .def_property_readonly("name", [](const PyTool& t) { return t.value->name; })
      .def_property_readonly(
          "family", [](const PyTool& t) { return t.value->family; },
          "rake, hoe, hook, shovel, stick, flat_top, star; 'file' when loaded")
      .def_property_readonly(
          "source", [](const PyTool& t) { return t.value->source; },
          "'procedural' or the file it was loaded from")
      .def_property_readonly(
          "shape", [](const PyTool& t) { return t.value->shape; },
          "the generator's parameters (metres, degrees)")
      .def_property_readonly(
          "tooltip", [](const PyTool& t) { return vector_array(t.value->tooltip); },
          "(3,) canonical frame, metres")
      .def_property_readonly(
          "cloud",
          [](const PyTool& t) {
            return py::cast(
                PyPointCloud{std::shared_ptr<const PointCloud>(t.value, &t.value->cloud)});
          },
          "the canonical surface cloud: affordflow.PointCloud in frame 'tool' with normals")
      .def_property_readonly(
          "fingerprint", [](const PyTool& t) { return sim::tool_fingerprint(*t.value); },
          "16 hex digits identifying the geometry")
      .def(
          "oriented_cloud",
          [](const PyTool& t, double phi, double delta, double tilt) {
            const sim::Grasp g = grasp_arg(phi, delta, tilt, "Tool.oriented_cloud");
            return wrap(without_gil("Tool.oriented_cloud",
                                    [&] { return sim::oriented_cloud(*t.value, g); }));
          },
          py::kw_only(), py::arg("phi") = 0.0, py::arg("delta") = 0.0, py::arg("tilt") = 0.0,
          "The oriented model: the canonical cloud as held with grasp phi (degrees about hand "
          "Y: 0 effector front, +90 left), delta (cm along the handle, out of the hand), tilt "
          "(degrees about hand Z): an affordflow.PointCloud in frame 'hand' with normals, as "
          "sim_tool_poses emits it.")
      .def(
          "tooltip_in_hand",
          [](const PyTool& t, double phi, double delta, double tilt) {
            return vector_array(sim::tooltip_in_hand(
                *t.value, grasp_arg(phi, delta, tilt, "Tool.tooltip_in_hand")));
          },
          py::kw_only(), py::arg("phi") = 0.0, py::arg("delta") = 0.0, py::arg("tilt") = 0.0,
          "The true tooltip for a grasp (as oriented_cloud's): (3,) hand frame, metres.")
      .def("__repr__", [](const PyTool& t) {
        return "<affordflow.algorithms.Tool '" + t.value->name + "' (" + t.value->family + ", " +
               std::to_string(t.value->cloud.size()) + " points)>";
      });

  a.def(
      "tool",
      [](const std::string& name) { return PyTool{tool_arg(py::str(name), "algorithms.tool")}; },
      py::arg("name"),
      "A built-in tool: the default library's rake0..9, hoe0..9, hook0..9, shovel0..9, "
      "stick0..9 (tool_names()), or any family + index such as 'star2' (families()). ValueError "
      "naming the known tools for another name.");
  a.def(
      "load_tool",
      [](const std::string& path) {
        const std::string where = "algorithms.load_tool";
        require_path(path, where);
        return PyTool{without_gil(where, [&] {
          return std::make_shared<const sim::ToolModel>(sim::load_tool_file(path));
        })};
      },
      py::arg("path"),
      "A tool from a mesh (.x .obj .ply .stl .off .dae) or a cloud (.pcd; a .ply without faces) "
      "already in the canonical hand frame (a model in another frame: canonize_model first). "
      "ValueError for a corrupt or empty file.");
  a.def(
      "tool_names",
      []() {
        std::vector<std::string> names;
        for (const std::string& f : sim::experiment_families())
          for (int i = 0; i < 10; ++i) names.push_back(f + std::to_string(i));
        return names;
      },
      "The 50 tools of the default library (10 of each family of the thesis's experiment).");
  a.def(
      "families", []() { return sim::all_families(); }, "Every family the tool generator knows.");
  a.def(
      "grasp_transform",
      [](double phi, double delta, double tilt) {
        return isometry_array(
            sim::grasp_transform(grasp_arg(phi, delta, tilt, "algorithms.grasp_transform")));
      },
      py::kw_only(), py::arg("phi") = 0.0, py::arg("delta") = 0.0, py::arg("tilt") = 0.0,
      "T_hand_tool (4, 4, metres) of a grasp: canonical tool frame -> hand frame, P = Rz(tilt) "
      "* R(-Y, phi) with the tool moved delta cm along the handle (phi, tilt in degrees).");
  a.def(
      "exploration_views",
      []() {
        py::list out;
        for (const Eigen::Vector2d& v : sim::exploration_views())
          out.append(py::make_tuple(v.x(), v.y()));
        return out;
      },
      "The exploration views' wrist rotations (about hand Y, about hand X; degrees): view k of "
      "render_view is entry k.");

  const char* action_doc =
      "tool: an algorithms.Tool or a built-in tool's name; phi (degrees), delta (cm), tilt "
      "(degrees): the grasp (the wrist turns the tilt back for actions). seed: the cube's start "
      "(jittered around 40 cm in front, 10 cm right) and the actuation noise. aim_tooltip: the "
      "tooltip the robot aims, (3,) hand frame, metres (e.g. a pose estimate's; default the "
      "true one). world: a dict replacing WorldConfig fields (table_z, cube_size, cube_mass, "
      "friction_table, friction_tool, object_mean, object_jitter, placement_noise, "
      "direction_noise_deg, clearance, lift, dt, reach; metres, kg, seconds, degrees).\n\n"
      "Returns a dict, robot root frame R (metres; X backwards, Y right, Z up): feasible, "
      "reason (why not), effect_m (planar displacement of the cube), dx_m, dy_m, direction_deg "
      "(atan2(dy, dx)), rotation_deg (yaw change), object_start_m, object_end_m (3,), "
      "min_object_z_m, max_object_speed_m_s, touched, sim_time_s, steps. Deterministic: the "
      "same arguments give the same numbers as `affordflow sim drag/pull --json`.";
  a.def(
      "drag",
      [](py::handle tool, double theta, double phi, double delta, double tilt, uint64_t seed,
         double length, py::handle aim_tooltip, py::handle world) {
        const std::string where = "algorithms.drag";
        if (!std::isfinite(theta)) throw py::value_error(where + ": theta must be finite");
        if (!(length > 0.0 && length <= 1.0))
          throw py::value_error(where + ": length must be in (0, 1] metres, not " + num(length));
        const sim::Grasp g = grasp_arg(phi, delta, tilt, where);
        const sim::WorldConfig cfg = world_arg(world, aim_tooltip, where);
        auto t = tool_arg(tool, where + ": tool");
        return action_dict(
            without_gil(where, [&] { return sim::drag(*t, g, theta, seed, cfg, length); }));
      },
      py::arg("tool"), py::arg("theta"), py::kw_only(), py::arg("phi") = 0.0,
      py::arg("delta") = 0.0, py::arg("tilt") = 0.0, py::arg("seed") = 1, py::arg("length") = 0.15,
      py::arg("aim_tooltip") = py::none(), py::arg("world") = py::none(),
      (std::string("The thesis's drag in the ODE simulator: the tooltip placed just behind the "
                   "cube relative to direction theta (degrees: 0 = +Y right, 90 = away, 180 = "
                   "left, 270 = towards the robot) and moved `length` metres (0.15) along it. ") +
       action_doc)
          .c_str());
  a.def(
      "pull",
      [](py::handle tool, double alpha, double phi, double delta, double tilt, uint64_t seed,
         py::handle aim_tooltip, py::handle world) {
        const std::string where = "algorithms.pull";
        if (!std::isfinite(alpha)) throw py::value_error(where + ": alpha must be finite");
        const sim::Grasp g = grasp_arg(phi, delta, tilt, where);
        const sim::WorldConfig cfg = world_arg(world, aim_tooltip, where);
        auto t = tool_arg(tool, where + ": tool");
        return action_dict(without_gil(where, [&] { return sim::pull(*t, g, alpha, seed, cfg); }));
      },
      py::arg("tool"), py::arg("alpha"), py::kw_only(), py::arg("phi") = 0.0,
      py::arg("delta") = 0.0, py::arg("tilt") = 0.0, py::arg("seed") = 1,
      py::arg("aim_tooltip") = py::none(), py::arg("world") = py::none(),
      (std::string("The thesis's pull in the ODE simulator: the tooltip aimed 3 cm behind the "
                   "cube (away from the robot) with lateral offset alpha (cm, +Y; the thesis: "
                   "-5..5), moved 20 cm towards the robot. ") +
       action_doc)
          .c_str());

  const char* render_doc =
      "tool: an algorithms.Tool or a built-in tool's name, held with grasp phi (degrees), "
      "delta (cm), tilt (degrees) in front of the robot's eyes; the camera at (-0.06, 0, 0.34) "
      "m in R looks at the hand at (-0.40, 0.10, 0.28) m (aiming 17 cm below it). noise: "
      "stereo-like depth noise, "
      "quantisation and holes (from the seed); color: also render the shaded RGB image.\n\n"
      "Returns affordflow.CameraView: depth (32FC1, metres along the optical axis, 0 = no "
      "measurement), label (label16: 0 background, 1 tool, 2 hand, 3 table), color (rgb8, or "
      "None), intrinsics (pixels: 640 x 480, fx = fy = 525), T_robot_camera and T_robot_hand "
      "(4 x 4, metres; camera frame x right, y down, z forward).";
  a.def(
      "render_view",
      [](py::handle tool, int view, double phi, double delta, double tilt, uint64_t seed,
         bool noise, bool color) {
        const std::string where = "algorithms.render_view";
        const int k = view_index_arg(view, where);
        const sim::Grasp g = grasp_arg(phi, delta, tilt, where);
        auto t = tool_arg(tool, where + ": tool");
        sim::CameraConfig cfg;
        cfg.noise = noise;
        cfg.color = color;
        CameraView v = without_gil(where, [&] { return sim::render_view(*t, g, k, seed, cfg); });
        v.view = k;
        return py::cast(PyCameraView{std::make_shared<const CameraView>(std::move(v))});
      },
      py::arg("tool"), py::arg("view") = 0, py::kw_only(), py::arg("phi") = 0.0,
      py::arg("delta") = 0.0, py::arg("tilt") = 0.0, py::arg("seed") = 1, py::arg("noise") = true,
      py::arg("color") = true,
      (std::string("Renders exploration view `view` (0..4, exploration_views()) of a held tool "
                   "with the simulated depth camera (Embree ray casting), noise from `seed`, as "
                   "`affordflow sim render` does. ") +
       render_doc)
          .c_str());
  a.def(
      "render_views",
      [](py::handle tool, std::vector<int> views, double phi, double delta, double tilt,
         uint64_t seed, bool noise, bool color) {
        const std::string where = "algorithms.render_views";
        if (views.empty()) throw py::value_error(where + ": no views");
        for (int k : views) view_index_arg(k, where);
        const sim::Grasp g = grasp_arg(phi, delta, tilt, where);
        auto t = tool_arg(tool, where + ": tool");
        sim::CameraConfig cfg;
        cfg.noise = noise;
        cfg.color = color;
        std::vector<CameraView> rendered = without_gil(where, [&] {
          std::vector<CameraView> out(views.size());
          for (size_t i = 0; i < views.size(); ++i) {
            out[i] = sim::render_view(*t, g, views[i], seed + static_cast<uint64_t>(views[i]), cfg);
            out[i].view = views[i];
          }
          return out;
        });
        py::list out;
        for (CameraView& v : rendered)
          out.append(py::cast(PyCameraView{std::make_shared<const CameraView>(std::move(v))}));
        return out;
      },
      py::arg("tool"), py::arg("views") = std::vector<int>{0, 1, 2, 3, 4}, py::kw_only(),
      py::arg("phi") = 0.0, py::arg("delta") = 0.0, py::arg("tilt") = 0.0, py::arg("seed") = 1,
      py::arg("noise") = true, py::arg("color") = true,
      (std::string("Renders several exploration views of a held tool (default all five, the "
                   "thesis's), view k with noise seed seed + k: render_views(t, [k], seed=s) is "
                   "[render_view(t, k, seed=s + k)]. A list for reconstruct() or "
                   "estimate_pose(). ") +
       render_doc)
          .c_str());
}

void register_learning(py::module_& a) {
  py::class_<PySom>(a, "Som",
                    "A self-organising map on a 2-D hexagonal or rectangular lattice "
                    "(learning/som.h): unit u = r * cols + c; lattice positions (c, r), or on a "
                    "hexagonal lattice (c + 0.5 * (r odd), r * sqrt(3) / 2) so that every inner "
                    "unit has 6 neighbours at distance 1. Prototypes are in the samples' unit.")
      .def(py::init([](py::handle weights, int rows, int cols, const std::string& lattice) {
             const std::string where = "algorithms.Som";
             const learning::SomShape shape =
                 som_shape_arg(rows, cols, lattice_arg(lattice, where), where);
             Eigen::MatrixXd w = matrix_arg(weights, where + ": weights");
             if (w.rows() != shape.units())
               throw py::value_error(where + ": " + std::to_string(w.rows()) +
                                     " weight rows for a lattice of " + std::to_string(rows) +
                                     " x " + std::to_string(cols) + " units");
             return PySom{std::make_shared<const learning::Som>(shape, std::move(w)), {}};
           }),
           py::arg("weights"), py::arg("rows"), py::arg("cols"), py::arg("lattice") = "hexagonal",
           "A map from given prototypes: weights (rows * cols, d), unit-major.")
      .def_property_readonly("rows", [](const PySom& s) { return s.som->shape().rows; })
      .def_property_readonly("cols", [](const PySom& s) { return s.som->shape().cols; })
      .def_property_readonly(
          "lattice", [](const PySom& s) { return learning::lattice_name(s.som->shape().lattice); })
      .def_property_readonly("units", [](const PySom& s) { return s.som->units(); })
      .def_property_readonly("dim", [](const PySom& s) { return s.som->dim(); })
      .def_property_readonly(
          "weights", [](const PySom& s) { return matrix_array(s.som->prototypes()); },
          "(units, dim) float64: the prototypes (a copy)")
      .def_property_readonly(
          "positions",
          [](const PySom& s) { return matrix_array(Eigen::MatrixXd(s.som->positions())); },
          "(units, 2) float64: each unit's lattice position (x, y), lattice units")
      .def_property_readonly(
          "quantization_errors", [](const PySom& s) { return s.quantization_errors; },
          "training: the quantisation error at the start of every epoch and, "
          "last, of the trained map (epochs + 1 values); [] for a given map")
      .def(
          "bmu",
          [](const PySom& s, py::handle samples, int threads) -> py::object {
            bool one = false;
            const Eigen::MatrixXd x = samples_arg(samples, s.som->dim(), "Som.bmu", &one);
            std::vector<int> b = without_gil("Som.bmu", [&] { return s.som->bmus(x, threads); });
            if (one) return py::int_(b.front());
            return int_array(b);
          },
          py::arg("samples"), py::arg("threads") = 1,
          "Best-matching unit (nearest prototype, Euclidean; single-precision distances, ties "
          "to the lowest unit) of a (d,) sample (an int) or of each row of (n, d) samples (an "
          "int64 array).")
      .def(
          "map",
          [](const PySom& s, py::handle samples, int threads) -> py::object {
            bool one = false;
            const Eigen::MatrixXd x = samples_arg(samples, s.som->dim(), "Som.map", &one);
            const Eigen::MatrixXd p = without_gil(
                "Som.map", [&] { return Eigen::MatrixXd(s.som->bmu_positions(x, threads)); });
            if (one) return row_array(p, 0);
            return matrix_array(p);
          },
          py::arg("samples"), py::arg("threads") = 1,
          "The lattice positions of the BMUs (what the thesis's parallel SOMs pass to the "
          "GRNN): (2,) for a (d,) sample, (n, 2) for (n, d) samples; positions[bmu(samples)].")
      .def(
          "quantization_error",
          [](const PySom& s, py::handle samples) {
            bool one = false;
            const Eigen::MatrixXd x =
                samples_arg(samples, s.som->dim(), "Som.quantization_error", &one);
            return without_gil("Som.quantization_error",
                               [&] { return s.som->quantization_error(x); });
          },
          py::arg("samples"), "Mean distance of the samples to their BMU's prototype.")
      .def(
          "topographic_error",
          [](const PySom& s, py::handle samples) {
            bool one = false;
            const Eigen::MatrixXd x =
                samples_arg(samples, s.som->dim(), "Som.topographic_error", &one);
            return without_gil("Som.topographic_error",
                               [&] { return s.som->topographic_error(x); });
          },
          py::arg("samples"),
          "Fraction of the samples whose first and second BMUs are not lattice neighbours.")
      .def(
          "u_matrix", [](const PySom& s) { return matrix_array(s.som->u_matrix()); },
          "(rows, cols): mean distance of each prototype to its lattice neighbours' prototypes.")
      .def(
          "neighbours",
          [](const PySom& s, int unit) {
            if (unit < 0 || unit >= s.som->units())
              throw py::value_error("Som.neighbours: unit must be in 0 .. " +
                                    std::to_string(s.som->units() - 1));
            return s.som->neighbours(unit);
          },
          py::arg("unit"),
          "The units at lattice distance 1 (6 on a hexagonal, 4 on a rectangular lattice, fewer "
          "at the edges).")
      .def("__repr__", [](const PySom& s) {
        return "<affordflow.algorithms.Som " + std::to_string(s.som->shape().rows) + " x " +
               std::to_string(s.som->shape().cols) + " " +
               learning::lattice_name(s.som->shape().lattice) + ", dim " +
               std::to_string(s.som->dim()) + ">";
      });

  a.def(
      "train_som",
      [](py::handle samples, int rows, int cols, const std::string& lattice,
         const std::string& algorithm, int epochs, const std::string& init, double radius_start,
         double radius_end, const std::string& radius_decay, double learning_rate_start,
         double learning_rate_end, const std::string& learning_rate_decay, uint64_t seed,
         int threads) {
        const std::string where = "algorithms.train_som";
        const learning::SomShape shape =
            som_shape_arg(rows, cols, lattice_arg(lattice, where), where);
        learning::SomTrainOptions o;
        if (algorithm == "batch")
          o.algorithm = learning::SomAlgorithm::kBatch;
        else if (algorithm == "sequential")
          o.algorithm = learning::SomAlgorithm::kSequential;
        else
          throw py::value_error(where + ": algorithm must be 'batch' or 'sequential', not '" +
                                algorithm + "'");
        if (init == "linear")
          o.init = learning::SomInit::kLinear;
        else if (init == "random")
          o.init = learning::SomInit::kRandomSamples;
        else
          throw py::value_error(where + ": init must be 'linear' or 'random', not '" + init + "'");
        o.epochs = epochs;
        o.radius_start = radius_start;
        o.radius_end = radius_end;
        o.radius_decay = decay_arg(radius_decay, where + ": radius_decay");
        o.learning_rate_start = learning_rate_start;
        o.learning_rate_end = learning_rate_end;
        o.learning_rate_decay = decay_arg(learning_rate_decay, where + ": learning_rate_decay");
        o.seed = seed;
        o.threads = threads;
        if (threads < 0) throw py::value_error(where + ": threads must be >= 0");
        const Eigen::MatrixXd x = matrix_arg(samples, where + ": samples");
        if (x.rows() == 0) throw py::value_error(where + ": no samples to train on");
        learning::SomTrainResult r =
            without_gil(where, [&] { return learning::train_som(x, shape, o); });
        return PySom{std::make_shared<const learning::Som>(std::move(r.som)),
                     std::move(r.quantization_error)};
      },
      py::arg("samples"), py::kw_only(), py::arg("rows") = 15, py::arg("cols") = 20,
      py::arg("lattice") = "hexagonal", py::arg("algorithm") = "batch", py::arg("epochs") = 100,
      py::arg("init") = "linear", py::arg("radius_start") = 0.0, py::arg("radius_end") = 1.0,
      py::arg("radius_decay") = "linear", py::arg("learning_rate_start") = 0.5,
      py::arg("learning_rate_end") = 0.01, py::arg("learning_rate_decay") = "inverse_time",
      py::arg("seed") = 1, py::arg("threads") = 1,
      "Trains a SOM (learning/som.h) on the rows of samples ((n, d) float64). algorithm 'batch' "
      "(each epoch every prototype becomes the neighbourhood-weighted mean of the samples) or "
      "'sequential' (learning rate from learning_rate_start to learning_rate_end); init "
      "'linear' (mean + the two principal components) or 'random' (random samples, seeded); "
      "Gaussian neighbourhood whose radius (lattice units) goes from radius_start (0 = max(rows, "
      "cols) / 4, at least 1) to radius_end; decays 'linear', 'exponential' or 'inverse_time'. "
      "threads: BMU-search threads of batch training (0 = all cores; the result does not depend "
      "on it). The defaults are the thesis's 15 x 20 hexagonal map, 100 batch epochs. Returns an "
      "algorithms.Som.");

  py::class_<PyGrnn>(a, "Grnn",
                     "A generalized regression neural network (Specht 1991; learning/grnn.h): "
                     "y(q) = sum_i y_i exp(-|q - x_i|^2 / (2 sigma^2)) / sum_i exp(-|q - x_i|^2 "
                     "/ (2 sigma^2)), the exponents shifted by the smallest |q - x_i|^2 so a "
                     "query far from every input gets its nearest inputs' mean.")
      .def(
          py::init([](py::handle inputs, py::handle targets, double sigma) {
            const std::string where = "algorithms.Grnn";
            Eigen::MatrixXd x = matrix_arg(inputs, where + ": inputs");
            bool one = false;
            Eigen::MatrixXd y = matrix_arg(targets, where + ": targets", &one);
            if (one) y.transposeInPlace();
            if (!(sigma > 0.0) || !std::isfinite(sigma))
              throw py::value_error(where + ": sigma must be a positive number, not " + num(sigma));
            if (x.rows() == 0 || x.rows() != y.rows())
              throw py::value_error(
                  where + ": needs at least one input and one target per input (" +
                  std::to_string(x.rows()) + " inputs, " + std::to_string(y.rows()) + " targets)");
            auto g = std::make_shared<const learning::Grnn>(std::move(x), std::move(y), sigma);
            return PyGrnn{std::move(g), one, std::nullopt};
          }),
          py::arg("inputs"), py::arg("targets"), py::arg("sigma"),
          "inputs (n, p), targets (n, q) or (n,) (then predictions are one number per query), "
          "sigma > 0 in the inputs' unit.")
      .def_static(
          "fit",
          [](py::handle inputs, py::handle targets, int folds, double sigma_min, double sigma_max,
             int points, double tolerance, int max_iterations, uint64_t seed) {
            const std::string where = "Grnn.fit";
            Eigen::MatrixXd x = matrix_arg(inputs, where + ": inputs");
            bool one = false;
            Eigen::MatrixXd y = matrix_arg(targets, where + ": targets", &one);
            if (one) y.transposeInPlace();
            if (x.rows() == 0 || x.rows() != y.rows())
              throw py::value_error(
                  where + ": needs at least one input and one target per input (" +
                  std::to_string(x.rows()) + " inputs, " + std::to_string(y.rows()) + " targets)");
            if (folds < 1) throw py::value_error(where + ": folds must be >= 1");
            if (points < 3) throw py::value_error(where + ": points must be >= 3");
            if (max_iterations < 1) throw py::value_error(where + ": max_iterations must be >= 1");
            learning::SigmaSearchOptions o;
            o.folds = folds;
            o.sigma_min = sigma_min;
            o.sigma_max = sigma_max;
            o.search.points = points;
            o.search.tolerance = tolerance;
            o.search.max_iterations = max_iterations;
            o.seed = seed;
            learning::SigmaSearchResult report;
            auto g = without_gil(where, [&] {
              return std::make_shared<const learning::Grnn>(learning::fit_grnn(x, y, o, &report));
            });
            return PyGrnn{std::move(g), one, report.cv_error};
          },
          py::arg("inputs"), py::arg("targets"), py::kw_only(), py::arg("folds") = 5,
          py::arg("sigma_min") = 0.0, py::arg("sigma_max") = 0.0, py::arg("points") = 10,
          py::arg("tolerance") = 1e-3, py::arg("max_iterations") = 10, py::arg("seed") = 1,
          "A GRNN whose sigma minimises the k-fold cross-validated mean absolute error (the "
          "thesis's recursive line search: `points` equally spaced values, then finer ones "
          "around the best, until the improvement is below `tolerance`), fitted on all the "
          "data. sigma range 0 = from the data: [s / 50, 2 s], s the RMS distance of the inputs "
          "to their mean. cv_error holds the chosen sigma's error.")
      .def(
          "predict",
          [](const PyGrnn& g, py::handle queries) -> py::object {
            bool one = false;
            const Eigen::MatrixXd q = matrix_arg(queries, "Grnn.predict: queries", &one);
            if (q.cols() != g.grnn->inputs().cols())
              throw py::value_error("Grnn.predict: queries have " + std::to_string(q.cols()) +
                                    " values, the inputs " +
                                    std::to_string(g.grnn->inputs().cols()));
            const Eigen::MatrixXd y =
                without_gil("Grnn.predict", [&] { return g.grnn->predict(q); });
            if (g.scalar_targets) {
              if (one) return py::float_(y(0, 0));
              return vector_array(y.col(0));
            }
            if (one) return row_array(y, 0);
            return matrix_array(y);
          },
          py::arg("queries"),
          "Predictions for (m, p) queries: (m, q), or for one (p,) query: (q,) (with 1-D "
          "targets: (m,) and a float).")
      .def_property_readonly("sigma", [](const PyGrnn& g) { return g.grnn->sigma(); })
      .def_property_readonly(
          "cv_error", [](const PyGrnn& g) { return g.cv_error; },
          "Grnn.fit: the cross-validated mean absolute error of sigma; None "
          "for a GRNN made with a given sigma")
      .def_property_readonly("inputs",
                             [](const PyGrnn& g) { return matrix_array(g.grnn->inputs()); })
      .def_property_readonly("targets",
                             [](const PyGrnn& g) { return matrix_array(g.grnn->targets()); })
      .def("__repr__", [](const PyGrnn& g) {
        return "<affordflow.algorithms.Grnn " + std::to_string(g.grnn->inputs().rows()) +
               " samples, " + std::to_string(g.grnn->inputs().cols()) + " -> " +
               std::to_string(g.grnn->targets().cols()) + ", sigma " + num(g.grnn->sigma()) + ">";
      });

  a.def(
      "load_dataset",
      [](const std::string& path) {
        const std::string where = "algorithms.load_dataset";
        require_path(path, where);
        learning::DatasetReadResult r =
            without_gil(where, [&] { return learning::read_dataset(path); });
        if (!r.error.empty()) throw py::value_error(where + ": " + r.error);
        return wrap(std::move(r.dataset));
      },
      py::arg("path"),
      "Reads an affordance dataset (learning/dataset_io.h): a directory with trials.csv (one "
      "row per trial: tool, family, phi (degrees), delta (cm), trial, eff_K (metres), PRESET_I "
      "features), optional augmented.csv and dataset.json, or a single trials CSV. Returns an "
      "affordflow.Dataset. ValueError naming the file, column and row of a problem.");

  py::class_<PyModel>(a, "Model",
                      "A saved affordance model (learning/model.h): a directory of model.json "
                      "and .npy arrays written by learn_affordances `models:` or `affordflow "
                      "learn --save-model`. It predicts a tool-pose's affordance vector (the "
                      "effect of every action value, effect_unit: metres) from its feature "
                      "vector.")
      .def(
          "predict",
          [](const PyModel& pm, py::handle features, py::handle phi,
             py::handle delta) -> py::object {
            const std::string where = "Model.predict";
            const learning::AffordanceModel& m = *pm.model;
            const bool grasp = needs_grasp(m);
            if (grasp && (phi.is_none() || delta.is_none()))
              throw py::value_error(where + ": " + pm.path +
                                    " is a canonical multi-model: give the grasp, phi (degrees) "
                                    "and delta (cm)");
            if (!grasp && (!phi.is_none() || !delta.is_none()))
              throw py::value_error(where + ": " + pm.path +
                                    " takes no grasp: phi and delta are for canonical "
                                    "multi-models");
            bool one = false;
            const Eigen::MatrixXd x = model_features(m, features, where, &one);
            std::vector<TrialInfo> grasps;
            if (grasp) {
              const std::vector<double> p = per_row(phi, x.rows(), where + ": phi");
              const std::vector<double> d = per_row(delta, x.rows(), where + ": delta");
              grasps.resize(static_cast<size_t>(x.rows()));
              for (size_t i = 0; i < grasps.size(); ++i) {
                grasps[i].phi_deg = p[i];
                grasps[i].delta_cm = d[i];
              }
            }
            const Eigen::MatrixXd y = without_gil(where, [&] { return m.predict(x, grasps); });
            if (one) return row_array(y, 0);
            return matrix_array(y);
          },
          py::arg("features"), py::kw_only(), py::arg("phi") = py::none(),
          py::arg("delta") = py::none(),
          "The predicted effect (metres) of every action value (action_values) for a "
          "tool-pose, as `affordflow predict` and the predict_affordance node compute it.\n\n"
          "features: an affordflow.FeatureVector (its descriptor and length must be the "
          "model's: descriptor), an affordflow.PointCloud (its OMS-EGI in the model's preset is "
          "computed first, as `affordflow predict --cloud`: frame 'hand', or 'tool' for a "
          "canonical preset), or an array (D,) or (n, D). phi (degrees), delta (cm): the grasp, "
          "only for a canonical multi-model (needs_grasp), a number or one per row.\n"
          "Returns (K,) for one vector, (n, K) for n rows; the best action is "
          "action_values[argmax].")
      .def_property_readonly("path", [](const PyModel& m) { return m.path; })
      .def_property_readonly(
          "architecture", [](const PyModel& m) { return m.model->info().architecture; },
          "'som-grnn', 'multi-model' or 'effect-categories'")
      .def_property_readonly(
          "preset", [](const PyModel& m) { return m.model->info().preset; },
          "the dataset preset it reads, e.g. 'BALAN', 'BALAN_CANON'")
      .def_property_readonly(
          "descriptor", [](const PyModel& m) { return m.model->descriptor(); },
          "the FeatureVector descriptor it reads, e.g. 'omsegi:BALAN'")
      .def_property_readonly("feature_dim",
                             [](const PyModel& m) { return m.model->info().feature_dim; })
      .def_property_readonly("action", [](const PyModel& m) { return m.model->info().action; })
      .def_property_readonly(
          "action_values",
          [](const PyModel& m) {
            const auto& v = m.model->info().action_values;
            return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
          },
          "one predicted effect per value (drag: direction theta, degrees)")
      .def_property_readonly("action_unit",
                             [](const PyModel& m) { return m.model->info().action_unit; })
      .def_property_readonly("effect_unit",
                             [](const PyModel& m) { return m.model->info().effect_unit; })
      .def_property_readonly(
          "needs_grasp", [](const PyModel& m) { return needs_grasp(*m.model); },
          "True for a canonical multi-model: predict needs phi and delta")
      .def_property_readonly("trials", [](const PyModel& m) { return m.model->info().trials; })
      .def_property_readonly("seed", [](const PyModel& m) { return m.model->info().seed; })
      .def_property_readonly("dataset_fingerprint",
                             [](const PyModel& m) { return m.model->info().dataset_fingerprint; })
      .def_property_readonly("software", [](const PyModel& m) { return m.model->info().software; })
      .def_property_readonly(
          "parameters", [](const PyModel& m) { return m.model->info().parameters; },
          "the training configuration, as text")
      .def_property_readonly(
          "tool_poses",
          [](const PyModel& m) {
            py::list out;
            for (const TrialInfo& t : m.model->info().tool_poses) {
              py::dict d;
              d["tool"] = t.tool;
              d["family"] = t.family;
              d["phi_deg"] = t.phi_deg;
              d["delta_cm"] = t.delta_cm;
              out.append(d);
            }
            return out;
          },
          "the tool-poses it was trained on: dicts of tool, family, phi_deg, delta_cm")
      .def("__repr__", [](const PyModel& m) {
        const learning::ModelInfo& i = m.model->info();
        return "<affordflow.algorithms.Model " + i.architecture + " " + i.preset + " (" +
               std::to_string(i.feature_dim) + " -> " + std::to_string(i.action_values.size()) +
               " " + i.action + " effects, " + i.effect_unit + ") '" + m.path + "'>";
      });
  a.def(
      "load_model",
      [](const std::string& dir) {
        const std::string where = "algorithms.load_model";
        require_path(dir, where);
        learning::ModelLoadResult r = without_gil(where, [&] { return learning::load_model(dir); });
        if (!r.error.empty()) throw py::value_error(where + ": " + r.error);
        return PyModel{r.model, dir};
      },
      py::arg("dir"),
      "Loads a saved affordance model directory (model.json + .npy arrays; the version, every "
      "array's size and checksum checked) as an algorithms.Model. ValueError naming the file and "
      "field of a problem.");
}

}  // namespace

void register_algorithms(py::module_& m) {
  py::module_ a = m.def_submodule(
      "algorithms",
      "affordflow's algorithms called directly, without a graph: the functions the node types "
      "wrap, with the same defaults and checks. Units: metres, degrees, centimetres for the "
      "grasp displacement delta, pixels in images. Frames: 'hand' (the hand that holds the "
      "tool: handle along -Y), 'tool' (a tool's canonical base frame), camera (x right, y "
      "down, z forward), the robot root R (X backwards, Y right, Z up). Clouds are "
      "affordflow.PointCloud or (N, 3) arrays (taken to be in the frame a function needs); "
      "arrays in, numpy arrays out. The GIL is released during the C++ work.\n\n"
      "Files: read_cloud, write_cloud, read_image, read_mask. Features: normals, omsegi, "
      "omsegi_length, omsegi_names, shape2d, shape2d_names, normalise_mask. Tool incorporation: "
      "tool_frame, canonize, canonize_model, grasp_angles, view_to_cloud, reconstruct, "
      "estimate_pose. Simulator: Tool, tool, load_tool, tool_names, families, grasp_transform, "
      "exploration_views, drag, pull, render_view, render_views. Learning: Som, train_som, Grnn, "
      "load_dataset, make_splits, percentage_improvement, Model, load_model.");
  register_io(a);
  register_features(a);
  register_perception(a);
  register_sim(a);
  register_learning(a);
}

}  // namespace affordflow::python
