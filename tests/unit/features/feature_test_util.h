// Synthetic clouds for the feature tests (metres, hand frame unless said otherwise).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "affordflow/types/point_cloud.h"

namespace affordflow::test {

/// n points uniform in [-0.1, 0.1]^3 (y in [-0.3, 0]) with uniform random unit normals.
inline PointCloud random_cloud(size_t n, uint32_t seed, bool normals = true) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  PointCloud c;
  c.frame = "hand";
  for (size_t i = 0; i < n; ++i) {
    c.points.emplace_back(0.1f * u(rng), 0.15f * u(rng) - 0.15f, 0.1f * u(rng));
    if (!normals) continue;
    Eigen::Vector3f v;
    do {
      v = Eigen::Vector3f(u(rng), u(rng), u(rng));
    } while (v.squaredNorm() < 1e-3f || v.squaredNorm() > 1.0f);
    c.normals.push_back(v.normalized());
  }
  return c;
}

/// A tool-like surface: a handle (cylinder, radius 1 cm, y from -0.2 to 0) and a head (a
/// 10 x 2 x 4 cm box at the far end), n points spread by area, with exact outward normals.
inline PointCloud tool_surface(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const float kPi = 3.14159265f;
  const float r = 0.01f, handle = 0.2f;
  const float hx = 0.10f, hy = 0.02f, hz = 0.04f;  // head size
  const float handle_area = 2 * kPi * r * handle;
  const float faces[3] = {hy * hz, hx * hz, hx * hy};  // +-x, +-y, +-z face areas
  const float head_area = 2 * (faces[0] + faces[1] + faces[2]);
  PointCloud c;
  c.frame = "hand";
  for (size_t i = 0; i < n; ++i) {
    if (u(rng) * (handle_area + head_area) < handle_area) {
      const float a = 2 * kPi * u(rng), y = -handle * u(rng);
      c.points.emplace_back(r * std::cos(a), y, r * std::sin(a));
      c.normals.emplace_back(std::cos(a), 0.0f, std::sin(a));
      continue;
    }
    // Head centred at (hx / 2 - r, -handle - hy / 2, 0).
    const Eigen::Vector3f centre(hx / 2 - r, -handle - hy / 2, 0.0f);
    const Eigen::Vector3f half(hx / 2, hy / 2, hz / 2);
    float pick = u(rng) * head_area / 2;
    int axis = 0;
    while (axis < 2 && pick > faces[axis]) pick -= faces[axis++];
    const float sign = u(rng) < 0.5f ? -1.0f : 1.0f;
    Eigen::Vector3f p;
    for (int a = 0; a < 3; ++a) p[a] = (2 * u(rng) - 1) * half[a];
    p[axis] = sign * half[axis];
    Eigen::Vector3f nrm = Eigen::Vector3f::Zero();
    nrm[axis] = sign;
    c.points.push_back(centre + p);
    c.normals.push_back(nrm);
  }
  return c;
}

/// Brute force: the k smallest squared distances from point i to the points, ascending.
inline std::vector<float> sorted_distances(const std::vector<Eigen::Vector3f>& p, size_t i,
                                           size_t k) {
  std::vector<float> d;
  d.reserve(p.size());
  for (const Eigen::Vector3f& q : p) {
    const float dx = q.x() - p[i].x(), dy = q.y() - p[i].y(), dz = q.z() - p[i].z();
    d.push_back(dx * dx + dy * dy + dz * dz);
  }
  k = std::min(k, d.size());
  std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
  d.resize(k);
  return d;
}

}  // namespace affordflow::test
