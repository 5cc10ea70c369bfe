// 2D shape features: closed forms for a rectangle and a disc, a triangle's normal directions,
// an L's convexity defect, a cross's skeleton, the normalisation to the hand, and bad masks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <opencv2/imgproc.hpp>
#include <set>
#include <string>
#include <vector>

#include <unistd.h>

#include "features/shape2d.h"

namespace affordflow {
namespace {

constexpr double kPi = 3.14159265358979323846;

Image blank(int w, int h) {
  return Image(w, h, PixelFormat::kGray8);
}

cv::Mat view(Image& image) {
  return cv::Mat(image.height, image.width, CV_8UC1, image.data.data(), image.stride());
}

std::map<std::string, double> features(const Image& mask, Shape2dOptions o = {}) {
  const Shape2dResult r = compute_shape2d(mask, o);
  EXPECT_EQ(r.error, "");
  std::map<std::string, double> f;
  if (r.values.size() != kShape2dLength) {
    ADD_FAILURE() << "got " << r.values.size() << " values";
    return f;
  }
  for (size_t i = 0; i < r.values.size(); ++i) {
    EXPECT_TRUE(std::isfinite(r.values[i])) << shape2d_names()[i];
    f[shape2d_names()[i]] = r.values[i];
  }
  return f;
}

double shoelace(const std::vector<cv::Point>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const cv::Point& q = p[i];
    const cv::Point& r = p[(i + 1) % p.size()];
    a += static_cast<double>(q.x) * r.y - static_cast<double>(r.x) * q.y;
  }
  return std::abs(a) / 2;
}

TEST(Shape2d, SeventyFiveUniqueNames) {
  const std::vector<std::string>& n = shape2d_names();
  ASSERT_EQ(n.size(), 75u);
  EXPECT_EQ(std::set<std::string>(n.begin(), n.end()).size(), 75u);
  for (const char* required :
       {"area", "perimeter", "hull_area", "solidity", "nu11", "nu02", "nu20", "compactness",
        "bending_energy", "fourier_15", "wavelet_15", "defect_depth_5", "skel_end_above"})
    EXPECT_NE(std::find(n.begin(), n.end(), required), n.end()) << required;
  EXPECT_EQ(n[0], "hull_area");
  EXPECT_EQ(n[23], "nu11");
  EXPECT_EQ(n[26], "area");
  EXPECT_EQ(n[74], "wavelet_15");
}

TEST(Shape2d, RectangleMatchesClosedForms) {
  // 121 x 41 pixels: the contour through the boundary pixels' centres is a 120 x 40 rectangle.
  Image m = blank(200, 100);
  cv::rectangle(view(m), cv::Point(30, 20), cv::Point(150, 60), cv::Scalar(255), cv::FILLED);
  const double a = 120, b = 40;
  auto f = features(m);
  EXPECT_DOUBLE_EQ(f["area"], a * b);
  EXPECT_DOUBLE_EQ(f["hull_area"], a * b);
  EXPECT_DOUBLE_EQ(f["solidity"], 1.0);
  EXPECT_NEAR(f["perimeter"], 2 * (a + b), 1e-3);
  EXPECT_NEAR(f["compactness"], 4 * kPi * a * b / (4 * (a + b) * (a + b)), 1e-5);
  EXPECT_NEAR(f["nu11"], 0.0, 1e-7);
  EXPECT_NEAR(f["nu20"], a / (12 * b), 1e-5);
  EXPECT_NEAR(f["nu02"], b / (12 * a), 1e-5);
  EXPECT_NEAR(f["length"], a, 1e-3);
  EXPECT_NEAR(f["width"], b, 1e-3);
  EXPECT_NEAR(f["elongation"], a / b, 1e-4);
  EXPECT_NEAR(f["rectangularity"], 1.0, 1e-5);
  EXPECT_NEAR(f["aspect_ratio"], a / b, 1e-6);
  EXPECT_NEAR(f["ext_right"], a / 2, 1e-4);
  EXPECT_NEAR(f["ext_left"], a / 2, 1e-4);
  for (int i = 1; i <= 5; ++i) EXPECT_EQ(f["defect_depth_" + std::to_string(i)], 0.0);
  // Outward normals: right and left edges (b) at 0 and 180 deg, top and bottom (a) at 90, 270.
  const double per = 1.0 / (2 * (a + b));
  EXPECT_NEAR(f["angle_hist_0"], b * per, 0.03);
  EXPECT_NEAR(f["angle_hist_90"], a * per, 0.03);
  EXPECT_NEAR(f["angle_hist_180"], b * per, 0.03);
  EXPECT_NEAR(f["angle_hist_270"], a * per, 0.03);
  // The same rectangle upright swaps the moments and the aspect ratio.
  Image up = blank(100, 200);
  cv::rectangle(view(up), cv::Point(20, 30), cv::Point(60, 150), cv::Scalar(255), cv::FILLED);
  auto g = features(up);
  EXPECT_NEAR(g["nu02"], a / (12 * b), 1e-5);
  EXPECT_NEAR(g["aspect_ratio"], b / a, 1e-6);
  EXPECT_NEAR(g["length"], a, 1e-3);
}

TEST(Shape2d, DiscMatchesClosedForms) {
  const double r = 80;
  Image m = blank(256, 256);
  cv::circle(view(m), cv::Point(128, 128), static_cast<int>(r), cv::Scalar(255), cv::FILLED);
  auto f = features(m);
  // Pixel contours sit up to a pixel inside the drawn radius: relative tolerances ~2/r.
  EXPECT_NEAR(f["area"] / (kPi * r * r), 1.0, 0.025);
  EXPECT_NEAR(f["perimeter"] / (2 * kPi * r), 1.0, 0.02);
  EXPECT_GT(f["solidity"], 0.98);
  EXPECT_LE(f["solidity"], 1.0);
  EXPECT_NEAR(f["nu11"], 0.0, 1e-4);
  EXPECT_NEAR(f["nu20"], 1 / (4 * kPi), 0.002);
  EXPECT_NEAR(f["nu02"], 1 / (4 * kPi), 0.002);
  EXPECT_NEAR(f["compactness"], 1.0, 0.05);
  EXPECT_NEAR(f["length"] / (2 * r), 1.0, 0.02);
  EXPECT_NEAR(f["elongation"], 1.0, 0.02);
  EXPECT_NEAR(f["rectangularity"], kPi / 4, 0.03);
  EXPECT_NEAR(f["aspect_ratio"], 1.0, 1e-6);
  EXPECT_LT(f["defect_depth_1"], 1.5);
  for (int k = 1; k <= 15; ++k) EXPECT_LT(f["fourier_" + std::to_string(k)], 0.01) << k;
  for (int k = 1; k <= 15; ++k) EXPECT_LT(std::abs(f["wavelet_" + std::to_string(k)]), 0.05) << k;
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(f["angle_hist_" + std::to_string(45 * k)], 0.125, 0.02);
  // (2 pi / M)^2 for a true circle; the smoothed pixel contour keeps a little staircase.
  EXPECT_NEAR(f["bending_energy"], std::pow(2 * kPi / 128, 2), 0.002);
}

TEST(Shape2d, TriangleNormalsPointOutwards) {
  // Legs along the bottom (normal 270 deg) and the left (180 deg), hypotenuse facing up-right
  // (45 deg): fractions by length 160 : 160 : 226.
  Image m = blank(200, 200);
  const std::vector<cv::Point> tri = {{20, 180}, {180, 180}, {20, 20}};
  cv::fillConvexPoly(view(m), tri, cv::Scalar(255));
  auto f = features(m);
  const double total = 320 + 160 * std::sqrt(2.0);
  EXPECT_NEAR(f["angle_hist_270"], 160 / total, 0.04);
  EXPECT_NEAR(f["angle_hist_180"], 160 / total, 0.04);
  EXPECT_NEAR(f["angle_hist_45"], 160 * std::sqrt(2.0) / total, 0.04);
  EXPECT_LT(f["angle_hist_90"] + f["angle_hist_0"] + f["angle_hist_225"], 0.05);
  EXPECT_NEAR(f["area"], 160.0 * 160.0 / 2, 160.0 * 1.5);
}

TEST(Shape2d, LShapeHasOneDeepDefectFacingUpRight) {
  Image m = blank(240, 240);
  cv::rectangle(view(m), cv::Point(20, 20), cv::Point(59, 219), cv::Scalar(255), cv::FILLED);
  cv::rectangle(view(m), cv::Point(20, 180), cv::Point(219, 219), cv::Scalar(255), cv::FILLED);
  auto f = features(m);
  // Hull edge (59, 20) -> (219, 180), the line u - v = 39. The 8-connected contour cuts the
  // inner corner (59, 180) diagonally ((59, 179) -> (60, 180)): depth 159 / sqrt(2).
  EXPECT_NEAR(f["defect_depth_1"], 159.0 / std::sqrt(2.0), 1e-3);
  EXPECT_EQ(f["defect_depth_2"], 0.0);
  EXPECT_DOUBLE_EQ(f["defect_angle_45"], 1.0);
  const std::vector<cv::Point> outline = {{20, 20},   {59, 20},   {59, 179}, {60, 180},
                                          {219, 180}, {219, 219}, {20, 219}};
  const std::vector<cv::Point> hull = {{20, 20}, {59, 20}, {219, 180}, {219, 219}, {20, 219}};
  EXPECT_DOUBLE_EQ(f["area"], shoelace(outline));
  EXPECT_DOUBLE_EQ(f["hull_area"], shoelace(hull));
  EXPECT_NEAR(f["solidity"], shoelace(outline) / shoelace(hull), 1e-6);
}

TEST(Shape2d, CrossSkeletonHasOneBranchAndFourEnds) {
  // Bars 5 px thick: horizontal at v = 58..62 (u 20..180), vertical at u = 138..142 (v 20..180).
  // Centroid about (120, 80): the junction (140, 60) is right and above; the ends are left+above,
  // right+above (twice: the horizontal's right end and the vertical's top) and right+below.
  Image m = blank(200, 200);
  cv::rectangle(view(m), cv::Point(20, 58), cv::Point(180, 62), cv::Scalar(255), cv::FILLED);
  cv::rectangle(view(m), cv::Point(138, 20), cv::Point(142, 180), cv::Scalar(255), cv::FILLED);
  auto f = features(m);
  EXPECT_EQ(f["skel_branch_left"], 0);
  EXPECT_EQ(f["skel_branch_right"], 1);
  EXPECT_EQ(f["skel_branch_below"], 0);
  EXPECT_EQ(f["skel_branch_above"], 1);
  EXPECT_EQ(f["skel_end_left"], 1);
  EXPECT_EQ(f["skel_end_right"], 3);
  EXPECT_EQ(f["skel_end_below"], 1);
  EXPECT_EQ(f["skel_end_above"], 3);
  // Four concave corners, each 45 deg off the axes.
  EXPECT_GT(f["defect_depth_4"], 10.0);
}

TEST(Shape2d, LargestBlobIsDescribed) {
  Image m = blank(200, 100);
  cv::rectangle(view(m), cv::Point(10, 10), cv::Point(20, 20), cv::Scalar(255), cv::FILLED);
  cv::rectangle(view(m), cv::Point(50, 10), cv::Point(150, 60), cv::Scalar(255), cv::FILLED);
  const Shape2dResult r = compute_shape2d(m, {});
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(r.blobs, 2u);
  EXPECT_FLOAT_EQ(r.values[26], 100.0f * 50.0f);
}

TEST(Shape2d, DegenerateMasksGiveFiniteVectors) {
  std::vector<Image> masks;
  masks.push_back(blank(10, 10));
  masks.back().data[55] = 255;  // one pixel
  masks.push_back(blank(60, 10));
  for (int u = 5; u < 55; ++u) masks.back().row<uint8_t>(4)[u] = 255;  // a 1-pixel line
  masks.push_back(blank(10, 10));
  cv::rectangle(view(masks.back()), cv::Point(3, 3), cv::Point(4, 4), cv::Scalar(255),
                cv::FILLED);  // 2 x 2
  masks.push_back(blank(30, 20));
  std::fill(masks.back().data.begin(), masks.back().data.end(), 255);  // touches every edge
  for (const Image& m : masks) {
    const Shape2dResult r = compute_shape2d(m, {});
    ASSERT_EQ(r.error, "");
    ASSERT_EQ(r.values.size(), 75u);
    for (float v : r.values) EXPECT_TRUE(std::isfinite(v));
  }
  const Shape2dResult full = compute_shape2d(masks.back(), {});
  EXPECT_FLOAT_EQ(full.values[26], 29.0f * 19.0f);
}

TEST(Shape2d, BadMasksAreErrors) {
  EXPECT_EQ(compute_shape2d(Image(), {}).error, "mask is empty (0 x 0 pixels)");
  EXPECT_EQ(compute_shape2d(blank(20, 20), {}).error,
            "mask has no foreground pixels (none >= 128)");
  Image dim = blank(20, 20);
  std::fill(dim.data.begin(), dim.data.end(), 100);
  EXPECT_EQ(compute_shape2d(dim, {}).error, "mask has no foreground pixels (none >= 128)");
  Shape2dOptions low;
  low.threshold = 100;
  EXPECT_EQ(compute_shape2d(dim, low).error, "");
  EXPECT_EQ(compute_shape2d(Image(4, 4, PixelFormat::kRgb8), {}).error,
            "mask must be an 8-bit gray image");
  Image broken = blank(4, 4);
  broken.data.resize(3);
  EXPECT_NE(compute_shape2d(broken, {}).error, "");
  Shape2dOptions bad;
  bad.signature_samples = 100;
  EXPECT_EQ(check_shape2d_options(bad),
            "signature_samples must be a power of two in [16, 4096], got 100");
}

TEST(Shape2d, NormalisationPutsTheTooltipAboveTheHandAndCrops) {
  // A bar from the hand (40, 100) to the tooltip (160, 100): d = 120, pointing right.
  Image m = blank(200, 200);
  cv::rectangle(view(m), cv::Point(40, 97), cv::Point(160, 103), cv::Scalar(255), cv::FILLED);
  const NormalisedMask n =
      normalise_mask_to_hand(m, Eigen::Vector2d(160, 100), Eigen::Vector2d(40, 100), 0.75);
  ASSERT_EQ(n.error, "");
  EXPECT_NEAR(n.tip.x(), n.hand.x(), 1e-9);
  EXPECT_NEAR(n.hand.y() - n.tip.y(), 120.0, 1e-9);
  // The bar is now upright; the rows down to 0.75 * 120 = 90 below the tooltip remain.
  int u0 = 1 << 30, u1 = -1, v0 = 1 << 30, v1 = -1;
  for (int v = 0; v < n.mask.height; ++v)
    for (int u = 0; u < n.mask.width; ++u)
      if (n.mask.row<uint8_t>(v)[u])
        u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  EXPECT_NEAR(u1 - u0 + 1, 7, 1);
  EXPECT_NEAR(v0, n.tip.y(), 1.0);
  EXPECT_NEAR(v1, n.tip.y() + 90, 1.0);
  EXPECT_EQ(n.mask.height, static_cast<int>(std::floor(n.tip.y() + 90)) + 1);
  auto f = features(n.mask);
  EXPECT_NEAR(f["aspect_ratio"], 6.0 / 90.0, 0.02);

  EXPECT_NE(normalise_mask_to_hand(m, {40, 100}, {40, 100}, 0.75).error, "");
  EXPECT_NE(normalise_mask_to_hand(m, {160, 100}, {40, 100}, 0.0).error, "");
  EXPECT_NE(normalise_mask_to_hand(Image(), {160, 100}, {40, 100}, 0.75).error, "");
}

TEST(Shape2d, MaskFilesRoundTrip) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("affordflow_shape2d_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  Image m = blank(64, 32);
  cv::circle(view(m), cv::Point(30, 16), 10, cv::Scalar(255), cv::FILLED);
  const std::string path = (dir / "mask.png").string();
  ASSERT_EQ(write_mask_file(m, path), "");
  const MaskReadResult r = read_mask_file(path);
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(r.image.width, 64);
  EXPECT_EQ(r.image.height, 32);
  EXPECT_EQ(r.image.data, m.data);
  EXPECT_EQ(read_mask_file((dir / "missing.png").string()).error,
            (dir / "missing.png").string() + ": no such file");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace affordflow
