// Shared pieces of the Python module's files.
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "affordflow/engine/port_type_names.h"
#include "affordflow/types/affordance_dataset.h"
#include "affordflow/types/camera_info.h"
#include "affordflow/types/camera_view.h"
#include "affordflow/types/feature_vector.h"
#include "affordflow/types/image.h"
#include "affordflow/types/markers.h"
#include "affordflow/types/point_cloud.h"
#include "affordflow/types/record.h"

namespace affordflow::python {

namespace py = pybind11;

/// An attribute of the compiled module (e.g. the exception classes GraphError, RunError).
py::object module_attr(const char* name);

template <class T>
struct TypeTag {
  using type = T;
};

/// Calls f(TypeTag<T>{}) for the C++ type of port type `name` among the types of the core
/// library (and "any"); false when `name` is none of them.
template <class F>
bool with_port_type(const std::string& name, F&& f) {
  if (name == "PointCloud") {
    f(TypeTag<PointCloud>{});
  } else if (name == "Image") {
    f(TypeTag<Image>{});
  } else if (name == "FeatureVector") {
    f(TypeTag<FeatureVector>{});
  } else if (name == "Record") {
    f(TypeTag<Record>{});
  } else if (name == "CameraView") {
    f(TypeTag<CameraView>{});
  } else if (name == "CameraInfo") {
    f(TypeTag<CameraInfo>{});
  } else if (name == "Dataset") {
    f(TypeTag<AffordanceDataset>{});
  } else if (name == "MarkerArray") {
    f(TypeTag<MarkerArray>{});
  } else if (name == "any") {
    f(TypeTag<AnyValue>{});
  } else {
    return false;
  }
  return true;
}

void register_graph_api(py::module_& m);
void register_python_nodes(py::module_& m);
#ifdef AFFORDFLOW_PY_ALGORITHMS
void register_algorithms(py::module_& m);
/// make_splits and percentage_improvement, into the algorithms submodule.
void register_learning_api(py::module_& algorithms);
#endif

}  // namespace affordflow::python
