#include "perception/segmentation.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace affordflow {

namespace {

/// Depth in metres as a float matrix (0 = no measurement), whatever the input format.
bool depth_metres(const Image& depth, cv::Mat& out, std::string& error) {
  if (depth.empty()) {
    error = "empty depth image";
    return false;
  }
  if (depth.data.size() < depth.stride() * static_cast<size_t>(depth.height)) {
    error = "depth image buffer is smaller than width x height";
    return false;
  }
  out.create(depth.height, depth.width, CV_32F);
  if (depth.format == PixelFormat::kDepth32F) {
    for (int y = 0; y < depth.height; ++y) {
      const float* s = depth.row<float>(y);
      float* d = out.ptr<float>(y);
      for (int x = 0; x < depth.width; ++x) d[x] = std::isfinite(s[x]) && s[x] > 0 ? s[x] : 0.f;
    }
  } else if (depth.format == PixelFormat::kDepth16Mm) {
    for (int y = 0; y < depth.height; ++y) {
      const uint16_t* s = depth.row<uint16_t>(y);
      float* d = out.ptr<float>(y);
      for (int x = 0; x < depth.width; ++x) d[x] = static_cast<float>(s[x]) * 0.001f;
    }
  } else {
    error = "depth image must be float metres or 16-bit millimetres";
    return false;
  }
  return true;
}

}  // namespace

SegmentResult segment_closest_blob(const Image& depth, const SegmentParams& p) {
  SegmentResult r;
  cv::Mat d;
  if (!depth_metres(depth, d, r.error)) return r;
  // The closest depth is a quantile of the measurements in range. A histogram of 1 mm bins finds
  // the bin that holds it, then only that bin's values are ranked: the same value as ranking
  // every pixel, without a buffer of the whole image.
  // Float bounds with the same meaning as comparing the float depth with the double limits.
  float zmin = static_cast<float>(p.min_depth_m), zmax = static_cast<float>(p.max_depth_m);
  if (static_cast<double>(zmin) < p.min_depth_m) zmin = std::nextafter(zmin, HUGE_VALF);
  if (static_cast<double>(zmax) > p.max_depth_m) zmax = std::nextafter(zmax, -HUGE_VALF);
  const float per_bin = 1000.0f;  // 1 mm bins
  const size_t bins = static_cast<size_t>(std::max(0.0f, (zmax - zmin) * per_bin)) + 2;
  std::vector<uint32_t> hist(bins, 0);
  // Monotonic in z, so the bins keep the order of the depths.
  auto bin_of = [&](float z) {
    return std::min(bins - 1, static_cast<size_t>((z - zmin) * per_bin));
  };
  size_t n_valid = 0;
  for (int y = 0; y < d.rows; ++y) {
    const float* row = d.ptr<float>(y);
    for (int x = 0; x < d.cols; ++x) {
      const float z = row[x];
      if (z >= zmin && z <= zmax) {
        ++hist[bin_of(z)];
        ++n_valid;
      }
    }
  }
  if (n_valid == 0) {
    r.error = "no valid depth in range [" + std::to_string(p.min_depth_m) + ", " +
              std::to_string(p.max_depth_m) + "] m (empty or all-invalid view)";
    return r;
  }
  const size_t q =
      std::min(n_valid - 1, static_cast<size_t>(p.closest_quantile * static_cast<double>(n_valid)));
  size_t below = 0, qbin = 0;
  while (below + hist[qbin] <= q) below += hist[qbin++];
  std::vector<float> in_bin;
  in_bin.reserve(hist[qbin]);
  for (int y = 0; y < d.rows; ++y) {
    const float* row = d.ptr<float>(y);
    for (int x = 0; x < d.cols; ++x) {
      const float z = row[x];
      if (z >= zmin && z <= zmax && bin_of(z) == qbin) in_bin.push_back(z);
    }
  }
  std::nth_element(in_bin.begin(), in_bin.begin() + static_cast<long>(q - below), in_bin.end());
  r.closest_m = in_bin[q - below];
  const float lo = static_cast<float>(std::max(p.min_depth_m, r.closest_m - 0.01));
  const float hi = static_cast<float>(r.closest_m + p.near_range_m);
  const float jump = static_cast<float>(p.depth_jump_m);
  // The near-range pixels, and their bounding box: the clean-up and the components are computed
  // only there (with a margin wider than the structuring element, so the result is the same as
  // on the whole image).
  cv::Mat mask(d.rows, d.cols, CV_8U, cv::Scalar(0));
  int x0 = d.cols, y0 = d.rows, x1 = -1, y1 = -1;
  for (int y = 0; y < d.rows; ++y) {
    const float* row = d.ptr<float>(y);
    uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = 0; x < d.cols; ++x) {
      const float z = row[x];
      if (z < lo || z > hi) continue;
      // A pixel next to a much nearer neighbour lies behind a depth edge: not connected.
      bool edge = false;
      if (x > 0 && row[x - 1] > 0 && row[x - 1] < z - jump) edge = true;
      if (x + 1 < d.cols && row[x + 1] > 0 && row[x + 1] < z - jump) edge = true;
      if (y > 0 && d.ptr<float>(y - 1)[x] > 0 && d.ptr<float>(y - 1)[x] < z - jump) edge = true;
      if (y + 1 < d.rows && d.ptr<float>(y + 1)[x] > 0 && d.ptr<float>(y + 1)[x] < z - jump)
        edge = true;
      if (edge) continue;
      m[x] = 255;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
  }
  int best = 0, best_area = 0;
  cv::Mat labels;
  cv::Rect roi;
  if (x1 >= 0) {
    const int margin = 2 * std::max(p.morph_radius_px, 0) + 2;
    roi = cv::Rect(cv::Point(std::max(0, x0 - margin), std::max(0, y0 - margin)),
                   cv::Point(std::min(d.cols, x1 + 1 + margin), std::min(d.rows, y1 + 1 + margin)));
    cv::Mat sub = mask(roi).clone();
    if (p.morph_radius_px > 0) {
      const int k = 2 * p.morph_radius_px + 1;
      const cv::Mat se = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k));
      cv::morphologyEx(sub, sub, cv::MORPH_OPEN, se);
      cv::morphologyEx(sub, sub, cv::MORPH_CLOSE, se);
    }
    cv::Mat stats, centroids;
    const int n = cv::connectedComponentsWithStats(sub, labels, stats, centroids, 8, CV_32S);
    for (int i = 1; i < n; ++i) {
      const int area = stats.at<int>(i, cv::CC_STAT_AREA);
      if (area > best_area) {
        best_area = area;
        best = i;
      }
    }
  }
  if (best == 0 || best_area < p.min_pixels) {
    r.error = "no object: the largest near blob has " + std::to_string(best_area) +
              " pixels (at least " + std::to_string(p.min_pixels) + " needed)";
    return r;
  }
  r.mask = Image(depth.width, depth.height, PixelFormat::kGray8);
  r.mask.frame = depth.frame;
  for (int y = 0; y < roi.height; ++y) {
    const int* l = labels.ptr<int>(y);
    const float* z = d.ptr<float>(roi.y + y) + roi.x;
    uint8_t* out = r.mask.row<uint8_t>(roi.y + y) + roi.x;
    for (int x = 0; x < roi.width; ++x) {
      if (l[x] != best) continue;
      out[x] = 255;
      if (z[x] > 0) ++r.pixels;
    }
  }
  return r;
}

