// Data augmentation of tool-poses (thesis code: +/- 3 deg uniform jitter of the pose, 30 samples
// per tool-pose): small random rotations of the oriented model about the hand-frame origin (the
// centre of the pose's rotation, P' = R P), applied to its points and normals alike.
//
// Sample j of a tool-pose: three angles drawn in order ax, ay, az, each uniform in
// [-max_deg, +max_deg] (u = (g() >> 11) * 2^-53, angle = max_deg * (2u - 1)), and the rotation
// R = Rz(az) * Ry(ay) * Rx(ax), from g = std::mt19937_64(splitmix64(seed ^ splitmix64(key))),
// where key identifies the tool-pose (the nodes use the packet's timestamp in ns). So the same
// seed and key give the same rotations (the same bytes), whatever else is in the stream.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace affordflow {

struct JitterOptions {
  int samples = 30;      ///< K rotations per tool-pose
  double max_deg = 3.0;  ///< bound of each angle, degrees
  uint64_t seed = 0;
};

/// SplitMix64's output function of x (a bijective 64-bit mix).
uint64_t splitmix64(uint64_t x);

/// The K rotations (hand frame) for the tool-pose `key`.
std::vector<Eigen::Matrix3f> jitter_rotations(const JitterOptions& options, uint64_t key);

/// out[i] = r * in[i].
void rotate_vectors(const std::vector<Eigen::Vector3f>& in, const Eigen::Matrix3f& r,
                    std::vector<Eigen::Vector3f>& out);

}  // namespace affordflow
