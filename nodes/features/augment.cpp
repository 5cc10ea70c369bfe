#include "features/augment.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

namespace affordflow {

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::vector<Eigen::Matrix3f> jitter_rotations(const JitterOptions& options, uint64_t key) {
  std::mt19937_64 generator(splitmix64(options.seed ^ splitmix64(key)));
  // The uniform draw is written out (not std::uniform_real_distribution, whose algorithm the
  // standard leaves open) so that every standard library gives the same angles.
  auto angle = [&]() {
    const double u = static_cast<double>(generator() >> 11) * 0x1.0p-53;
    return options.max_deg * (2.0 * u - 1.0) * (M_PI / 180.0);
  };
  std::vector<Eigen::Matrix3f> rotations;
  rotations.reserve(static_cast<size_t>(std::max(options.samples, 0)));
  for (int j = 0; j < options.samples; ++j) {
    const double ax = angle();
    const double ay = angle();
    const double az = angle();
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(az, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(ay, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    rotations.push_back(r.cast<float>());
  }
  return rotations;
}

void rotate_vectors(const std::vector<Eigen::Vector3f>& in, const Eigen::Matrix3f& r,
                    std::vector<Eigen::Vector3f>& out) {
  out.resize(in.size());
  for (size_t i = 0; i < in.size(); ++i) out[i] = r * in[i];
}

}  // namespace affordflow
