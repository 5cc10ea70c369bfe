// Port types of the core node library: the plain data types that travel between nodes.
#include "affordflow/engine/port_types.h"

#include "affordflow/types/point_cloud.h"
#include "affordflow/types/record.h"

namespace affordflow {

AFFORDFLOW_REGISTER_PORT_TYPE(PointCloud, "PointCloud",
                              "points (metres) in a named frame, optional normals and rgb");
AFFORDFLOW_REGISTER_PORT_TYPE(Record, "Record",
                              "one table row: named columns of int64, double or string values");

}  // namespace affordflow
