// NumPy .npy files of float64 matrices: what model files keep their arrays in, so that
// `numpy.load("tool_pose_som.npy")` reads one without affordflow. Format 1.0
// (https://numpy.org/doc/stable/reference/generated/numpy.lib.format.html): magic, a header
// dict {'descr': '<f8', 'fortran_order': False, 'shape': (R, C)}, then the values row-major.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

namespace affordflow::learning {

/// Writes `m` (any shape, 2-D) to `path`; "" or an error naming the path.
std::string write_npy(const std::string& path, const Eigen::MatrixXd& m);

struct NpyReadResult {
  Eigen::MatrixXd matrix;
  std::string error;   ///< "" on success; else names the file and what is wrong
  uint32_t crc32 = 0;  ///< of the whole file
};

/// Reads a 2-D (or 1-D, as one row) little-endian float64 C-order array. Never trusts the
/// header: a shape whose values the file does not hold, another dtype, Fortran order or a
/// malformed header is an error, and nothing larger than the file is allocated.
NpyReadResult read_npy(const std::string& path);

/// CRC-32 (zlib) of a file written by write_npy, for the model manifest.
uint32_t npy_crc32(const Eigen::MatrixXd& m);

}  // namespace affordflow::learning
