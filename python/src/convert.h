// The Python side of affordflow's port types. A value that comes out of the engine is wrapped,
// not copied: the wrapper holds the engine's shared, immutable value and its numpy arrays are
// read-only views of the C++ buffers (kept alive by the wrapper). A value that goes in is copied
// once into the C++ type, unless it is already a wrapper, whose value is passed on as it is.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "affordflow/engine/packet.h"
#include "affordflow/types/affordance_dataset.h"
#include "affordflow/types/camera_info.h"
#include "affordflow/types/camera_view.h"
#include "affordflow/types/feature_vector.h"
#include "affordflow/types/image.h"
#include "affordflow/types/point_cloud.h"
#include "affordflow/types/record.h"

namespace affordflow::python {

namespace py = pybind11;

struct PyPointCloud {
  std::shared_ptr<const PointCloud> value;
};
struct PyImage {
  std::shared_ptr<const Image> value;
};
struct PyFeatureVector {
  std::shared_ptr<const FeatureVector> value;
};
struct PyDataset {
  std::shared_ptr<const AffordanceDataset> value;
};
struct PyCameraView {
  std::shared_ptr<const CameraView> value;
};
/// A value of a type Python has no class for (e.g. the simulator's): carried, not looked into,
/// so a Python node can forward it.
struct PyPacket {
  Packet packet;
};

/// The classes above as affordflow.PointCloud, .Image, .FeatureVector, .Dataset, .CameraView,
/// .Packet.
void register_types(py::module_& m);

/// The port type names Python converts to and from (the rest travel as affordflow.Packet).
const std::vector<std::string>& python_port_types();

/// Rows of one stream share their column list (the CSV and JSON sinks write them as one table):
/// a conversion of dicts keeps the last list and reuses it while the keys are the same.
struct ColumnsCache {
  std::shared_ptr<const std::vector<std::string>> columns;
};

/// The Python object of a packet's value: a wrapper sharing it, a dict for a Record, an
/// affordflow.Packet for other types.
py::object to_python(const Packet& packet);

/// A packet carrying `obj` as port type `type` ("any" or "": the type the object's class names).
/// Throws py::type_error / py::value_error whose message starts with `where`.
Packet from_python(py::handle obj, const std::string& type, int64_t timestamp_ns,
                   const std::string& where, ColumnsCache* columns = nullptr);

/// The port type an object converts to by its class ("" when none: a dict is a Record, an (N, 3)
/// array a PointCloud).
std::string python_type_of(py::handle obj);

// Pieces the algorithm bindings use.
/// A cloud from an affordflow.PointCloud (shared, no copy) or an (N, 3) array (copied to
/// float32; `frame` names it). Throws py::type_error / py::value_error naming `where`.
std::shared_ptr<const PointCloud> cloud_arg(py::handle obj, const std::string& where,
                                            const std::string& frame = "");
/// An image from an affordflow.Image (shared) or an array (copied; `encoding` as Image's).
std::shared_ptr<const Image> image_arg(py::handle obj, const std::string& where,
                                       const std::string& encoding = "");
/// Wrappers of new values (moved in).
py::object wrap(PointCloud cloud);
py::object wrap(Image image);
py::object wrap(FeatureVector vector);
py::object wrap(AffordanceDataset dataset);
/// A read-only (N, 3) float32 view of `v`, alive as long as `owner`.
py::array vec3_view(const std::vector<Eigen::Vector3f>& v, py::handle owner);
/// A read-only 1-D view.
py::array floats_view(const std::vector<float>& v, py::handle owner);
/// Copies of Eigen values as float64 arrays.
py::array matrix_array(const Eigen::MatrixXd& m);
py::array isometry_array(const Eigen::Isometry3d& T);
Eigen::Isometry3d isometry_arg(py::handle obj, const std::string& where);

/// "mono8", "rgb8", "16UC1", "32FC1", "label16" (ROS's names where ROS has one).
const char* encoding_name(PixelFormat f);

}  // namespace affordflow::python