PointCloud seg2cloud(const Image& depth, const Image& mask, const CameraIntrinsics& in,
                     const Eigen::Isometry3d& T_hand_camera) {
  PointCloud out;
  out.frame = "hand";
  if (depth.empty() || depth.data.size() < depth.stride() * static_cast<size_t>(depth.height))
    return out;
  const bool f32 = depth.format == PixelFormat::kDepth32F;
  if (!f32 && depth.format != PixelFormat::kDepth16Mm) return out;
  const bool use_mask = !mask.empty();
  if (use_mask && (mask.width != depth.width || mask.height != depth.height ||
                   mask.format != PixelFormat::kGray8))
    return out;
  const Eigen::Matrix3f R = T_hand_camera.linear().cast<float>();
  const Eigen::Vector3f T = T_hand_camera.translation().cast<float>();
  const float ifx = static_cast<float>(1.0 / in.fx), ify = static_cast<float>(1.0 / in.fy);
  const float cx = static_cast<float>(in.cx), cy = static_cast<float>(in.cy);
  // Only the mask's pixels are read, in the depth's own format (no converted copy).
  for (int y = 0; y < depth.height; ++y) {
    const uint8_t* m = use_mask ? mask.row<uint8_t>(y) : nullptr;
    const float* zf = f32 ? depth.row<float>(y) : nullptr;
    const uint16_t* zm = f32 ? nullptr : depth.row<uint16_t>(y);
    for (int x = 0; x < depth.width; ++x) {
      if (m && !m[x]) continue;
      const float z = f32 ? zf[x] : static_cast<float>(zm[x]) * 0.001f;
      if (!(z > 0) || !std::isfinite(z)) continue;
      const Eigen::Vector3f pc((static_cast<float>(x) - cx) * ifx * z,
                               (static_cast<float>(y) - cy) * ify * z, z);
      out.points.push_back(R * pc + T);
    }
  }
  return out;
}

}  // namespace affordflow
