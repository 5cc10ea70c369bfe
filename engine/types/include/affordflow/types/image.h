// Image: a plain pixel buffer (row-major, tightly packed) with its format and frame.
// No OpenCV types here; algorithm code wraps the buffer in a cv::Mat header without copying.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace affordflow {

enum class PixelFormat {
  kGray8,      ///< uint8, 1 channel (masks: 0 background, 255 foreground)
  kRgb8,       ///< uint8, 3 channels, R G B
  kDepth16Mm,  ///< uint16 depth in millimetres, 0 = no measurement
  kDepth32F,   ///< float depth in metres along the optical axis, 0 or NaN = no measurement
  kLabel16,    ///< uint16 labels (0 = background)
};

inline size_t bytes_per_pixel(PixelFormat f) {
  switch (f) {
    case PixelFormat::kGray8:
      return 1;
    case PixelFormat::kRgb8:
      return 3;
    case PixelFormat::kDepth16Mm:
      return 2;
    case PixelFormat::kDepth32F:
      return 4;
    case PixelFormat::kLabel16:
      return 2;
  }
  return 1;
}

/// Pinhole intrinsics in pixels; a pixel (u, v) sees the ray ((u - cx) / fx, (v - cy) / fy, 1)
/// in the camera frame (x right, y down, z forward, metres).
struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;
};

struct Image {
  int width = 0;
  int height = 0;
  PixelFormat format = PixelFormat::kGray8;
  std::string frame;          ///< e.g. "camera"
  std::vector<uint8_t> data;  ///< height * width * bytes_per_pixel(format)

  Image() = default;
  Image(int w, int h, PixelFormat f) : width(w), height(h), format(f) {
    data.assign(static_cast<size_t>(w) * h * bytes_per_pixel(f), 0);
  }
  bool empty() const { return width == 0 || height == 0; }
  size_t stride() const { return static_cast<size_t>(width) * bytes_per_pixel(format); }
  template <class T>
  T* row(int y) {
    return reinterpret_cast<T*>(data.data() + static_cast<size_t>(y) * stride());
  }
  template <class T>
  const T* row(int y) const {
    return reinterpret_cast<const T*>(data.data() + static_cast<size_t>(y) * stride());
  }
};

}  // namespace affordflow
