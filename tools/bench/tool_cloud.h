// The benchmarks' tool-like cloud: a 20 cm handle (radius 1 cm) along -Y and a 10 x 2 x 4 cm head,
// `n` points spread by area with their normals, in the hand frame, seeded (the same cloud in every
// benchmark that uses it).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <random>

#include "affordflow/types/point_cloud.h"

namespace affordflow {

inline PointCloud tool_cloud(size_t n) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const float pi = 3.14159265f, r = 0.01f, handle = 0.2f;
  const Eigen::Vector3f half(0.05f, 0.01f, 0.02f);
  const Eigen::Vector3f centre(0.04f, -0.21f, 0.0f);
  const float faces[3] = {4 * half.y() * half.z(), 4 * half.x() * half.z(),
                          4 * half.x() * half.y()};
  const float handle_area = 2 * pi * r * handle, head_area = 2 * (faces[0] + faces[1] + faces[2]);
  PointCloud c;
  c.frame = "hand";
  while (c.size() < n) {
    if (u(rng) * (handle_area + head_area) < handle_area) {
      const float a = 2 * pi * u(rng);
      c.points.emplace_back(r * std::cos(a), -handle * u(rng), r * std::sin(a));
      c.normals.emplace_back(std::cos(a), 0.0f, std::sin(a));
      continue;
    }
    float pick = u(rng) * head_area / 2;
    int axis = 0;
    while (axis < 2 && pick > faces[axis]) pick -= faces[axis++];
    const float sign = u(rng) < 0.5f ? -1.0f : 1.0f;
    Eigen::Vector3f p;
    for (int k = 0; k < 3; ++k) p[k] = (2 * u(rng) - 1) * half[k];
    p[axis] = sign * half[axis];
    Eigen::Vector3f normal = Eigen::Vector3f::Zero();
    normal[axis] = sign;
    c.points.push_back(centre + p);
    c.normals.push_back(normal);
  }
  return c;
}

}  // namespace affordflow
