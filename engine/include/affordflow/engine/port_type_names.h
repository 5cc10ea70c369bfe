// The one vocabulary of port type names: PortType<T>::name is the name under which C++ type T
// travels on ports ("PointCloud", "CameraView", ...). Typed port declarations take their type
// name from here, and AFFORDFLOW_REGISTER_PORT_TYPE checks that a registration agrees, so a type
// cannot travel under two names.
#pragma once

namespace affordflow {

/// Specialised once per port type with AFFORDFLOW_PORT_TYPE_NAME, at namespace affordflow scope
/// (the plain data types of engine/types here; e.g. the simulator's next to its types).
template <class T>
struct PortType;

/// The type of ports that accept (inputs) or forward (outputs) every type.
struct AnyValue {};

#define AFFORDFLOW_PORT_TYPE_NAME(T, NAME)    \
  template <>                                 \
  struct PortType<T> {                        \
    static constexpr const char* name = NAME; \
  }

AFFORDFLOW_PORT_TYPE_NAME(AnyValue, "any");

struct PointCloud;
struct Record;
struct Image;
struct FeatureVector;
struct AffordanceDataset;
struct CameraView;
struct CameraInfo;
struct MarkerArray;
AFFORDFLOW_PORT_TYPE_NAME(PointCloud, "PointCloud");
AFFORDFLOW_PORT_TYPE_NAME(Record, "Record");
AFFORDFLOW_PORT_TYPE_NAME(Image, "Image");
AFFORDFLOW_PORT_TYPE_NAME(FeatureVector, "FeatureVector");
AFFORDFLOW_PORT_TYPE_NAME(AffordanceDataset, "Dataset");
AFFORDFLOW_PORT_TYPE_NAME(CameraView, "CameraView");
AFFORDFLOW_PORT_TYPE_NAME(CameraInfo, "CameraInfo");
AFFORDFLOW_PORT_TYPE_NAME(MarkerArray, "MarkerArray");

}  // namespace affordflow
