// OMS-EGI: lengths, histogram sums, occupancy against brute force, a box and an L derived by
// hand, the bin permutation of a 90-degree rotation about Y, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "feature_test_util.h"
#include "features/omsegi.h"

namespace affordflow {
namespace {

size_t expected_length(int d, int n) {
  double voxels = 1.0;
  for (int l = 1; l <= d; ++l) voxels += 0.5 * std::pow(8.0, l);
  return static_cast<size_t>(voxels) * static_cast<size_t>(n * n * n);
}

std::vector<float> omsegi_of(const PointCloud& c, const OmsEgiSpec& spec) {
  const OmsEgiResult r = compute_omsegi(c, spec, "hand", NormalOptions{});
  EXPECT_EQ(r.error, "");
  return r.values;
}

/// Value index of (level, voxel, bin) per the documented order.
size_t at(const OmsEgiSpec& s, int l, int ix, int iy, int iz, int bx, int by, int bz) {
  const int n = s.bins;
  const size_t hist = static_cast<size_t>(n) * n * n;
  const int side = 1 << l, half = l == 0 ? 1 : side / 2, zs = l == 0 ? 1 : side;
  const size_t voxel = (static_cast<size_t>(ix) * half + iy) * zs + iz;
  return omsegi_level_offset(s, l) + voxel * hist + (static_cast<size_t>(bx) * n + by) * n + bz;
}

TEST(OmsEgi, LengthsFollowTheFormula) {
  for (int d = 0; d <= 4; ++d) {
    for (int n : {1, 2, 3, 6}) {
      const OmsEgiSpec spec{d, n};
      EXPECT_EQ(omsegi_length(spec), expected_length(d, n)) << d << " " << n;
      EXPECT_EQ(omsegi_level_offset(spec, d + 1), omsegi_length(spec));
      if (d <= 3) {
        EXPECT_EQ(omsegi_of(test::random_cloud(300, 1), spec).size(), expected_length(d, n));
        EXPECT_EQ(omsegi_value_names(spec).size(), expected_length(d, n));
      }
    }
  }
  OmsEgiSpec s;
  ASSERT_TRUE(omsegi_preset("BALAN", &s));
  EXPECT_EQ(omsegi_length(s), 296u);
  ASSERT_TRUE(omsegi_preset("occup", &s));
  EXPECT_EQ(omsegi_length(s), 293u);
  ASSERT_TRUE(omsegi_preset("EGI", &s));
  EXPECT_EQ(omsegi_length(s), 216u);
  EXPECT_FALSE(omsegi_preset("FOO", &s));
  OmsEgiVariant v = OmsEgiVariant::kCanonical;
  ASSERT_TRUE(omsegi_dataset_preset("OCCUP", &s, &v));
  EXPECT_EQ(omsegi_length(s), 293u);
  EXPECT_EQ(v, OmsEgiVariant::kOriented);
  ASSERT_TRUE(omsegi_dataset_preset("BALAN_CANON", &s, &v));
  EXPECT_EQ(omsegi_length(s), 296u);
  EXPECT_EQ(v, OmsEgiVariant::kCanonical);
  EXPECT_FALSE(omsegi_dataset_preset("SHAPE2D", &s, &v));
  EXPECT_FALSE(omsegi_dataset_preset("_CANON", &s, &v));
  EXPECT_EQ(omsegi_descriptor({2, 2}, OmsEgiVariant::kOriented), "omsegi:BALAN");
  EXPECT_EQ(omsegi_descriptor({3, 4}, OmsEgiVariant::kCanonical), "omsegi:D3N4:canonical");
  const std::vector<std::string> names = omsegi_value_names({2, 2});
  EXPECT_EQ(names.front(), "l0_x0_y0_z0_b0_0_0");
  EXPECT_EQ(names[8], "l1_x0_y0_z0_b0_0_0");
  EXPECT_EQ(names.back(), "l2_x3_y1_z3_b1_1_1");
  EXPECT_EQ(check_omsegi_spec({8, 1}).substr(0, 25), "OMS-EGI depth must be in ");
  EXPECT_NE(check_omsegi_spec({2, 0}), "");
  EXPECT_NE(check_omsegi_spec({7, 4}), "");  // too long
  EXPECT_EQ(check_omsegi_spec({7, 1}), "");
}

TEST(OmsEgi, EveryOccupiedVoxelSumsToOne) {
  const PointCloud c = test::random_cloud(2000, 2);
  for (const OmsEgiSpec& spec :
       {OmsEgiSpec{2, 2}, OmsEgiSpec{3, 1}, OmsEgiSpec{0, 6}, OmsEgiSpec{3, 3}, OmsEgiSpec{1, 5}}) {
    const std::vector<float> v = omsegi_of(c, spec);
    const size_t hist = static_cast<size_t>(spec.bins) * spec.bins * spec.bins;
    size_t occupied = 0;
    for (size_t start = 0; start < v.size(); start += hist) {
      double sum = 0;
      for (size_t j = start; j < start + hist; ++j) {
        EXPECT_GE(v[j], 0.0f);
        sum += v[j];
      }
      if (sum != 0.0) {
        EXPECT_NEAR(sum, 1.0, 1e-5) << "voxel at " << start;
        ++occupied;
      }
    }
    EXPECT_GE(occupied, spec.depth > 0 ? 2u : 1u);
    double level0 = 0;
    for (size_t j = 0; j < hist; ++j) level0 += v[j];
    EXPECT_NEAR(level0, 1.0, 1e-5);
  }
}

TEST(OmsEgi, OccupEqualsBruteForceOccupancy) {
  for (uint32_t seed : {3u, 4u, 5u}) {
    const PointCloud c = test::random_cloud(1500, seed);
    OmsEgiSpec spec;
    omsegi_preset("OCCUP", &spec);
    const std::vector<float> v = omsegi_of(c, spec);
    Eigen::Vector3f lo = c.points[0], hi = c.points[0];
    for (const auto& p : c.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    std::vector<float> brute;
    for (int l = 0; l <= spec.depth; ++l) {
      const int s = 1 << l;
      const int ys = l == 0 ? 1 : s / 2;
      for (int ix = 0; ix < s; ++ix)
        for (int iy = 0; iy < ys; ++iy)
          for (int iz = 0; iz < s; ++iz) {
            const int idx[3] = {ix, iy, iz};
            bool any = false;
            for (const auto& p : c.points) {
              bool inside = true;
              for (int a = 0; a < 3; ++a) {
                const double side = static_cast<double>(hi[a]) - lo[a];
                const double b0 = lo[a] + side * idx[a] / s, b1 = lo[a] + side * (idx[a] + 1) / s;
                const bool last = idx[a] == s - 1 && p[a] == hi[a];
                inside = inside && ((p[a] >= b0 && p[a] < b1) || last);
              }
              if (inside) {
                any = true;
                break;
              }
            }
            brute.push_back(any ? 1.0f : 0.0f);
          }
    }
    ASSERT_EQ(v.size(), brute.size());
    EXPECT_EQ(v, brute) << "seed " << seed;
  }
}

/// Points at the centres of a regular grid (spacing s) on an axis-aligned rectangle, all with
/// the face's normal.
void add_face(PointCloud& c, int axis, float at, float sign, float a0, float a1, float b0, float b1,
              float s) {
  const int ua = (axis + 1) % 3, ub = (axis + 2) % 3;
  for (float a = a0 + s / 2; a < a1; a += s) {
    for (float b = b0 + s / 2; b < b1; b += s) {
      Eigen::Vector3f p;
      p[axis] = at;
      p[ua] = a;
      p[ub] = b;
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      n[axis] = sign;
      c.points.push_back(p);
      c.normals.push_back(n);
    }
  }
}

// Axis-aligned unit normals with N = 2: +x, +y, +z -> bin (1,1,1) = 7 (a zero component falls in
// the upper bin), -x -> (0,1,1) = 3, -y -> (1,0,1) = 5, -z -> (1,1,0) = 6.

TEST(OmsEgi, BoxHistogramsDerivedByHand) {
  // x in [0, 0.04], y in [-0.2, 0], z in [-0.01, 0.01]; 5 mm grid on each face:
  // +-x faces 40 x 4 = 160 points each, +-y 8 x 4 = 32, +-z 8 x 40 = 320.
  PointCloud box;
  box.frame = "hand";
  const float s = 0.005f;
  add_face(box, 0, 0.0f, -1, -0.2f, 0.0f, -0.01f, 0.01f, s);   // x = 0: (y, z)
  add_face(box, 0, 0.04f, 1, -0.2f, 0.0f, -0.01f, 0.01f, s);   // x = 0.04
  add_face(box, 1, -0.2f, -1, -0.01f, 0.01f, 0.0f, 0.04f, s);  // y = -0.2: (z, x)
  add_face(box, 1, 0.0f, 1, -0.01f, 0.01f, 0.0f, 0.04f, s);    // y = 0
  add_face(box, 2, -0.01f, -1, 0.0f, 0.04f, -0.2f, 0.0f, s);   // z = -0.01: (x, y)
  add_face(box, 2, 0.01f, 1, 0.0f, 0.04f, -0.2f, 0.0f, s);     // z = 0.01
  ASSERT_EQ(box.size(), 1024u);
  const OmsEgiSpec spec{2, 2};
  const std::vector<float> v = omsegi_of(box, spec);
  ASSERT_EQ(v.size(), 296u);
  // Level 0: the whole box.
  const float l0[8] = {0, 0, 0, 160.0f / 1024, 0, 32.0f / 1024, 320.0f / 1024, 512.0f / 1024};
  for (int b = 0; b < 8; ++b) EXPECT_FLOAT_EQ(v[static_cast<size_t>(b)], l0[b]) << b;
  // Level 1: the four voxels of the lower-y half (y < -0.1), x outer, z inner. Each holds a
  // quarter of the faces it touches: -x or +x 40, -y 8, -z or +z 80 points (128).
  const float l1[4][8] = {
      {0, 0, 0, 40.0f / 128, 0, 8.0f / 128, 80.0f / 128, 0},  // x0 z0: -x, -y, -z
      {0, 0, 0, 40.0f / 128, 0, 8.0f / 128, 0, 80.0f / 128},  // x0 z1: -x, -y, +z
      {0, 0, 0, 0, 0, 8.0f / 128, 80.0f / 128, 40.0f / 128},  // x1 z0: +x, -y, -z
      {0, 0, 0, 0, 0, 8.0f / 128, 0, 120.0f / 128},           // x1 z1: +x, -y, +z
  };
  for (int vox = 0; vox < 4; ++vox)
    for (int b = 0; b < 8; ++b)
      EXPECT_FLOAT_EQ(v[8 + 8 * static_cast<size_t>(vox) + b], l1[vox][b]) << vox << " " << b;
  // Level 2, voxel (0, 0, 0) = x < 0.01, y < -0.15, z < -0.005: -x 10 x 1 = 10, -y 2 x 1 = 2,
  // -z 2 x 10 = 20 points.
  EXPECT_FLOAT_EQ(v[at(spec, 2, 0, 0, 0, 0, 1, 1)], 10.0f / 32);
  EXPECT_FLOAT_EQ(v[at(spec, 2, 0, 0, 0, 1, 0, 1)], 2.0f / 32);
  EXPECT_FLOAT_EQ(v[at(spec, 2, 0, 0, 0, 1, 1, 0)], 20.0f / 32);
  // Level 2, voxel (1, 1, 1) is inside the box: empty.
  for (int b = 0; b < 8; ++b) EXPECT_EQ(v[at(spec, 2, 1, 1, 1, b / 4, (b / 2) % 2, b % 2)], 0.0f);

  // OCCUP, levels 0-2: a kept voxel is occupied when it touches a face. At level 2 the faces
  // occupy ix in {0, 3} (x faces), iz in {0, 3} (z faces) and iy = 0 (the -y face), so exactly
  // the four voxels with ix, iz in {1, 2} and iy = 1 are empty.
  OmsEgiSpec occup;
  omsegi_preset("OCCUP", &occup);
  const std::vector<float> o = omsegi_of(box, occup);
  for (size_t j = 0; j < omsegi_level_offset(occup, 2); ++j) EXPECT_EQ(o[j], 1.0f) << j;
  for (int ix = 0; ix < 4; ++ix)
    for (int iy = 0; iy < 2; ++iy)
      for (int iz = 0; iz < 4; ++iz) {
        const bool inner = (ix == 1 || ix == 2) && iy == 1 && (iz == 1 || iz == 2);
        EXPECT_EQ(o[at(occup, 2, ix, iy, iz, 0, 0, 0)], inner ? 0.0f : 1.0f) << ix << iy << iz;
      }
}

TEST(OmsEgi, LShapeHistogramsDerivedByHand) {
  // An L in the x-y plane, 2 cm thick in z (units u = 1 cm, 5 mm grid = 4 points per u^2):
  // handle x in [0, 2], y in [-8, 0] (the hand end at y = 0); foot x in [0, 8], y in [-8, -6].
  PointCloud l;
  l.frame = "hand";
  const float u = 0.01f, s = 0.5f * u;
  add_face(l, 0, 0.0f, -1, -8 * u, 0, -u, u, s);       // left   x = 0, y in [-8, 0]   64
  add_face(l, 1, 0.0f, 1, -u, u, 0, 2 * u, s);         // top    y = 0, x in [0, 2]    16
  add_face(l, 0, 2 * u, 1, -6 * u, 0, -u, u, s);       // handle x = 2, y in [-6, 0]   48
  add_face(l, 1, -6 * u, 1, -u, u, 2 * u, 8 * u, s);   // foot   y = -6, x in [2, 8]   48
  add_face(l, 0, 8 * u, 1, -8 * u, -6 * u, -u, u, s);  // end    x = 8, y in [-8, -6]  16
  add_face(l, 1, -8 * u, -1, -u, u, 0, 8 * u, s);      // bottom y = -8, x in [0, 8]   64
  for (float z : {-u, u}) {                            // caps: 28 u^2 = 112 each
    add_face(l, 2, z, z > 0 ? 1.0f : -1.0f, 0, 2 * u, -8 * u, 0, s);
    add_face(l, 2, z, z > 0 ? 1.0f : -1.0f, 2 * u, 8 * u, -8 * u, -6 * u, s);
  }
  ASSERT_EQ(l.size(), 480u);
  const OmsEgiSpec spec{2, 2};
  const std::vector<float> v = omsegi_of(l, spec);
  // Level 0: -x 64, +x/+y/+z 16 + 48 + 48 + 16 + 112 = 240, -y 64, -z 112.
  const float l0[8] = {0, 0, 0, 64.0f / 480, 0, 64.0f / 480, 112.0f / 480, 240.0f / 480};
  for (int b = 0; b < 8; ++b) EXPECT_FLOAT_EQ(v[static_cast<size_t>(b)], l0[b]) << b;
  // Level 1 (splits at x = 4, y = -4, z = 0; kept y < -4):
  //   x0 z0: left 16 (-x), handle 8 + foot 8 (+x/+y), bottom 16 (-y), cap 48 (-z)  = 96
  //   x0 z1: the same with the cap +z                                              = 96
  //   x1 z0: foot 16 + end 8 (+), bottom 16 (-y), cap 32 (-z)                      = 72
  //   x1 z1: the same with the cap +z                                              = 72
  const float l1[4][8] = {
      {0, 0, 0, 16.0f / 96, 0, 16.0f / 96, 48.0f / 96, 16.0f / 96},
      {0, 0, 0, 16.0f / 96, 0, 16.0f / 96, 0, 64.0f / 96},
      {0, 0, 0, 0, 0, 16.0f / 72, 32.0f / 72, 24.0f / 72},
      {0, 0, 0, 0, 0, 16.0f / 72, 0, 56.0f / 72},
  };
  for (int vox = 0; vox < 4; ++vox)
    for (int b = 0; b < 8; ++b)
      EXPECT_FLOAT_EQ(v[8 + 8 * static_cast<size_t>(vox) + b], l1[vox][b]) << vox << " " << b;
  // Level 2 (quarters: x 2 u, y 2 u, z 0.5 u; kept y < -4). The handle face x = 2 and the foot
  // top y = -6 lie on split planes: t * 4 = 1 exactly, so they belong to the upper voxel.
  //   (0, 1, 0) = x [0, 2), y [-6, -4), z [-1, -0.5): left 4 x 1 (-x), cap 4 x 4 (-z)   = 20
  EXPECT_FLOAT_EQ(v[at(spec, 2, 0, 1, 0, 0, 1, 1)], 4.0f / 20);
  EXPECT_FLOAT_EQ(v[at(spec, 2, 0, 1, 0, 1, 1, 0)], 16.0f / 20);
  //   (1, 1, 0) = x [2, 4): the handle face x = 2 (4, +x) and the foot top y = -6 (4, +y)
  EXPECT_FLOAT_EQ(v[at(spec, 2, 1, 1, 0, 1, 1, 1)], 1.0f);
  //   (3, 0, 0) = x [6, 8], y [-8, -6), z [-1, -0.5): end x = 8 (4, +x), bottom (4, -y),
  //   cap (16, -z)                                                                       = 24
  EXPECT_FLOAT_EQ(v[at(spec, 2, 3, 0, 0, 1, 1, 1)], 4.0f / 24);
  EXPECT_FLOAT_EQ(v[at(spec, 2, 3, 0, 0, 1, 0, 1)], 4.0f / 24);
  EXPECT_FLOAT_EQ(v[at(spec, 2, 3, 0, 0, 1, 1, 0)], 16.0f / 24);
  //   (2, 0, 1) = x [4, 6), y [-8, -6), z [-0.5, 0): only the bottom (4, -y)
  EXPECT_FLOAT_EQ(v[at(spec, 2, 2, 0, 1, 1, 0, 1)], 1.0f);
}

TEST(OmsEgi, RotationByNinetyDegreesAboutYPermutesTheBins) {
  // R_y(90 deg): (x, y, z) -> (z, y, -x). The box maps to itself with x' = z and z' reversed x,
  // so voxel (ix, iy, iz) -> (iz, iy, S - 1 - ix) and bin (bx, by, bz) -> (bz, by, N - 1 - bx)
  // (for normals off the bin boundaries, as random ones are).
  for (const OmsEgiSpec& spec :
       {OmsEgiSpec{2, 2}, OmsEgiSpec{3, 3}, OmsEgiSpec{1, 4}, OmsEgiSpec{0, 6}, OmsEgiSpec{3, 1}}) {
    const PointCloud c = test::random_cloud(3000, 11);
    PointCloud r = c;
    for (size_t i = 0; i < c.size(); ++i) {
      r.points[i] = Eigen::Vector3f(c.points[i].z(), c.points[i].y(), -c.points[i].x());
      r.normals[i] = Eigen::Vector3f(c.normals[i].z(), c.normals[i].y(), -c.normals[i].x());
    }
    const std::vector<float> a = omsegi_of(c, spec), b = omsegi_of(r, spec);
    const int n = spec.bins;
    size_t checked = 0, nonzero = 0;
    for (int l = 0; l <= spec.depth; ++l) {
      const int side = 1 << l, ys = l == 0 ? 1 : side / 2;
      for (int ix = 0; ix < side; ++ix)
        for (int iy = 0; iy < ys; ++iy)
          for (int iz = 0; iz < side; ++iz)
            for (int bx = 0; bx < n; ++bx)
              for (int by = 0; by < n; ++by)
                for (int bz = 0; bz < n; ++bz) {
                  const float want = a[at(spec, l, ix, iy, iz, bx, by, bz)];
                  const float got = b[at(spec, l, iz, iy, side - 1 - ix, bz, by, n - 1 - bx)];
                  EXPECT_EQ(got, want) << l << " " << ix << iy << iz << " " << bx << by << bz;
                  ++checked;
                  nonzero += want != 0.0f;
                }
    }
    EXPECT_EQ(checked, omsegi_length(spec));
    EXPECT_GT(nonzero, 0u);
  }
}

TEST(OmsEgi, GivenNormalsAreUsedAsGivenAndEstimatedOtherwise) {
  // Every normal deliberately +z, though the cloud is a random volume.
  PointCloud c = test::random_cloud(500, 12);
  for (auto& n : c.normals) n = Eigen::Vector3f(0.0f, 0.0f, 1.0f);
  const OmsEgiResult given = compute_omsegi(c, {0, 2}, "hand", NormalOptions{});
  EXPECT_FALSE(given.normals_estimated);
  EXPECT_FLOAT_EQ(given.values[7], 1.0f);  // (1, 1, 1): all in one bin
  c.normals.clear();
  const OmsEgiResult estimated = compute_omsegi(c, {0, 2}, "hand", NormalOptions{});
  EXPECT_TRUE(estimated.normals_estimated);
  EXPECT_LT(estimated.values[7], 0.9f);
}

TEST(OmsEgi, SameInputSameBytes) {
  const PointCloud c = test::tool_surface(3000, 13);
  PointCloud no_normals = c;
  no_normals.normals.clear();
  const std::vector<float> a = omsegi_of(no_normals, {2, 2}), b = omsegi_of(no_normals, {2, 2});
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
}

TEST(OmsEgi, BadInputGivesClearErrors) {
  const NormalOptions o;
  PointCloud empty;
  empty.frame = "hand";
  EXPECT_EQ(compute_omsegi(empty, {2, 2}, "hand", o).error, "cloud has no points");

  PointCloud nan = test::random_cloud(10, 14, false);
  for (auto& p : nan.points) p.x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(compute_omsegi(nan, {2, 2}, "hand", o).error,
            "all 10 points have non-finite coordinates");

  PointCloud camera = test::random_cloud(10, 15);
  camera.frame = "camera";
  EXPECT_EQ(compute_omsegi(camera, {2, 2}, "hand", o).error,
            "expected a cloud in frame 'hand', got frame 'camera'");
  camera.frame = "";
  EXPECT_EQ(compute_omsegi(camera, {2, 2}, "tool", o).error,
            "expected a cloud in frame 'tool', got a cloud without a frame");

  PointCloud bad_normals = test::random_cloud(10, 16);
  bad_normals.normals.pop_back();
  EXPECT_EQ(compute_omsegi(bad_normals, {2, 2}, "hand", o).error,
            "cloud has 9 normals for 10 points");

  EXPECT_NE(compute_omsegi(test::random_cloud(10, 17), {9, 2}, "hand", o).error, "");

  // Some NaN points or normals: dropped and counted, the rest described.
  PointCloud some = test::random_cloud(100, 18);
  some.points[0].y() = std::numeric_limits<float>::infinity();
  some.normals[1].z() = std::numeric_limits<float>::quiet_NaN();
  const OmsEgiResult r = compute_omsegi(some, {2, 2}, "hand", o);
  EXPECT_EQ(r.error, "");
  EXPECT_EQ(r.dropped_non_finite, 2u);
  EXPECT_EQ(r.points, 98u);
  for (float v : r.values) EXPECT_TRUE(std::isfinite(v));
}

TEST(OmsEgi, OnePointGivesTheDocumentedVector) {
  PointCloud one;
  one.frame = "hand";
  one.points.emplace_back(0.1f, -0.2f, 0.0f);
  one.normals.emplace_back(0.6f, -0.8f, 0.0f);  // bins (1, 0, 1)
  const OmsEgiSpec spec{2, 2};
  const OmsEgiResult r = compute_omsegi(one, spec, "hand", NormalOptions{});
  ASSERT_EQ(r.error, "");
  std::vector<float> want(296, 0.0f);
  want[at(spec, 0, 0, 0, 0, 1, 0, 1)] = 1.0f;
  want[at(spec, 1, 0, 0, 0, 1, 0, 1)] = 1.0f;
  want[at(spec, 2, 0, 0, 0, 1, 0, 1)] = 1.0f;
  EXPECT_EQ(r.values, want);
  // Without a normal: it is estimated as pointing at the hand origin, (-0.1, 0.2, 0) / |.|.
  one.normals.clear();
  const OmsEgiResult e = compute_omsegi(one, spec, "hand", NormalOptions{});
  ASSERT_EQ(e.error, "");
  EXPECT_EQ(e.degenerate_normals, 1u);
  EXPECT_FLOAT_EQ(e.values[at(spec, 0, 0, 0, 0, 0, 1, 1)], 1.0f);
}

}  // namespace
}  // namespace affordflow
