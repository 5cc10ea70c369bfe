// OMS-EGI(D, N): the Oriented Multi-Scale Extended Gaussian Image of a tool cloud (thesis 5.3,
// Algorithm 1), defined exactly so that anyone can reproduce it:
//
// - Frame: the hand frame H (oriented variant: the model as held) or the tool's own base frame
//   (canonical variant: the model in its canonical pose, P = I). Metres.
// - Box: the tight axis-aligned bounding box of the points, per axis a = x, y, z:
//   min_a, max_a, side_a = max_a - min_a.
// - Level l = 0..D splits every side into S = 2^l equal parts. A point's voxel index per axis is
//   i_a = floor((p_a - min_a) / side_a * S), clamped to [0, S - 1]; evaluated in double
//   precision from the float coordinates; an axis with side_a = 0 gives i_a = 0.
// - Levels l >= 1 keep only the voxels with i_y < 2^(l-1): the half of the box with lower y,
//   away from the hand (the effector half; the hand frame's handle runs along -Y). Level 0 is
//   the whole box. A level keeps 8^l / 2 voxels (1 at level 0).
// - A voxel's histogram has N^3 bins. A normal n goes to bin (bx, by, bz) with, per component,
//   b = floor((n + 1) / (2 / N)) evaluated in double, clamped to [0, N - 1]. The histogram is
//   divided by the number of normals in the voxel (it sums to 1); an empty voxel gives N^3 zeros.
//   With N = 1 every occupied voxel is 1: a binary occupancy grid.
// - Order: level 0, then level 1, ...; within a level the voxel's x index outermost, then y
//   (0 .. 2^(l-1) - 1), then z; within a histogram bx outermost, then by, then bz (fastest).
//   Value index = level_offset(l) + ((i_x * 2^(l-1) + i_y) * 2^l + i_z) * N^3
//                 + (bx * N + by) * N + bz,   level_offset(l) = N^3 * (1 + sum_{j<l, j>=1} 8^j/2).
// - Length (1 + 1/2 * sum_{l=1..D} 8^l) * N^3. Presets: BALAN (D=2, N=2) = 296, OCCUP (D=3, N=1)
//   = 293, EGI (D=0, N=6) = 216. Any 0 <= D <= 7, 1 <= N <= 64 with length <= 2^22 is accepted.
//
// Input handling: points with a NaN/inf coordinate (or a NaN/inf given normal) are dropped and
// counted. Normals the cloud carries are used as given (not re-estimated, not re-normalised);
// otherwise they are estimated (normals.h; viewpoint default the frame origin = the hand).
// An empty or all-non-finite cloud, or a cloud in the wrong frame, is an error. A cloud of one
// point (or of coincident points) is valid: its box has zero sides, every point is in voxel
// (0, 0, 0) of every level, and its estimated normal points at the viewpoint.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "affordflow/types/point_cloud.h"
#include "features/normals.h"

namespace affordflow {

struct OmsEgiSpec {
  int depth = 2;  ///< D: octree levels below the whole box
  int bins = 2;   ///< N: bins per normal component
};

inline constexpr int kOmsEgiMaxDepth = 7;
inline constexpr int kOmsEgiMaxBins = 64;
inline constexpr size_t kOmsEgiMaxLength = size_t{1} << 22;

/// "" when the spec is valid, else what is wrong (ranges above).
std::string check_omsegi_spec(const OmsEgiSpec& spec);
/// The preset of that name (BALAN, OCCUP, EGI; case-insensitive); false when unknown.
bool omsegi_preset(std::string_view name, OmsEgiSpec* out);
/// "BALAN", "OCCUP", "EGI", or "" when the spec is no preset.
std::string omsegi_preset_name(const OmsEgiSpec& spec);
/// (1 + 1/2 * sum_{l=1..D} 8^l) * N^3.
size_t omsegi_length(const OmsEgiSpec& spec);
/// Index of the first value of level l (l = 0..D+1; D+1 gives the length).
size_t omsegi_level_offset(const OmsEgiSpec& spec, int level);

enum class OmsEgiVariant { kOriented, kCanonical };
/// A dataset's name of an OMS-EGI column group: a preset ("BALAN"), with "_CANON" for the
/// canonical variant ("BALAN_CANON"), as learning models name what they read. False when the name
/// is no OMS-EGI preset (e.g. "SHAPE2D").
bool omsegi_dataset_preset(std::string_view name, OmsEgiSpec* spec, OmsEgiVariant* variant);
/// The frame a variant's input must be in: "hand" (oriented) or "tool" (canonical).
const char* omsegi_frame(OmsEgiVariant variant);
/// "omsegi:BALAN", "omsegi:D3N4" (no preset), with ":canonical" for the canonical variant.
std::string omsegi_descriptor(const OmsEgiSpec& spec, OmsEgiVariant variant);
/// One name per value, "l<l>_x<ix>_y<iy>_z<iz>_b<bx>_<by>_<bz>", in value order.
std::vector<std::string> omsegi_value_names(const OmsEgiSpec& spec);

/// The descriptor of finite points with their normals (same size, non-empty), into `out`
/// (resized to the length). The core of compute_omsegi; no checks beyond sizes.
void omsegi_histograms(const std::vector<Eigen::Vector3f>& points,
                       const std::vector<Eigen::Vector3f>& normals, const OmsEgiSpec& spec,
                       std::vector<float>& out);

/// Finite points with normals, ready for omsegi_histograms.
struct PreparedCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  size_t dropped_non_finite = 0;   ///< points dropped for a NaN/inf coordinate or given normal
  bool normals_estimated = false;  ///< false: the cloud's own normals were used
  size_t degenerate_normals = 0;   ///< estimated normals that point at the viewpoint (normals.h)
  std::string error;               ///< "" on success
};

/// Checks the frame (when `required_frame` is not empty), drops non-finite points, and takes the
/// cloud's normals or estimates them.
PreparedCloud prepare_cloud(const PointCloud& cloud, const std::string& required_frame,
                            const NormalOptions& normals);

struct OmsEgiResult {
  std::vector<float> values;  ///< omsegi_length(spec) values; empty on error
  size_t points = 0;          ///< points used
  size_t dropped_non_finite = 0;
  bool normals_estimated = false;
  size_t degenerate_normals = 0;
  std::string error;  ///< "" on success
};

/// prepare_cloud + omsegi_histograms. `required_frame` "" accepts any frame.
OmsEgiResult compute_omsegi(const PointCloud& cloud, const OmsEgiSpec& spec,
                            const std::string& required_frame, const NormalOptions& normals);

}  // namespace affordflow
