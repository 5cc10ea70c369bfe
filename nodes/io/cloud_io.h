// Reading and writing point cloud files (.pcd, .ply). Plain functions: no engine or PCL types.
#pragma once

#include <cstddef>
#include <string>

#include "affordflow/types/point_cloud.h"

namespace affordflow {

struct CloudReadResult {
  PointCloud cloud;               ///< frame left empty: PCD and PLY do not store it
  size_t dropped_non_finite = 0;  ///< points dropped for a NaN/inf coordinate
  std::string error;              ///< "" on success, else names the file and what is wrong
};

/// Reads a .pcd or .ply file (chosen by extension, case-insensitive). Keeps x/y/z (metres),
/// normal_x/y/z and rgb/rgba (as 0x00RRGGBB) when present. Points with a non-finite coordinate
/// are dropped and counted when drop_non_finite, else they are an error. A missing, empty,
/// corrupt or zero-point file is an error, never a crash.
CloudReadResult read_cloud_file(const std::string& path, bool drop_non_finite);

/// True when the path ends in .pcd or .ply (case-insensitive).
bool has_cloud_extension(const std::string& path);

/// Writes a cloud as .pcd or .ply (by extension), binary or ASCII, with normals and rgb when
/// present. The frame is not stored. Returns "" or an error naming the file.
std::string write_cloud_file(const PointCloud& cloud, const std::string& path, bool binary);

}  // namespace affordflow
