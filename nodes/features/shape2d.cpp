#include "features/shape2d.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>
#include <utility>

namespace affordflow {
namespace {

using Vec2 = Eigen::Vector2d;
constexpr double kPi = 3.14159265358979323846;

double safe_div(double a, double b) {
  if (b == 0.0) return 0.0;
  const double r = a / b;
  return std::isfinite(r) ? r : 0.0;
}

/// Angle of a direction in the y-up frame (image v points down), radians.
double up_angle(const Vec2& d) {
  return std::atan2(-d.y(), d.x());
}

/// Bin of an angle among 8 bins of 45 deg centred on 0, 45, ..., 315 deg.
int angle_bin(double angle) {
  double a = std::fmod(angle + kPi / 8.0, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  return static_cast<int>(a / (kPi / 4.0)) % 8;
}

/// (-pi, pi]
double wrap_angle(double a) {
  a = std::fmod(a, 2.0 * kPi);
  if (a > kPi) a -= 2.0 * kPi;
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

std::vector<std::string> build_names() {
  std::vector<std::string> n = {"hull_area", "solidity"};
  for (int i = 1; i <= 5; ++i) n.push_back("defect_depth_" + std::to_string(i));
  for (int i = 0; i < 8; ++i) n.push_back("defect_angle_" + std::to_string(45 * i));
  for (const char* kind : {"skel_branch_", "skel_end_"})
    for (const char* side : {"left", "right", "below", "above"})
      n.push_back(std::string(kind) + side);
  for (const char* s :
       {"nu11", "nu02", "nu20", "area", "perimeter", "compactness", "length", "width",
        "aspect_ratio", "ext_right", "ext_left", "elongation", "rectangularity", "bending_energy"})
    n.emplace_back(s);
  for (int i = 0; i < 8; ++i) n.push_back("angle_hist_" + std::to_string(45 * i));
  for (int i = 1; i <= 15; ++i) n.push_back("fourier_" + std::to_string(i));
  for (int i = 1; i <= 15; ++i) n.push_back("wavelet_" + std::to_string(i));
  return n;
}

std::string check_mask(const Image& mask) {
  if (mask.empty()) {
    return "mask is empty (" + std::to_string(mask.width) + " x " + std::to_string(mask.height) +
           " pixels)";
  }
  if (mask.format != PixelFormat::kGray8) return "mask must be an 8-bit gray image";
  if (mask.width < 0 || mask.height < 0 ||
      mask.data.size() != static_cast<size_t>(mask.width) * static_cast<size_t>(mask.height)) {
    return "mask buffer holds " + std::to_string(mask.data.size()) + " bytes for " +
           std::to_string(mask.width) + " x " + std::to_string(mask.height) + " pixels";
  }
  return "";
}

cv::Mat wrap(const Image& image) {
  return cv::Mat(image.height, image.width, CV_8UC1, const_cast<uint8_t*>(image.data.data()),
                 image.stride());
}

// ------------------------------------------------------------------------------------------
// Skeleton: Zhang-Suen thinning of a 0/1 image whose border rows and columns are 0.
struct Binary {
  int w = 0, h = 0;
  std::vector<uint8_t> px;
  uint8_t at(int x, int y) const { return px[static_cast<size_t>(y) * w + x]; }
  /// The 8 neighbours clockwise from north: N, NE, E, SE, S, SW, W, NW.
  void ring(int x, int y, uint8_t p[8]) const {
    p[0] = at(x, y - 1), p[1] = at(x + 1, y - 1), p[2] = at(x + 1, y), p[3] = at(x + 1, y + 1);
    p[4] = at(x, y + 1), p[5] = at(x - 1, y + 1), p[6] = at(x - 1, y), p[7] = at(x - 1, y - 1);
  }
};

int ring_sum(const uint8_t p[8]) {
  int s = 0;
  for (int i = 0; i < 8; ++i) s += p[i];
  return s;
}

/// 0 -> 1 transitions around the ring (the number of runs of set neighbours).
int ring_runs(const uint8_t p[8]) {
  int a = 0;
  for (int i = 0; i < 8; ++i) a += (p[i] == 0 && p[(i + 1) % 8] == 1) ? 1 : 0;
  return a;
}

void thin(Binary& b) {
  std::vector<size_t> marked;
  for (bool changed = true; changed;) {
    changed = false;
    for (int step = 0; step < 2; ++step) {
      marked.clear();
      for (int y = 1; y + 1 < b.h; ++y) {
        for (int x = 1; x + 1 < b.w; ++x) {
          if (!b.at(x, y)) continue;
          uint8_t p[8];
          b.ring(x, y, p);
          const int n = ring_sum(p);
          if (n < 2 || n > 6 || ring_runs(p) != 1) continue;
          // p[0]=N p[2]=E p[4]=S p[6]=W
          const bool ok = step == 0 ? (!(p[0] && p[2] && p[4]) && !(p[2] && p[4] && p[6]))
                                    : (!(p[0] && p[2] && p[6]) && !(p[0] && p[4] && p[6]));
          if (ok) marked.push_back(static_cast<size_t>(y) * b.w + x);
        }
      }
      for (size_t i : marked) b.px[i] = 0;
      changed = changed || !marked.empty();
    }
  }
}

/// Centres of the 8-connected groups of the flagged pixels.
std::vector<Vec2> group_centres(const Binary& flags) {
  std::vector<Vec2> centres;
  std::vector<uint8_t> seen(flags.px.size(), 0);
  std::vector<std::pair<int, int>> stack;
  for (int y = 0; y < flags.h; ++y) {
    for (int x = 0; x < flags.w; ++x) {
      const size_t i = static_cast<size_t>(y) * flags.w + x;
      if (!flags.px[i] || seen[i]) continue;
      Vec2 sum = Vec2::Zero();
      int count = 0;
      seen[i] = 1;
      stack.assign(1, {x, y});
      while (!stack.empty()) {
        const auto [cx, cy] = stack.back();
        stack.pop_back();
        sum += Vec2(cx, cy);
        ++count;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = cx + dx, ny = cy + dy;
            if (nx < 0 || ny < 0 || nx >= flags.w || ny >= flags.h) continue;
            const size_t j = static_cast<size_t>(ny) * flags.w + nx;
            if (flags.px[j] && !seen[j]) {
              seen[j] = 1;
              stack.push_back({nx, ny});
            }
          }
        }
      }
      centres.push_back(sum / count);
    }
  }
  return centres;
}

struct SkeletonCounts {
  int branch[4] = {0, 0, 0, 0};  // left, right, below, above
  int end[4] = {0, 0, 0, 0};
};

void count_sides(const std::vector<Vec2>& points, const Vec2& centroid, int out[4]) {
  for (const Vec2& p : points) {
    ++out[p.x() < centroid.x() ? 0 : 1];
    ++out[p.y() >= centroid.y() ? 2 : 3];
  }
}

SkeletonCounts skeleton_counts(const std::vector<cv::Point>& contour, const Vec2& centroid) {
  const cv::Rect box = cv::boundingRect(contour);
  cv::Mat filled = cv::Mat::zeros(box.height + 2, box.width + 2, CV_8UC1);
  const std::vector<std::vector<cv::Point>> one = {contour};
  cv::drawContours(filled, one, 0, cv::Scalar(1), cv::FILLED, cv::LINE_8, cv::noArray(), INT_MAX,
                   cv::Point(1 - box.x, 1 - box.y));
  Binary b;
  b.w = filled.cols;
  b.h = filled.rows;
  b.px.assign(filled.datastart, filled.dataend);
  thin(b);
  Binary ends, branches;
  ends.w = branches.w = b.w;
  ends.h = branches.h = b.h;
  ends.px.assign(b.px.size(), 0);
  branches.px.assign(b.px.size(), 0);
  for (int y = 1; y + 1 < b.h; ++y) {
    for (int x = 1; x + 1 < b.w; ++x) {
      if (!b.at(x, y)) continue;
      uint8_t p[8];
      b.ring(x, y, p);
      const int n = ring_sum(p), runs = ring_runs(p);
      const size_t i = static_cast<size_t>(y) * b.w + x;
      if (n == 0 || (runs == 1 && n <= 2)) ends.px[i] = 1;
      if (runs >= 3) branches.px[i] = 1;
    }
  }
  const Vec2 offset(box.x - 1, box.y - 1);
  auto to_image = [&](std::vector<Vec2> v) {
    for (Vec2& p : v) p += offset;
    return v;
  };
  SkeletonCounts counts;
  count_sides(to_image(group_centres(branches)), centroid, counts.branch);
  count_sides(to_image(group_centres(ends)), centroid, counts.end);
  return counts;
}

// ------------------------------------------------------------------------------------------
struct Defect {
  double depth;
  double angle;  // bisector direction, y-up radians
};

std::vector<Defect> convexity_defects(const std::vector<Vec2>& p, std::vector<int> hull,
                                      double min_depth) {
  std::vector<Defect> defects;
  const int n = static_cast<int>(p.size());
  std::sort(hull.begin(), hull.end());
  hull.erase(std::unique(hull.begin(), hull.end()), hull.end());
  const int h = static_cast<int>(hull.size());
  if (h < 3 || n < 4) return defects;
  for (int i = 0; i < h; ++i) {
    const int a = hull[i], b = hull[(i + 1) % h];
    const Vec2 s = p[a], e = p[b];
    const Vec2 edge = e - s;
    const double length = edge.norm();
    if (length == 0.0) continue;
    double best = -1.0;
    int far = -1;
    for (int j = (a + 1) % n; j != b; j = (j + 1) % n) {
      const Vec2 d = p[j] - s;
      const double depth = std::abs(edge.x() * d.y() - edge.y() * d.x()) / length;
      if (depth > best) best = depth, far = j;
    }
    if (far < 0 || best < min_depth) continue;
    const Vec2 f = p[far];
    const Vec2 to_s = s - f, to_e = e - f;
    Vec2 bisector = Vec2::Zero();
    if (to_s.norm() > 0.0 && to_e.norm() > 0.0) bisector = to_s.normalized() + to_e.normalized();
    if (bisector.norm() < 1e-9) {  // straight angle: the direction to the hull edge
      const double t = std::clamp((f - s).dot(edge) / (length * length), 0.0, 1.0);
      bisector = s + t * edge - f;
    }
    defects.push_back({best, up_angle(bisector)});
  }
  return defects;
}

/// The closed contour smoothed by a circular Gaussian of sigma points (about pixels: contour
/// steps are 1 or sqrt(2) px), which removes the pixel staircase before angles are measured.
std::vector<Vec2> smooth_closed(const std::vector<Vec2>& p, double sigma) {
  const int n = static_cast<int>(p.size());
  if (!(sigma > 0.0) || n < 3) return p;
  const int radius = static_cast<int>(std::ceil(3.0 * sigma));
  std::vector<double> w(static_cast<size_t>(2 * radius + 1));
  double total = 0.0;
  for (int k = -radius; k <= radius; ++k) {
    w[static_cast<size_t>(k + radius)] = std::exp(-0.5 * k * k / (sigma * sigma));
    total += w[static_cast<size_t>(k + radius)];
  }
  std::vector<Vec2> out(p.size(), Vec2::Zero());
  for (int i = 0; i < n; ++i) {
    Vec2 sum = Vec2::Zero();
    for (int k = -radius; k <= radius; ++k) {
      const int j = ((i + k) % n + n) % n;
      sum += w[static_cast<size_t>(k + radius)] * p[static_cast<size_t>(j)];
    }
    out[static_cast<size_t>(i)] = sum / total;
  }
  return out;
}

/// The closed polygon resampled to m points at equal arc length, from its first point.
std::vector<Vec2> resample(const std::vector<Vec2>& p, int m, double* total_length) {
  const size_t n = p.size();
  std::vector<double> cumulative(n + 1, 0.0);
  for (size_t i = 0; i < n; ++i) cumulative[i + 1] = cumulative[i] + (p[(i + 1) % n] - p[i]).norm();
  const double total = cumulative[n];
  *total_length = total;
  std::vector<Vec2> q(static_cast<size_t>(m), p[0]);
  if (!(total > 0.0)) return q;
  size_t segment = 0;
  for (int j = 0; j < m; ++j) {
    const double t = total * j / m;
    while (segment + 1 < n && cumulative[segment + 1] <= t) ++segment;
    const double len = cumulative[segment + 1] - cumulative[segment];
    const double f = len > 0.0 ? (t - cumulative[segment]) / len : 0.0;
    q[static_cast<size_t>(j)] = p[segment] + f * (p[(segment + 1) % n] - p[segment]);
  }
  return q;
}

bool power_of_two(int v) {
  return v > 0 && (v & (v - 1)) == 0;
}

}  // namespace

std::string check_shape2d_options(const Shape2dOptions& o) {
  if (o.threshold < 1 || o.threshold > 255)
    return "threshold must be in [1, 255], got " + std::to_string(o.threshold);
  if (!(o.min_defect_depth_px >= 0.0)) return "min_defect_depth_px must be >= 0";
  if (!power_of_two(o.signature_samples) || o.signature_samples < 16 || o.signature_samples > 4096)
    return "signature_samples must be a power of two in [16, 4096], got " +
           std::to_string(o.signature_samples);
  if (!(o.perimeter_tolerance_px >= 0.0)) return "perimeter_tolerance_px must be >= 0";
  if (!(o.signature_smoothing_px >= 0.0 && o.signature_smoothing_px <= 100.0))
    return "signature_smoothing_px must be in [0, 100]";
  return "";
}

const std::vector<std::string>& shape2d_names() {
  static const std::vector<std::string> names = build_names();
  return names;
}

Shape2dResult compute_shape2d(const Image& mask, const Shape2dOptions& options) {
  Shape2dResult result;
  if (std::string e = check_shape2d_options(options); !e.empty()) {
    result.error = e;
    return result;
  }
  if (std::string e = check_mask(mask); !e.empty()) {
    result.error = e;
    return result;
  }
  // Binary mask with a 1-pixel background frame, so blobs touching the image edge are closed.
  cv::Mat binary = cv::Mat::zeros(mask.height + 2, mask.width + 2, CV_8UC1);
  cv::Mat inner = binary(cv::Rect(1, 1, mask.width, mask.height));
  cv::threshold(wrap(mask), inner, options.threshold - 1, 255, cv::THRESH_BINARY);
  if (cv::countNonZero(binary) == 0) {
    result.error =
        "mask has no foreground pixels (none >= " + std::to_string(options.threshold) + ")";
    return result;
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(binary, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, cv::Point(-1, -1));
  if (contours.empty()) {
    result.error = "mask has no blob";
    return result;
  }
  result.blobs = contours.size();
  size_t best = 0;
  double best_area = -1.0;
  for (size_t i = 0; i < contours.size(); ++i) {
    const double a = std::abs(cv::contourArea(contours[i]));
    if (a > best_area || (a == best_area && contours[i].size() > contours[best].size())) {
      best = i;
      best_area = a;
    }
  }
  std::vector<cv::Point> contour = std::move(contours[best]);

  // Counter-clockwise in the y-up frame = negative shoelace area in image coordinates; start
  // at the topmost, then leftmost point.
  if (cv::contourArea(contour, true) > 0.0) std::reverse(contour.begin(), contour.end());
  const auto top = std::min_element(
      contour.begin(), contour.end(),
      [](const cv::Point& a, const cv::Point& b) { return a.y != b.y ? a.y < b.y : a.x < b.x; });
  std::rotate(contour.begin(), top, contour.end());
  std::vector<Vec2> p;
  p.reserve(contour.size());
  for (const cv::Point& q : contour) p.emplace_back(q.x, q.y);
  const size_t n = p.size();

  // Moments, area, centroid.
  const cv::Moments m = cv::moments(contour);
  const double area = std::abs(m.m00);
  Vec2 centroid = Vec2::Zero();
  for (const Vec2& q : p) centroid += q;
  centroid /= static_cast<double>(n);
  double mu20 = 0, mu11 = 0, mu02 = 0;
  if (area > 1e-9) {
    centroid = Vec2(m.m10 / m.m00, m.m01 / m.m00);
    mu20 = m.mu20, mu11 = m.mu11, mu02 = m.mu02;
  } else {  // no area: second moments of the contour points
    for (const Vec2& q : p) {
      const Vec2 d = q - centroid;
      mu20 += d.x() * d.x(), mu11 += d.x() * d.y(), mu02 += d.y() * d.y();
    }
  }

  // Convex hull and defects.
  std::vector<int> hull_index;
  cv::convexHull(contour, hull_index, false, false);
  std::vector<cv::Point> hull_points;
  for (int i : hull_index) hull_points.push_back(contour[static_cast<size_t>(i)]);
  const double hull_area = hull_points.size() >= 3 ? std::abs(cv::contourArea(hull_points)) : 0.0;
  std::vector<Defect> defects = convexity_defects(p, hull_index, options.min_defect_depth_px);
  std::sort(defects.begin(), defects.end(),
            [](const Defect& a, const Defect& b) { return a.depth > b.depth; });

  // Extents.
  double u_min = p[0].x(), u_max = p[0].x(), v_min = p[0].y(), v_max = p[0].y();
  for (const Vec2& q : p) {
    u_min = std::min(u_min, q.x()), u_max = std::max(u_max, q.x());
    v_min = std::min(v_min, q.y()), v_max = std::max(v_max, q.y());
  }
  const double theta = 0.5 * std::atan2(2.0 * mu11, mu20 - mu02);
  const Vec2 major(std::cos(theta), std::sin(theta)), minor(-std::sin(theta), std::cos(theta));
  double a_min = 0, a_max = 0, b_min = 0, b_max = 0;
  for (size_t i = 0; i < n; ++i) {
    const Vec2 d = p[i] - centroid;
    const double a = d.dot(major), b = d.dot(minor);
    if (i == 0 || a < a_min) a_min = a;
    if (i == 0 || a > a_max) a_max = a;
    if (i == 0 || b < b_min) b_min = b;
    if (i == 0 || b > b_max) b_max = b;
  }
  const double length = a_max - a_min, width = b_max - b_min;

  std::vector<cv::Point> simplified;
  cv::approxPolyDP(contour, simplified, options.perimeter_tolerance_px, true);
  const double perimeter = simplified.size() >= 2 ? cv::arcLength(simplified, true) : 0.0;

  // Signatures of the resampled contour.
  const int samples = options.signature_samples;
  double contour_length = 0.0;
  const std::vector<Vec2> q =
      resample(smooth_closed(p, options.signature_smoothing_px), samples, &contour_length);
  std::vector<double> phi(static_cast<size_t>(samples), 0.0);
  double angle_hist[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  double bending = 0.0;
  if (contour_length > 0.0) {
    double last = 0.0;
    for (int j = 0; j < samples; ++j) {
      const Vec2 t = q[static_cast<size_t>((j + 1) % samples)] - q[static_cast<size_t>(j)];
      phi[static_cast<size_t>(j)] = t.norm() > 0.0 ? up_angle(t) - kPi / 2.0 : last;
      last = phi[static_cast<size_t>(j)];
      angle_hist[angle_bin(phi[static_cast<size_t>(j)])] += 1.0 / samples;
    }
    for (int j = 0; j < samples; ++j) {
      const double d =
          wrap_angle(phi[static_cast<size_t>((j + 1) % samples)] - phi[static_cast<size_t>(j)]);
      bending += d * d;
    }
    bending /= samples;
  }
  std::vector<double> r(static_cast<size_t>(samples));
  double r_sum = 0.0;
  for (int j = 0; j < samples; ++j) {
    r[static_cast<size_t>(j)] = (q[static_cast<size_t>(j)] - centroid).norm();
    r_sum += r[static_cast<size_t>(j)];
  }
  double fourier[15] = {};
  if (r_sum > 0.0) {
    for (int k = 1; k <= 15; ++k) {
      double re = 0.0, im = 0.0;
      for (int j = 0; j < samples; ++j) {
        const double w =
            2.0 * kPi * static_cast<double>((static_cast<int64_t>(k) * j) % samples) / samples;
        re += r[static_cast<size_t>(j)] * std::cos(w);
        im -= r[static_cast<size_t>(j)] * std::sin(w);
      }
      fourier[k - 1] = std::hypot(re, im) / r_sum;
    }
  }
  double wavelet[15] = {};
  if (r_sum > 0.0) {
    std::vector<double> a(r.begin(), r.end());
    const double mean = r_sum / samples;
    for (double& v : a) v /= mean;
    std::vector<std::vector<double>> details;  // finest first
    while (a.size() > 1) {
      std::vector<double> next(a.size() / 2), detail(a.size() / 2);
      for (size_t i = 0; i < next.size(); ++i) {
        next[i] = (a[2 * i] + a[2 * i + 1]) / std::sqrt(2.0);
        detail[i] = (a[2 * i] - a[2 * i + 1]) / std::sqrt(2.0);
      }
      details.push_back(std::move(detail));
      a = std::move(next);
    }
    size_t k = 0;
    for (auto level = details.rbegin(); level != details.rend() && k < 15; ++level)
      for (size_t i = 0; i < level->size() && k < 15; ++i) wavelet[k++] = (*level)[i];
  }

  const SkeletonCounts skeleton = skeleton_counts(contour, centroid);

  std::vector<double> v;
  v.reserve(kShape2dLength);
  v.push_back(hull_area);
  v.push_back(safe_div(area, hull_area));
  for (size_t i = 0; i < 5; ++i) v.push_back(i < defects.size() ? defects[i].depth : 0.0);
  double defect_hist[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (const Defect& d : defects) defect_hist[angle_bin(d.angle)] += 1.0;
  for (double h : defect_hist) v.push_back(safe_div(h, static_cast<double>(defects.size())));
  for (int c : skeleton.branch) v.push_back(c);
  for (int c : skeleton.end) v.push_back(c);
  v.push_back(area > 1e-9 ? m.nu11 : 0.0);
  v.push_back(area > 1e-9 ? m.nu02 : 0.0);
  v.push_back(area > 1e-9 ? m.nu20 : 0.0);
  v.push_back(area);
  v.push_back(perimeter);
  v.push_back(safe_div(4.0 * kPi * area, perimeter * perimeter));
  v.push_back(length);
  v.push_back(width);
  v.push_back(safe_div(u_max - u_min, v_max - v_min));
  v.push_back(u_max - centroid.x());
  v.push_back(centroid.x() - u_min);
  v.push_back(safe_div(length, width));
  v.push_back(safe_div(area, length * width));
  v.push_back(bending);
  for (double h : angle_hist) v.push_back(h);
  for (double f : fourier) v.push_back(f);
  for (double w : wavelet) v.push_back(w);

  result.values.resize(v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {  // a bug, never silently passed on
      result.values.clear();
      result.error = "internal error: feature " + shape2d_names()[i] + " is not finite";
      return result;
    }
    result.values[i] = static_cast<float>(v[i]);
  }
  return result;
}

NormalisedMask normalise_mask_to_hand(const Image& mask, const Vec2& tip, const Vec2& hand,
                                      double crop_fraction) {
  NormalisedMask out;
  if (std::string e = check_mask(mask); !e.empty()) {
    out.error = e;
    return out;
  }
  if (!tip.allFinite() || !hand.allFinite()) {
    out.error = "tooltip and hand positions must be finite";
    return out;
  }
  if (!(crop_fraction > 0.0 && crop_fraction <= 1.0)) {
    out.error = "crop_fraction must be in (0, 1], got " + std::to_string(crop_fraction);
    return out;
  }
  const Vec2 v = tip - hand;
  const double d = v.norm();
  if (!(d >= 1.0)) {
    out.error = "tooltip and hand are less than one pixel apart in the image";
    return out;
  }
  if (d > 1e5) {
    out.error = "tooltip and hand are more than 1e5 pixels apart in the image";
    return out;
  }
  // Rotation (image coordinates) taking hand -> tip to straight up (0, -d).
  const double alpha = -kPi / 2.0 - std::atan2(v.y(), v.x());
  const double c = std::cos(alpha), s = std::sin(alpha);
  auto rotate = [&](const Vec2& q) { return Vec2(c * q.x() - s * q.y(), s * q.x() + c * q.y()); };
  Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const Vec2& corner : {Vec2(0, 0), Vec2(mask.width - 1, 0), Vec2(0, mask.height - 1),
                             Vec2(mask.width - 1, mask.height - 1)}) {
    const Vec2 r = rotate(corner - hand);
    lo = lo.cwiseMin(r);
    hi = hi.cwiseMax(r);
  }
  const int width = static_cast<int>(std::ceil(hi.x() - lo.x())) + 1;
  const int height = static_cast<int>(std::ceil(hi.y() - lo.y())) + 1;
  const Vec2 new_hand = -lo;
  const Vec2 new_tip = new_hand + Vec2(0.0, -d);
  const int last_row =
      std::min(height - 1, static_cast<int>(std::floor(new_tip.y() + crop_fraction * d)));
  if (last_row < 0) {
    out.error = "the crop between the tooltip and the hand leaves no pixels of the image";
    return out;
  }
  const Vec2 shift = new_hand - rotate(hand);
  const cv::Matx23d affine(c, -s, shift.x(), s, c, shift.y());
  cv::Mat rotated;
  cv::warpAffine(wrap(mask), rotated, affine, cv::Size(width, height), cv::INTER_NEAREST,
                 cv::BORDER_CONSTANT, cv::Scalar(0));
  const cv::Mat kept = rotated.rowRange(0, last_row + 1);
  out.mask = Image(kept.cols, kept.rows, PixelFormat::kGray8);
  out.mask.frame = mask.frame;
  for (int y = 0; y < kept.rows; ++y)
    std::copy(kept.ptr<uint8_t>(y), kept.ptr<uint8_t>(y) + kept.cols, out.mask.row<uint8_t>(y));
  out.tip = new_tip;
  out.hand = new_hand;
  return out;
}

MaskReadResult read_mask_file(const std::string& path) {
  MaskReadResult r;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    r.error = path + ": no such file";
    return r;
  }
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    r.error = path + ": cannot read the image: " + e.what();
    return r;
  }
  if (image.empty()) {
    r.error = path + ": not an image OpenCV can read (or empty)";
    return r;
  }
  r.image = Image(image.cols, image.rows, PixelFormat::kGray8);
  for (int y = 0; y < image.rows; ++y)
    std::copy(image.ptr<uint8_t>(y), image.ptr<uint8_t>(y) + image.cols, r.image.row<uint8_t>(y));
  return r;
}

std::string write_mask_file(const Image& image, const std::string& path) {
  if (std::string e = check_mask(image); !e.empty()) return path + ": " + e;
  try {
    if (!cv::imwrite(path, wrap(image))) return path + ": cannot write the image";
  } catch (const cv::Exception& e) {
    return path + ": cannot write the image: " + e.what();
  }
  return "";
}

}  // namespace affordflow
