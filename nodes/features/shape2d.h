// 2D shape features of a tool mask (thesis 5.2): 75 named values computed with
// OpenCV from the outer contour of the mask's largest blob. Pixel units; image coordinates
// (u = column to the right, v = row downwards); angles are measured in the y-up frame (0 = +u,
// 90 deg = up) and histograms use 8 bins of 45 deg centred on 0, 45, ..., 315 deg.
//
// The contour: foreground = pixels >= threshold; the outer contour (8-connected, every boundary
// pixel, through pixel centres) of the blob with the largest contour area, traversed
// counter-clockwise in the y-up frame. A W x H pixel rectangle has the (W-1) x (H-1) contour
// polygon. Holes are ignored. Ratios with a zero denominator are 0 (so a one-pixel or
// one-pixel-thick blob gives a defined vector, never NaN).
//
// Values, in order (names in shape2d_names()):
//   0 hull_area        area of the convex hull polygon of the contour
//   1 solidity         area / hull_area
//   2-6 defect_depth_1..5   depths of the 5 deepest convexity defects (distance of the deepest
//                      contour point between two consecutive hull points to their hull edge;
//                      defects shallower than min_defect_depth_px are ignored; 0 when fewer)
//   7-14 defect_angle_0..315  histogram (fractions, sum 1; zeros without defects) of the
//                      direction of the bisector at each defect's deepest point of the angle
//                      towards its two hull points
//   15-18 skel_branch_left, _right, _below, _above: skeleton bifurcations (Zhang-Suen thinning
//                      of the filled blob; pixels whose 8-neighbour ring has >= 3 runs,
//                      8-connected groups counted once) with u < cu, u >= cu, v >= cv, v < cv
//                      for the centroid (cu, cv)
//   19-22 skel_end_left, _right, _below, _above: skeleton endings (ring with one run, or a
//                      lone pixel), counted the same way
//   23-25 nu11, nu02, nu20  normalised central moments of the contour polygon (cv::moments)
//   26 area            contour polygon area (m00)
//   27 perimeter       length of the closed contour simplified by Douglas-Peucker with
//                      perimeter_tolerance_px (raw pixel contours overestimate a circle's length
//                      by ~5%; the simplified polygon is within ~1% for blobs of >= 20 px)
//   28 compactness     4 pi area / perimeter^2 (the thesis's "ratio of area to perimeter" made
//                      dimensionless: 1 for a disc, pi/4 for a square)
//   29 length          extent of the contour along the major principal axis (of the central
//                      second moments)
//   30 width           extent along the minor principal axis
//   31 aspect_ratio    bounding-box width / height (extents of the contour points along u, v)
//   32 ext_right       u_max - cu
//   33 ext_left        cu - u_min
//   34 elongation      length / width
//   35 rectangularity  area / (length * width)
//   36 bending_energy  (1/M) sum_j wrap(phi_{j+1} - phi_j)^2, phi_j the outward normal angle
//                      (radians) of segment j of the signature contour: the contour smoothed by
//                      a circular Gaussian (signature_smoothing_px, over contour points, which
//                      removes the pixel staircase: unsmoothed, a digital disc's energy is ~10x
//                      its true (2 pi / M)^2), then resampled to M = signature_samples points at
//                      equal arc length, starting at the topmost (then leftmost) contour point
//   37-44 angle_hist_0..315  histogram (fractions) of the outward normal angles phi_j
//   45-59 fourier_1..15  |F_k| / |F_0|, k = 1..15, of the DFT of the centroid-distance
//                      signature r_j = |q_j - c| of the signature contour (c: the centroid)
//   60-74 wavelet_1..15  orthonormal Haar wavelet detail coefficients of r_j / mean(r): the
//                      coarsest level (1), then the next three (2, 4, 8), coarse to fine
//
// Normalisation relative to the hand (thesis: "rotate the blob so the tooltip is vertical w.r.t.
// the hand, crop between the tooltip and about 3/4 of the way to the hand"): see
// normalise_mask_to_hand(). Per-feature scaling by training statistics is feature_scaler.h.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "affordflow/types/image.h"

namespace affordflow {

inline constexpr size_t kShape2dLength = 75;

struct Shape2dOptions {
  int threshold = 128;                  ///< foreground: gray value >= threshold (1..255)
  double min_defect_depth_px = 1.0;     ///< shallower convexity defects are ignored
  int signature_samples = 128;          ///< M: a power of two in [16, 4096]
  double perimeter_tolerance_px = 1.0;  ///< Douglas-Peucker tolerance for the perimeter
  double signature_smoothing_px = 2.0;  ///< Gaussian sigma on the contour before the signatures
};

/// "" when the options are valid, else what is wrong.
std::string check_shape2d_options(const Shape2dOptions& options);

/// The 75 names, in value order.
const std::vector<std::string>& shape2d_names();

struct Shape2dResult {
  std::vector<float> values;  ///< kShape2dLength values; empty on error
  size_t blobs = 0;           ///< outer contours found (the largest is described)
  std::string error;          ///< "" on success
};

/// The features of an 8-bit gray mask. An empty image or a mask without foreground pixels is an
/// error; other formats than gray 8-bit are an error.
Shape2dResult compute_shape2d(const Image& mask, const Shape2dOptions& options);

struct NormalisedMask {
  Image mask;  ///< gray 8-bit, 0 or 255; the same frame as the input
  Eigen::Vector2d tip = Eigen::Vector2d::Zero();   ///< the tooltip in the new image, pixels
  Eigen::Vector2d hand = Eigen::Vector2d::Zero();  ///< the hand in the new image, pixels
  std::string error;                               ///< "" on success
};

/// Rotates the mask about the hand's image position so that the tooltip lies straight above the
/// hand (hand -> tip along -v), on a canvas holding the whole rotated image (nearest-neighbour,
/// outside = background); then keeps only the rows from the top down to the cut line that lies
/// crop_fraction of the tip-hand distance d below the tooltip (v <= v_tip + crop_fraction * d),
/// which removes the hand. tip/hand in pixels (u, v); crop_fraction in (0, 1].
NormalisedMask normalise_mask_to_hand(const Image& mask, const Eigen::Vector2d& tip,
                                      const Eigen::Vector2d& hand, double crop_fraction);

struct MaskReadResult {
  Image image;  ///< gray 8-bit (colour files are converted to gray)
  std::string error;
};

/// Reads an image file OpenCV reads (PNG, ...) as an 8-bit gray mask.
MaskReadResult read_mask_file(const std::string& path);

/// Writes a gray 8-bit image as PNG; "" or an error.
std::string write_mask_file(const Image& image, const std::string& path);

}  // namespace affordflow
